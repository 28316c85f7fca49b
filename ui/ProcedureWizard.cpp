#include "ProcedureWizard.h"

#include "PlotStyle.h"
#include "ProcedureReportPdf.h"
#include "ProcedureResultsPage.h"
#include "ProcedureRunPage.h"
#include "ProcedureSetupPage.h"
#include "ProcedureText.h"
#include "Version.h"

#include "acquisition/AcquisitionSession.h"
#include "procedure/ProcedureReport.h"
#include "serial/SimulatedTransport.h"

#include <QDir>
#include <QFileInfo>
#include <QTimer>
#include <QtConcurrent>

#include <qcustomplot.h>

#include <algorithm>
#include <cmath>
#include <exception>

namespace imutester::ui {
namespace {

// One sample frequency's Allan deviation of the three magnetometer axes, for the report.
void drawAllanPlot(QCustomPlot* plot, const procedure::ProcedureResult& result, std::size_t row) {
    const auto& curve = result.curves[row];
    plot->clearGraphs();
    const QString names[3] = {QStringLiteral("mx"), QStringLiteral("my"), QStringLiteral("mz")};
    for (int a = 0; a < 3; ++a) {
        QCPGraph* g = plot->addGraph();
        g->setName(names[a]);
        g->setPen(QPen(PlotStyle::channelColor(names[a], a), 1.5));
        g->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssCircle, 4));
        for (std::size_t k = 0; k < curve.tau.size(); ++k) {
            g->addData(curve.tau[k], curve.dev[static_cast<std::size_t>(a)][k]);
        }
    }
    plot->xAxis->setScaleType(QCPAxis::stLogarithmic);
    plot->yAxis->setScaleType(QCPAxis::stLogarithmic);
    plot->xAxis->setTicker(QSharedPointer<QCPAxisTickerLog>(new QCPAxisTickerLog));
    plot->yAxis->setTicker(QSharedPointer<QCPAxisTickerLog>(new QCPAxisTickerLog));
    plot->xAxis->setLabel(QObject::tr("tau (s)"));
    plot->yAxis->setLabel(QObject::tr("OADEV (gauss)"));
    plot->legend->setVisible(true);
    plot->plotLayout()->insertRow(0);
    plot->plotLayout()->addElement(
        0, 0,
        new QCPTextElement(
            plot, QObject::tr("f%1 = %2").arg(row + 1).arg(hzLabel(result.frequenciesHz[row]))));
    plot->rescaleAxes();
    plot->replot();
}

} // namespace

ProcedureWizard::ProcedureWizard(QWidget* parent, ProcedureWizardOptions options)
    : QWizard(parent)
    , options_(options) {
    setWindowTitle(tr("Applicability Procedure"));
    setOption(QWizard::NoBackButtonOnLastPage, true);
    setOption(QWizard::NoBackButtonOnStartPage, true);

    setup_ = new ProcedureSetupPage(options_.developerMode, options_.simulatedSpeed);
    setPage(SetupPageId, setup_);

    run_ = new ProcedureRunPage(this);
    connect(run_, &ProcedureRunPage::entered, this, &ProcedureWizard::startRun);
    connect(run_, &ProcedureRunPage::left, this, &ProcedureWizard::leaveRun);
    setPage(RunPageId, run_);

    results_ = new ProcedureResultsPage;
    connect(results_, &ProcedureResultsPage::entered, this, &ProcedureWizard::fillResults);
    connect(results_, &ProcedureResultsPage::saveRequested, this, [this] {
        const QString error = saveReport();
        results_->setSubTitle(error.isEmpty() ? tr("Report saved to %1").arg(setup_->reportFolder())
                                              : error);
    });
    setPage(ResultsPageId, results_);

    timer_ = new QTimer(this);
    timer_->setInterval(50);
    connect(timer_, &QTimer::timeout, this, &ProcedureWizard::tick);
    connect(&watcher_, &QFutureWatcher<Outcome>::finished, this, &ProcedureWizard::analysed);
    connect(this, &QWizard::rejected, this, &ProcedureWizard::stopRun);
    resize(900, 640);
}

void ProcedureWizard::done(int result) {
    closing_ = true;
    QWizard::done(result);
    closing_ = false;
}

procedure::DriverSettings ProcedureWizard::driverSettings() const {
    return setup_->driverSettings();
}

procedure::AnalysisSettings ProcedureWizard::analysisSettings() const {
    return setup_->analysisSettings();
}

void ProcedureWizard::setRun(const QString& port, double f1Hz, int steps, int poses,
                             int staticPoints, int posePoints, const QString& reportFolder) {
    setup_->setRun(port, f1Hz, steps, poses, staticPoints, posePoints, reportFolder);
}

QString ProcedureWizard::setupError() const {
    return setup_->setupError();
}

double ProcedureWizard::estimatedSeconds() const {
    return setup_->estimatedSeconds();
}

QTableWidget* ProcedureWizard::resultsTable() const noexcept {
    return results_->resultsTable();
}

QCustomPlot* ProcedureWizard::heatMap() const noexcept {
    return results_->heatMap();
}

void ProcedureWizard::leaveRun() {
    stopRun();
    if (!closing_) {
        discardRun();
    }
}

void ProcedureWizard::fillResults() {
    if (result_) {
        results_->showResult(*result_);
    }
}

void ProcedureWizard::discardRun() {
    watcher_.waitForFinished();
    analysing_ = false;
    driver_.reset(); // closes its recording files
    session_.reset();
    result_.reset();
    if (!runFolder_.isEmpty()) {
        // Only what this run created: the whole folder when it made it, else its own files.
        QDir folder(runFolder_);
        if (createdRunFolder_) {
            folder.removeRecursively();
        } else {
            QDir(folder.filePath(QStringLiteral("recordings"))).removeRecursively();
            folder.remove(QStringLiteral("session.csv"));
        }
    }
    runFolder_.clear();
    createdRunFolder_ = false;
}

ProcedureWizard::~ProcedureWizard() {
    watcher_.waitForFinished(); // the worker reads the driver's recordings
    stopRun();
}

void ProcedureWizard::startRun() {
    watcher_.waitForFinished(); // an analysis still reading the previous driver's recordings
    analysing_ = false;
    stopRun();
    result_.reset();
    const procedure::DriverSettings settings = driverSettings();
    runFolder_ = setup_->reportFolder();
    createdRunFolder_ = !QFileInfo::exists(runFolder_);
    if (!QDir().mkpath(QString::fromStdString(settings.recordingsFolder))) {
        run_->setPrompt(tr("Cannot create the report folder %1.").arg(setup_->reportFolder()));
        emit runFinished(false);
        return;
    }
    acquisition::SessionSettings session;
    session.port.port = settings.port;
    session.port.baud = 115200;
    session.recordingPath =
        QDir(setup_->reportFolder()).filePath(QStringLiteral("session.csv")).toStdString();
    session.appVersion = kVersion;
    if (settings.commandRate) {
        session.startupCommands = {QStringLiteral("RATE %1").arg(settings.f1Hz).toStdString()};
    }
    serial::TransportFactory factory;
    if (setup_->simulatedPort()) {
        factory =
            serial::simulatedTransportFactory(options_.simulatedBoard, options_.simulatedSpeed);
    }
    try {
        session_ = std::make_unique<acquisition::AcquisitionSession>(session, factory);
        session_->start();
        driver_ = std::make_unique<procedure::ProcedureDriver>(*session_, settings);
    } catch (const std::exception& e) {
        driver_.reset();
        session_.reset();
        run_->setPrompt(
            tr("Cannot start on %1: %2").arg(setup_->port(), QString::fromStdString(e.what())));
        emit runFinished(false);
        return;
    }
    runClock_.start();
    // The driver sends its commands when pumped: a simulated board running faster than real
    // time is pumped faster, so a command is late by the same device time as on a real board
    // (at 200 times real time, 50 ms were 10 s of device time per command).
    const double speed = factory ? std::max(1.0, options_.simulatedSpeed) : 1.0;
    timer_->setInterval(std::clamp(static_cast<int>(500.0 / speed), 5, 50));
    timer_->start();
    tick();
}

void ProcedureWizard::stopRun() {
    timer_->stop();
    if (driver_ && !driver_->finished()) {
        driver_->abort("cancelled");
    }
    if (session_) {
        session_->stop();
    }
}

void ProcedureWizard::tick() {
    if (!driver_) {
        return;
    }
    if (!analysing_) {
        driver_->pump();
    }
    const procedure::DriverStatus s = driver_->status();
    run_->showStatus(s, *driver_, static_cast<double>(runClock_.elapsed()) * 1e-3);
    if (s.step == procedure::DriverStep::Failed) {
        timer_->stop();
        session_->stop();
        emit runFinished(false);
        return;
    }
    if (s.step == procedure::DriverStep::Recorded && !analysing_) {
        timer_->stop();
        session_->stop();
        analysing_ = true;
        run_->setPrompt(tr("Analysing…"));
        // The worker reads the driver's recordings: nothing changes them once Recorded.
        const auto* recordings = &driver_->recordings();
        const procedure::AnalysisSettings analysis = analysisSettings();
        watcher_.setFuture(QtConcurrent::run([recordings, analysis]() -> Outcome {
            try {
                return {procedure::analyseProcedure(*recordings, analysis), {}};
            } catch (const std::exception& e) {
                return {std::nullopt, QString::fromStdString(e.what())};
            }
        }));
    }
}

void ProcedureWizard::analysed() {
    analysing_ = false;
    Outcome outcome = watcher_.result();
    if (!outcome.result) {
        run_->setPrompt(tr("The analysis failed: %1").arg(outcome.error));
        emit runFinished(false);
        return;
    }
    result_ = std::move(outcome.result);
    run_->showDone(tr("Done: %1 poses recorded at %2 sample frequencies. Next shows the results.")
                       .arg(result_->poses)
                       .arg(result_->frequenciesHz.size()));
    emit run_->completeChanged();
    emit runFinished(true);
}

QString ProcedureWizard::saveReport() {
    if (!result_) {
        return tr("Nothing to save: the procedure has not finished.");
    }
    const QDir folder(setup_->reportFolder());
    try {
        (void)procedure::writeReportFiles(folder.path().toStdString(), *result_);
    } catch (const std::exception& e) {
        return QString::fromStdString(e.what());
    }
    std::vector<QPixmap> allan;
    for (std::size_t i = 0; i < result_->frequenciesHz.size(); ++i) {
        QCustomPlot plot;
        PlotStyle::apply(&plot);
        plot.resize(800, 500);
        drawAllanPlot(&plot, *result_, i);
        const QString name = folder.filePath(QStringLiteral("allan_f%1.png").arg(i + 1));
        if (!plot.savePng(name, 800, 500)) {
            return tr("Cannot write %1").arg(name);
        }
        allan.push_back(plot.toPixmap(800, 500));
    }
    const QString heat = folder.filePath(QStringLiteral("heatmap.png"));
    if (!results_->heatMap()->savePng(heat, 600, 400)) {
        return tr("Cannot write %1").arg(heat);
    }
    const QPixmap heatPixmap = results_->heatMap()->toPixmap(600, 400);

    // One page: title, verdicts, heat map and the Allan plots.
    const QString pdf = folder.filePath(QStringLiteral("report.pdf"));
    if (!ProcedureReportPdf::write(pdf, *result_, heatPixmap, allan)) {
        return tr("Cannot write %1").arg(pdf);
    }
    emit reportSaved(folder.path());
    return {};
}

} // namespace imutester::ui
