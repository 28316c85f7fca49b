#include "ProcedureWizard.h"

#include "PlotStyle.h"
#include "Version.h"

#include "acquisition/AcquisitionSession.h"
#include "io/InputError.h"
#include "procedure/ProcedureReport.h"
#include "serial/Ports.h"
#include "serial/SimulatedTransport.h"

#include <QCheckBox>
#include <QDateTime>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMenu>
#include <QPageSize>
#include <QPainter>
#include <QPdfWriter>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QStandardPaths>
#include <QTableWidget>
#include <QTimer>
#include <QToolButton>
#include <QVBoxLayout>
#include <QtConcurrent>

#include <qcustomplot.h>

#include <algorithm>
#include <cmath>
#include <exception>

namespace imutester::ui {

// The setup page: everything the run needs, checked before Next.
class ProcedureSetupPage : public QWizardPage {
public:
    explicit ProcedureSetupPage(ProcedureWizard* wizard)
        : wizard_(wizard) {}
    bool isComplete() const override { return wizard_->setupError().isEmpty(); }
    bool validatePage() override {
        const QString error = wizard_->setupError();
        error_->setText(error);
        return error.isEmpty();
    }
    QLabel* error_ = nullptr;

private:
    ProcedureWizard* wizard_;
};

// The run page: complete once every recording is made and analysed.
class ProcedureRunPage : public QWizardPage {
public:
    explicit ProcedureRunPage(ProcedureWizard* wizard)
        : wizard_(wizard) {}
    void initializePage() override { wizard_->startRun(); }
    // Back: the run stops and what it wrote is removed (a half-finished run is no result).
    // (Cancel also cleans the visited pages up: it stops the run and keeps what it recorded.)
    void cleanupPage() override {
        wizard_->stopRun();
        if (!wizard_->closing_) {
            wizard_->discardRun();
        }
    }
    bool isComplete() const override { return wizard_->result_.has_value(); }

private:
    ProcedureWizard* wizard_;
};

class ProcedureResultsPage : public QWizardPage {
public:
    explicit ProcedureResultsPage(ProcedureWizard* wizard)
        : wizard_(wizard) {}
    void initializePage() override { wizard_->fillResults(); }

private:
    ProcedureWizard* wizard_;
};

namespace {

QSpinBox* spin(int low, int high, int value) {
    auto* box = new QSpinBox;
    box->setRange(low, high);
    box->setValue(value);
    return box;
}

QString hzLabel(double hz) {
    return QStringLiteral("%1 Hz").arg(hz, 0, 'g', 6);
}

// "36 min", "1 h 05 min", "45 s".
QString durationText(double seconds) {
    const long s = std::lround(std::max(0.0, seconds));
    if (s < 90) {
        return QObject::tr("%1 s").arg(s);
    }
    const long minutes = (s + 30) / 60;
    if (minutes < 60) {
        return QObject::tr("%1 min").arg(minutes);
    }
    return QObject::tr("%1 h %2 min").arg(minutes / 60).arg(minutes % 60, 2, 10, QLatin1Char('0'));
}

// "1:05"
QString clockText(double seconds) {
    const long s = std::lround(std::max(0.0, seconds));
    return QStringLiteral("%1:%2").arg(s / 60).arg(s % 60, 2, 10, QLatin1Char('0'));
}

} // namespace

ProcedureWizard::ProcedureWizard(QWidget* parent, ProcedureWizardOptions options)
    : QWizard(parent)
    , options_(options) {
    setWindowTitle(tr("Applicability Procedure"));
    setOption(QWizard::NoBackButtonOnLastPage, true);
    setOption(QWizard::NoBackButtonOnStartPage, true);

    // Setup.
    auto* setup = new ProcedureSetupPage(this);
    setup->setTitle(tr("Rotation test: setup"));
    setup->setSubTitle(tr("The seed paper's eight steps (docs/procedure.md): static recordings at "
                          "f1, 2 f1, ..., then short recordings in several poses."));
    auto* form = new QFormLayout(setup);
    port_ = new QLineEdit(QString::fromLatin1(serial::kSimulatedPortName));
    port_->setObjectName(QStringLiteral("port"));
    f1_ = new QDoubleSpinBox;
    f1_->setRange(0.1, 10000.0);
    f1_->setDecimals(2);
    f1_->setValue(15.0);
    f1_->setSuffix(QStringLiteral(" Hz"));
    steps_ = spin(1, 20, 3);
    poses_ = spin(2, 100, 6);
    dm_ = spin(1, 100000, 1);
    columns_ = spin(1, 200, 8);
    const int minimum =
        options_.developerMode ? 64 : static_cast<int>(procedure::kMinimumStaticPoints);
    staticPoints_ = spin(minimum, 100'000'000, static_cast<int>(procedure::kMinimumStaticPoints));
    posePoints_ = spin(32, 10'000'000, 300);
    commandable_ = new QCheckBox(tr("The board takes RATE and POSE commands (the simulator)"));
    commandable_->setChecked(true);
    folder_ =
        new QLineEdit(QDir(QStandardPaths::writableLocation(QStandardPaths::DocumentsLocation))
                          .filePath(QStringLiteral("IMUTester/procedure-%1")
                                        .arg(QDateTime::currentDateTime().toString(
                                            QStringLiteral("yyyyMMdd-HHmmss")))));
    // Browse: the ports found now (and the simulated board), or a typed path.
    auto* portRow = new QHBoxLayout;
    portRow->addWidget(port_, 1);
    auto* ports = new QToolButton;
    ports->setObjectName(QStringLiteral("browsePorts"));
    ports->setText(tr("Browse\u2026"));
    ports->setAccessibleName(tr("Browse ports"));
    ports->setPopupMode(QToolButton::InstantPopup);
    ports->setMenu(new QMenu(ports));
    connect(ports->menu(), &QMenu::aboutToShow, this, [this, ports] {
        QMenu* menu = ports->menu();
        menu->clear();
        QStringList names{QString::fromLatin1(serial::kSimulatedPortName)};
        try {
            for (const serial::PortInfo& p : serial::listPorts()) {
                names << QString::fromStdString(p.name);
            }
        } catch (const std::exception&) {
            // No port list on this system: the simulated board and a typed path remain.
        }
        for (const QString& name : names) {
            menu->addAction(name, this, [this, name] { port_->setText(name); });
        }
    });
    portRow->addWidget(ports);
    form->addRow(tr("Port"), portRow);
    form->addRow(tr("First sample frequency f1"), f1_);
    form->addRow(tr("Sample frequencies"), steps_);
    form->addRow(tr("Poses"), poses_);
    form->addRow(tr("Averaging factor step dm"), dm_);
    form->addRow(tr("Averaging factors per row"), columns_);
    form->addRow(tr("Points per static recording (at least 16000)"), staticPoints_);
    form->addRow(tr("Points per pose and frequency"), posePoints_);
    form->addRow(QString(), commandable_);
    auto* folderRow = new QHBoxLayout;
    folderRow->addWidget(folder_, 1);
    auto* browse = new QToolButton;
    browse->setObjectName(QStringLiteral("browseFolder"));
    browse->setText(tr("Browse\u2026"));
    browse->setAccessibleName(tr("Browse for the report folder"));
    connect(browse, &QToolButton::clicked, this, [this] {
        const QString folder = QFileDialog::getExistingDirectory(
            this, tr("Report folder"), QFileInfo(folder_->text()).absolutePath());
        if (!folder.isEmpty()) {
            folder_->setText(folder);
        }
    });
    folderRow->addWidget(browse);
    form->addRow(tr("Report folder"), folderRow);
    // What the run will take, before it starts (the defaults: about 36 minutes).
    estimate_ = new QLabel;
    estimate_->setObjectName(QStringLiteral("estimate"));
    estimate_->setWordWrap(true);
    form->addRow(tr("Duration"), estimate_);
    setup->error_ = new QLabel;
    setup->error_->setWordWrap(true);
    form->addRow(setup->error_);
    for (QSpinBox* box : {steps_, poses_, dm_, columns_, staticPoints_, posePoints_}) {
        connect(box, &QSpinBox::valueChanged, setup, [setup] {
            setup->error_->setText(QString());
            emit setup->completeChanged();
        });
    }
    connect(folder_, &QLineEdit::textChanged, setup, &QWizardPage::completeChanged);
    connect(port_, &QLineEdit::textChanged, setup, &QWizardPage::completeChanged);
    for (QSpinBox* box : {steps_, poses_, staticPoints_, posePoints_}) {
        connect(box, &QSpinBox::valueChanged, this, &ProcedureWizard::updateEstimate);
    }
    connect(f1_, &QDoubleSpinBox::valueChanged, this, &ProcedureWizard::updateEstimate);
    connect(port_, &QLineEdit::textChanged, this, &ProcedureWizard::updateEstimate);
    connect(commandable_, &QCheckBox::toggled, this, &ProcedureWizard::updateEstimate);
    setPage(SetupPageId, setup);

    // Run.
    auto* run = new ProcedureRunPage(this);
    run->setTitle(tr("Rotation test: recording"));
    auto* runLayout = new QVBoxLayout(run);
    prompt_ = new QLabel;
    prompt_->setObjectName(QStringLiteral("prompt"));
    prompt_->setWordWrap(true);
    QFont big = prompt_->font();
    big.setPointSizeF(big.pointSizeF() * 1.3);
    prompt_->setFont(big);
    progress_ = new QProgressBar;
    progress_->setRange(0, 1000);
    progress_->setAccessibleName(tr("Procedure progress"));
    detail_ = new QLabel;
    detail_->setObjectName(QStringLiteral("detail"));
    detail_->setWordWrap(true);
    // Where the run is in its plan, in words (a progress bar alone says nothing of what comes).
    stage_ = new QLabel;
    stage_->setObjectName(QStringLiteral("stage"));
    stage_->setWordWrap(true);
    runLayout->addWidget(prompt_);
    runLayout->addWidget(stage_);
    runLayout->addWidget(progress_);
    runLayout->addWidget(detail_);
    runLayout->addStretch();
    setPage(RunPageId, run);

    // Results.
    auto* results = new ProcedureResultsPage(this);
    results->setTitle(tr("Rotation test: results"));
    auto* resultsLayout = new QVBoxLayout(results);
    verdicts_ = new QLabel;
    verdicts_->setObjectName(QStringLiteral("verdicts"));
    verdicts_->setWordWrap(true);
    verdicts_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    auto* tables = new QHBoxLayout;
    resultsTable_ = new QTableWidget;
    resultsTable_->setObjectName(QStringLiteral("results"));
    resultsTable_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    predictionTable_ = new QTableWidget;
    predictionTable_->setObjectName(QStringLiteral("prediction"));
    predictionTable_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    heatMap_ = new QCustomPlot;
    heatMap_->setObjectName(QStringLiteral("heatMap"));
    heatMap_->setMinimumSize(320, 220);
    heatMap_->setAccessibleName(tr("Heat map of the Results"));
    heatScale_ = new QCPColorScale(heatMap_);
    heatScale_->setType(QCPAxis::atRight);
    heatScale_->axis()->setLabel(tr("log\u2081\u2080 Results (gauss\u00b2)"));
    heatMap_->plotLayout()->addElement(0, 1, heatScale_);
    auto* group = new QCPMarginGroup(heatMap_);
    heatMap_->axisRect()->setMarginGroup(QCP::msBottom | QCP::msTop, group);
    heatScale_->setMarginGroup(QCP::msBottom | QCP::msTop, group);
    PlotStyle::apply(heatMap_);
    auto* left = new QVBoxLayout;
    left->addWidget(new QLabel(tr("Results: variance of |B - d| over the poses (gauss²)")));
    left->addWidget(resultsTable_);
    left->addWidget(new QLabel(tr("Prediction check: observed / predicted spread")));
    left->addWidget(predictionTable_);
    auto* key = new QLabel(tr("<span style='color:#c82828'>Red</span>: the observed spread lies "
                              "outside the interval white noise predicts [low, high] \u2014 the "
                              "Allan deviation at that m does not describe the pose-to-pose "
                              "scatter. Bold in Results: the best cell."));
    key->setObjectName(QStringLiteral("predictionKey"));
    key->setWordWrap(true);
    left->addWidget(key);
    tables->addLayout(left, 3);
    tables->addWidget(heatMap_, 2);
    auto* save = new QPushButton(tr("Save Report"));
    save->setObjectName(QStringLiteral("saveReport"));
    connect(save, &QPushButton::clicked, this, [this, results] {
        const QString error = saveReport();
        results->setSubTitle(error.isEmpty() ? tr("Report saved to %1").arg(folder_->text())
                                             : error);
    });
    resultsLayout->addWidget(verdicts_);
    resultsLayout->addLayout(tables, 1);
    resultsLayout->addWidget(save, 0, Qt::AlignRight);
    setPage(ResultsPageId, results);

    timer_ = new QTimer(this);
    timer_->setInterval(50);
    connect(timer_, &QTimer::timeout, this, &ProcedureWizard::tick);
    connect(&watcher_, &QFutureWatcher<Outcome>::finished, this, &ProcedureWizard::analysed);
    connect(this, &QWizard::rejected, this, &ProcedureWizard::stopRun);
    updateEstimate();
    resize(900, 640);
}

void ProcedureWizard::done(int result) {
    closing_ = true;
    QWizard::done(result);
    closing_ = false;
}

double ProcedureWizard::estimatedSeconds() const {
    const bool simulated = port_->text() == QLatin1String(serial::kSimulatedPortName);
    const double speed = simulated && options_.simulatedSpeed > 0.0 ? options_.simulatedSpeed : 1.0;
    return procedure::plannedDeviceSeconds(driverSettings()) / speed;
}

void ProcedureWizard::updateEstimate() {
    const procedure::DriverSettings s = driverSettings();
    const double total = procedure::plannedDeviceSeconds(s);
    procedure::DriverSettings still = s;
    still.poses = 0;
    const double stillSeconds = procedure::plannedDeviceSeconds(still);
    QString text = tr("About %1: the static recordings %2, then %3 poses of about %4 each.")
                       .arg(durationText(total), durationText(stillSeconds))
                       .arg(s.poses)
                       .arg(durationText((total - stillSeconds) / static_cast<double>(s.poses)));
    if (!commandable_->isChecked()) {
        text += tr(" Turning the board by hand and setting each rate add to it.");
    }
    const bool simulated = port_->text() == QLatin1String(serial::kSimulatedPortName);
    if (simulated && options_.simulatedSpeed != 1.0) {
        text += tr(" The simulated board runs %1 times faster: about %2.")
                    .arg(options_.simulatedSpeed)
                    .arg(durationText(estimatedSeconds()));
    }
    estimate_->setText(text);
}

bool ProcedureWizard::hasApplicableRow() const {
    return result_ && std::any_of(result_->verdicts.begin(), result_->verdicts.end(),
                                  [](const auto& v) { return v.applicable; });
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

procedure::DriverSettings ProcedureWizard::driverSettings() const {
    procedure::DriverSettings s;
    s.f1Hz = f1_->value();
    s.steps = static_cast<std::size_t>(steps_->value());
    s.poses = static_cast<std::size_t>(poses_->value());
    s.staticPoints = static_cast<std::size_t>(staticPoints_->value());
    s.posePoints = static_cast<std::size_t>(posePoints_->value());
    s.developerMode = options_.developerMode;
    s.commandRate = commandable_->isChecked();
    s.commandPose = commandable_->isChecked();
    s.port = port_->text().toStdString();
    s.appVersion = kVersion;
    s.recordingsFolder = QDir(folder_->text()).filePath(QStringLiteral("recordings")).toStdString();
    return s;
}

procedure::AnalysisSettings ProcedureWizard::analysisSettings() const {
    procedure::AnalysisSettings a;
    a.dm = dm_->value();
    a.columns = static_cast<std::size_t>(columns_->value());
    if (options_.developerMode) {
        a.minimumStaticPoints = 0;
    }
    return a;
}

void ProcedureWizard::setRun(const QString& port, double f1Hz, int steps, int poses,
                             int staticPoints, int posePoints, const QString& reportFolder) {
    port_->setText(port);
    f1_->setValue(f1Hz);
    steps_->setValue(steps);
    poses_->setValue(poses);
    staticPoints_->setValue(staticPoints);
    posePoints_->setValue(posePoints);
    folder_->setText(reportFolder);
}

QString ProcedureWizard::setupError() const {
    if (port_->text().trimmed().isEmpty()) {
        return tr("Choose a port (or \"%1\").")
            .arg(QString::fromLatin1(serial::kSimulatedPortName));
    }
    if (folder_->text().trimmed().isEmpty()) {
        return tr("Choose a report folder.");
    }
    if (f1_->value() * steps_->value() > 10000.0) {
        return tr("The rates f1 .. %1 f1 must stay below 10000 Hz.").arg(steps_->value());
    }
    const int largest = 1 + (columns_->value() - 1) * dm_->value();
    if (posePoints_->value() < 2 * largest) {
        return tr("%1 points per pose give fewer than two averages of the largest factor m = %2.")
            .arg(posePoints_->value())
            .arg(largest);
    }
    if (5 * largest + 1 > staticPoints_->value()) {
        return tr("The static recording is too short for m = %1.").arg(largest);
    }
    return {};
}

void ProcedureWizard::startRun() {
    watcher_.waitForFinished(); // an analysis still reading the previous driver's recordings
    analysing_ = false;
    stopRun();
    result_.reset();
    runError_.clear();
    const procedure::DriverSettings settings = driverSettings();
    runFolder_ = folder_->text();
    createdRunFolder_ = !QFileInfo::exists(runFolder_);
    if (!QDir().mkpath(QString::fromStdString(settings.recordingsFolder))) {
        runError_ = tr("Cannot create the report folder %1.").arg(folder_->text());
        prompt_->setText(runError_);
        emit runFinished(false);
        return;
    }
    acquisition::SessionSettings session;
    session.port.port = settings.port;
    session.port.baud = 115200;
    session.recordingPath =
        QDir(folder_->text()).filePath(QStringLiteral("session.csv")).toStdString();
    session.appVersion = kVersion;
    if (settings.commandRate) {
        session.startupCommands = {QStringLiteral("RATE %1").arg(settings.f1Hz).toStdString()};
    }
    serial::TransportFactory factory;
    if (port_->text() == QLatin1String(serial::kSimulatedPortName)) {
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
        runError_ =
            tr("Cannot start on %1: %2").arg(port_->text(), QString::fromStdString(e.what()));
        prompt_->setText(runError_);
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
    progress_->setValue(static_cast<int>(std::lround(s.progress * 1000.0)));
    prompt_->setText(
        QString::fromStdString(s.step == procedure::DriverStep::Failed ? s.error : s.prompt));
    QString detail = tr("Poses done: %1 of %2").arg(s.posesDone).arg(driver_->settings().poses);
    if (s.pointsNeeded > 0) {
        detail += tr(" — points %1 of %2").arg(s.points).arg(s.pointsNeeded);
    }
    detail += tr(" — measured rate %1 Hz").arg(s.measuredRateHz, 0, 'f', 2);
    detail += tr(" — %1 elapsed, about %2 left")
                  .arg(clockText(static_cast<double>(runClock_.elapsed()) * 1e-3),
                       clockText(s.secondsLeft));
    if (s.restarts > 0) {
        detail += tr(" — %1 recordings restarted").arg(s.restarts);
    }
    detail_->setText(detail);
    const procedure::DriverSettings& plan = driver_->settings();
    const QString frequency = tr("f%1 = %2 (%3 of %4)")
                                  .arg(s.frequency + 1)
                                  .arg(hzLabel(driver_->frequencyHz(s.frequency)))
                                  .arg(s.frequency + 1)
                                  .arg(plan.steps);
    const QString step = QString::fromLatin1(procedure::driverStepName(s.step));
    stage_->setText(s.posing ? tr("Poses: %1, pose %2 of %3 at %4")
                                   .arg(step)
                                   .arg(s.pose + 1)
                                   .arg(plan.poses)
                                   .arg(frequency)
                             : tr("Static recordings: %1 at %2").arg(step, frequency));
    if (s.step == procedure::DriverStep::Failed) {
        timer_->stop();
        session_->stop();
        runError_ = QString::fromStdString(s.error);
        emit runFinished(false);
        return;
    }
    if (s.step == procedure::DriverStep::Recorded && !analysing_) {
        timer_->stop();
        session_->stop();
        analysing_ = true;
        prompt_->setText(tr("Analysing…"));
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
        runError_ = outcome.error;
        prompt_->setText(tr("The analysis failed: %1").arg(outcome.error));
        emit runFinished(false);
        return;
    }
    result_ = std::move(outcome.result);
    progress_->setValue(1000);
    prompt_->setText(tr("Done: %1 poses recorded at %2 sample frequencies. Next shows the results.")
                         .arg(result_->poses)
                         .arg(result_->frequenciesHz.size()));
    emit page(RunPageId)->completeChanged();
    emit runFinished(true);
}

QString ProcedureWizard::verdictText() const {
    if (!result_) {
        return {};
    }
    QString text;
    for (std::size_t i = 0; i < result_->verdicts.size(); ++i) {
        const auto& v = result_->verdicts[i];
        text += tr("f%1 = %2: %3 — %4\n")
                    .arg(i + 1)
                    .arg(hzLabel(result_->frequenciesHz[i]))
                    .arg(v.applicable ? tr("applicable") : tr("not applicable"))
                    .arg(QString::fromStdString(v.reason));
    }
    if (!hasApplicableRow()) {
        return text + tr("No sample frequency is applicable, so there is no best cell: lower the "
                         "polling rate to the sensor's output data rate and run again.");
    }
    const std::size_t col = result_->best.col;
    text +=
        tr("Best cell: f%1, %2")
            .arg(result_->best.row + 1)
            .arg(col < result_->factors.size() ? QStringLiteral("m = %1").arg(result_->factors[col])
                                               : tr("the curve's maximum"));
    return text;
}

void ProcedureWizard::fillResults() {
    if (!result_) {
        return;
    }
    const auto& r = *result_;
    const int rows = static_cast<int>(r.frequenciesHz.size());
    const int cols = static_cast<int>(r.factors.size()) + 1;
    QStringList rowNames;
    for (const double f : r.frequenciesHz) {
        rowNames << hzLabel(f);
    }
    QStringList colNames;
    for (const std::int64_t m : r.factors) {
        colNames << QStringLiteral("m = %1").arg(m);
    }
    resultsTable_->setRowCount(rows);
    resultsTable_->setColumnCount(cols);
    resultsTable_->setVerticalHeaderLabels(rowNames);
    resultsTable_->setHorizontalHeaderLabels(colNames + QStringList{tr("max")});
    predictionTable_->setRowCount(rows);
    predictionTable_->setColumnCount(cols - 1);
    predictionTable_->setVerticalHeaderLabels(rowNames);
    predictionTable_->setHorizontalHeaderLabels(colNames);
    for (int i = 0; i < rows; ++i) {
        for (int j = 0; j < cols; ++j) {
            auto* item = new QTableWidgetItem(QString::number(
                r.results[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)], 'g', 3));
            if (hasApplicableRow() && static_cast<std::size_t>(i) == r.best.row &&
                static_cast<std::size_t>(j) == r.best.col) {
                QFont bold = item->font();
                bold.setBold(true);
                item->setFont(bold);
                item->setToolTip(tr("best cell"));
            }
            resultsTable_->setItem(i, j, item);
        }
        for (int j = 0; j + 1 < cols; ++j) {
            const auto& c = r.prediction[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
            auto* item = new QTableWidgetItem(QStringLiteral("%1 [%2, %3]")
                                                  .arg(c.ratio, 0, 'f', 3)
                                                  .arg(c.low, 0, 'f', 3)
                                                  .arg(c.high, 0, 'f', 3));
            item->setForeground(c.within ? palette().text().color() : QColor(200, 40, 40));
            predictionTable_->setItem(i, j, item);
        }
    }
    resultsTable_->resizeColumnsToContents();
    predictionTable_->resizeColumnsToContents();

    heatMap_->clearPlottables();
    auto* map = new QCPColorMap(heatMap_->xAxis, heatMap_->yAxis);
    map->setName(QStringLiteral("results"));
    map->data()->setSize(cols, rows);
    map->data()->setRange(QCPRange(0, cols - 1), QCPRange(1, rows));
    for (int i = 0; i < rows; ++i) {
        for (int j = 0; j < cols; ++j) {
            // log10: the cells span decades; the darkest is the best
            map->data()->setCell(
                j, i,
                std::log10(r.results[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)]));
        }
    }
    map->setGradient(QCPColorGradient(QCPColorGradient::gpThermal));
    map->setInterpolate(false);
    map->setColorScale(heatScale_); // the scale shows what a colour means
    map->rescaleDataRange(true);
    // Ticks named as the table's rows and columns.
    QSharedPointer<QCPAxisTickerText> columnTicks(new QCPAxisTickerText);
    for (int j = 0; j < cols; ++j) {
        columnTicks->addTick(
            j, j + 1 < cols ? QString::number(r.factors[static_cast<std::size_t>(j)]) : tr("max"));
    }
    QSharedPointer<QCPAxisTickerText> rowTicks(new QCPAxisTickerText);
    for (int i = 0; i < rows; ++i) {
        rowTicks->addTick(i + 1, rowNames[i]);
    }
    heatMap_->xAxis->setTicker(columnTicks);
    heatMap_->yAxis->setTicker(rowTicks);
    heatMap_->xAxis->setLabel(tr("averaging factor m"));
    heatMap_->yAxis->setLabel(tr("sample frequency"));
    heatMap_->rescaleAxes();
    heatMap_->xAxis->setRange(-0.5, cols - 0.5);
    heatMap_->yAxis->setRange(0.5, rows + 0.5);
    heatMap_->replot();
    verdicts_->setText(verdictText());
}

void ProcedureWizard::drawAllanPlot(QCustomPlot* plot, std::size_t row) const {
    const auto& curve = result_->curves[row];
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
    plot->xAxis->setLabel(tr("tau (s)"));
    plot->yAxis->setLabel(tr("OADEV (gauss)"));
    plot->legend->setVisible(true);
    plot->plotLayout()->insertRow(0);
    plot->plotLayout()->addElement(
        0, 0,
        new QCPTextElement(plot,
                           tr("f%1 = %2").arg(row + 1).arg(hzLabel(result_->frequenciesHz[row]))));
    plot->rescaleAxes();
    plot->replot();
}

QString ProcedureWizard::saveReport() {
    if (!result_) {
        return tr("Nothing to save: the procedure has not finished.");
    }
    const QDir folder(folder_->text());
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
        drawAllanPlot(&plot, i);
        const QString name = folder.filePath(QStringLiteral("allan_f%1.png").arg(i + 1));
        if (!plot.savePng(name, 800, 500)) {
            return tr("Cannot write %1").arg(name);
        }
        allan.push_back(plot.toPixmap(800, 500));
    }
    const QString heat = folder.filePath(QStringLiteral("heatmap.png"));
    if (!heatMap_->savePng(heat, 600, 400)) {
        return tr("Cannot write %1").arg(heat);
    }
    const QPixmap heatPixmap = heatMap_->toPixmap(600, 400);

    // One page: title, verdicts, heat map and the Allan plots.
    const QString pdf = folder.filePath(QStringLiteral("report.pdf"));
    QPdfWriter writer(pdf);
    writer.setPageSize(QPageSize(QPageSize::A4));
    writer.setResolution(150);
    writer.setTitle(tr("IMUTester applicability procedure"));
    QPainter painter;
    if (!painter.begin(&writer)) {
        return tr("Cannot write %1").arg(pdf);
    }
    const QRect page = painter.viewport();
    const int margin = page.width() / 20;
    QRect area = page.adjusted(margin, margin, -margin, -margin);
    QFont title = painter.font();
    title.setPointSize(16);
    title.setBold(true);
    painter.setFont(title);
    painter.drawText(
        area, Qt::AlignTop | Qt::AlignLeft,
        tr("Applicability of the Allan plot — rotation test (%1 poses)").arg(result_->poses));
    QFont body = painter.font();
    body.setPointSize(10); // 8 pt read as tiny on paper (issue 15)
    body.setBold(false);
    painter.setFont(body);
    const int titleHeight = area.height() / 20;
    const QRect text(area.left(), area.top() + titleHeight, area.width(), area.height() / 6);
    painter.drawText(text, Qt::AlignTop | Qt::AlignLeft | Qt::TextWordWrap, verdictText());
    int y = text.bottom() + margin / 2;
    const int heatWidth = area.width() / 2;
    painter.drawPixmap(QRect(area.left(), y, heatWidth, heatWidth * 2 / 3), heatPixmap);
    // Next to the heat map: Results and the prediction ratio at m = 1 as numbers.
    QString numbers = tr("Results (gauss²), columns m = ");
    for (const std::int64_t m : result_->factors) {
        numbers += QString::number(m) + QLatin1Char(' ');
    }
    numbers += tr("max\n");
    for (std::size_t i = 0; i < result_->results.size(); ++i) {
        numbers += hzLabel(result_->frequenciesHz[i]) + QLatin1Char(':');
        for (const double v : result_->results[i]) {
            numbers += QLatin1Char(' ') + QString::number(v, 'g', 2);
        }
        const auto& p = result_->prediction[i].front();
        numbers += tr("\n    spread/prediction at m = 1: %1 [%2, %3]\n")
                       .arg(p.ratio, 0, 'f', 3)
                       .arg(p.low, 0, 'f', 3)
                       .arg(p.high, 0, 'f', 3);
    }
    painter.drawText(QRect(area.left() + heatWidth + margin / 2, y,
                           area.width() - heatWidth - margin / 2, heatWidth * 2 / 3),
                     Qt::AlignTop | Qt::AlignLeft | Qt::TextWordWrap, numbers);
    y += heatWidth * 2 / 3 + margin / 2;
    const int cell = area.width() / 2;
    for (std::size_t i = 0; i < allan.size() && i < 4; ++i) {
        const int x = area.left() + static_cast<int>(i % 2) * cell;
        const int yy = y + static_cast<int>(i / 2) * (cell * 5 / 8);
        if (yy + cell * 5 / 8 > area.bottom()) {
            break;
        }
        painter.drawPixmap(QRect(x, yy, cell, cell * 5 / 8), allan[i]);
    }
    painter.end();
    emit reportSaved(folder.path());
    return {};
}

} // namespace imutester::ui
