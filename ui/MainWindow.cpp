#include "MainWindow.h"

#include "AllanView.h"
#include "Banner.h"
#include "BenchThermal.h"
#include "BenchViewController.h"
#include "BoardBench.h"
#include "BoardBenchPanel.h"
#include "ConnectionBar.h"
#include "InputErrorText.h"
#include "LiveMotion.h"
#include "LiveThermal.h"
#include "MappingMemory.h"
#include "PlotExporter.h"
#include "ProcedureWizard.h"
#include "RangeSelection.h"
#include "ReproduceDialog.h"
#include "TemperatureTrace.h"
#include "ThermalView.h"
#include "TimeSeriesView.h"
#include "WarmupBanner.h"

#include "analysis/EstimatorFile.h"
#include "io/InputError.h"
#include "serial/SimulatedTransport.h"

#include "Version.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QDateTime>
#include <QDialog>
#include <QDockWidget>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QInputDialog>
#include <QItemSelectionModel>
#include <QKeyEvent>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QScreen>
#include <QSettings>
#include <QSplitter>
#include <QStatusBar>
#include <QTableView>
#include <QVBoxLayout>

#include <qcustomplot.h>

#include <algorithm>

namespace imutester::ui {
namespace {

// Room for the title bar a window manager adds (unknown before the window is shown).
constexpr int kFrameAllowance = 32;

// A default or restored geometry larger than the screen the window opens on (saved on a bigger
// screen, or grown by a widget before issue 15) is clamped to it, and moved onto it.
void clampToScreen(QWidget* window) {
    const QScreen* screen = window->screen();
    if (screen == nullptr || window->isMaximized() || window->isFullScreen()) {
        return;
    }
    const QRect available = screen->availableGeometry();
    QRect r = window->geometry();
    r.setWidth(std::min(r.width(), available.width()));
    const int maxHeight =
        std::max(available.height() - kFrameAllowance, std::min(200, available.height()));
    r.setHeight(std::min(r.height(), maxHeight));
    r.moveLeft(std::clamp(r.left(), available.left(), available.right() + 1 - r.width()));
    r.moveTop(std::clamp(r.top(), available.top(), available.bottom() + 1 - r.height()));
    window->setGeometry(r);
}

} // namespace

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent) {
    setObjectName(QStringLiteral("mainWindow"));
    setAcceptDrops(true);
    buildViews();
    buildControllers();
    buildBench();
    buildMenus();
    restoreSettings();
    updateTitle();
    qApp->installEventFilter(this);
}

// The bench's boards stop first (their views are this window's), then the controllers stop
// their threads and wait for their workers as they go (live_ first).
MainWindow::~MainWindow() {
    delete benchDock_;
}

void MainWindow::buildBench() {
    benchDock_ = new QDockWidget(tr("Board Bench"), this);
    benchDock_->setObjectName(QStringLiteral("boardBenchDock"));
    bench_ = new BoardBenchPanel(*series_, *allan_, benchDock_);
    bench_->bench().setRecordingFolder(live_->recordingFolder());
    benchDock_->setWidget(bench_);
    addDockWidget(Qt::BottomDockWidgetArea, benchDock_);
    benchDock_->hide();
    connect(bench_, &BoardBenchPanel::failed, this, &MainWindow::showError);
    // The shown bench board's temperature under the time series (issue 26), as LiveThermal's.
    // Its Thermal tab analyses that board (issue 26 item 2), not the window's own session.
    auto* benchThermal = new BenchThermal(bench_->views(), *temperature_, bench_);
    benchThermal->setThermalTab(*thermal_, *thermalView_, *allan_);
    // Motion while the window's board or the bench board shown streams (issue 26 item 0).
    liveMotion_ =
        std::make_unique<LiveMotion>(*live_, bench_->views(), *series_, buffer_, centralWidget());
    auto* layout = static_cast<QVBoxLayout*>(centralWidget()->layout());
    layout->insertWidget(layout->indexOf(range_->motionBanner()) + 1, liveMotion_->banner());
    // One board's views at a time: the bench's selected board, or the window's own session.
    connect(bench_->list()->selectionModel(), &QItemSelectionModel::currentRowChanged, this,
            [this](const QModelIndex& current) { live_->setViewsLent(current.isValid()); });
    connect(live_.get(), &LiveSessionController::replacingData, this, [this] {
        bench_->views().release();
        bench_->list()->selectionModel()->clear();
    });
    // The title and the exports follow the board shown (issue 24 item 2).
    connect(&bench_->views(), &BenchViewController::shownChanged, this, [this] {
        const BenchViewController& views = bench_->views();
        if (views.shownBoard() != nullptr) {
            exports_->setSource(views.buffer(), views.shownSource());
        } else {
            exports_->setSource(buffer_, {});
        }
        updateTitle();
    });
}

void MainWindow::setRecordingFolder(const QString& folder) {
    live_->setRecordingFolder(folder);
    bench_->bench().setRecordingFolder(folder);
}

void MainWindow::buildViews() {
    auto* central = new QWidget(this);
    auto* layout = new QVBoxLayout(central);
    layout->setContentsMargins(4, 2, 4, 4);
    layout->setSpacing(2);
    bar_ = new ConnectionBar(central);
    layout->addWidget(bar_);
    error_ = new Banner(Banner::Kind::Error, central);
    error_->setObjectName(QStringLiteral("errorBanner"));
    error_->setClosable(true);
    error_->hide();
    layout->addWidget(error_);
    timingBanner_ = new Banner(Banner::Kind::Warning, central);
    timingBanner_->setObjectName(QStringLiteral("timingBanner"));
    timingBanner_->addAction(tr("Timing Details\u2026"), [this](bool) { showTimingPanel(); });
    timingBanner_->setClosable(true);
    timingBanner_->hide();
    layout->addWidget(timingBanner_);
    unitBanner_ = new Banner(Banner::Kind::Warning, central);
    unitBanner_->setObjectName(QStringLiteral("unitBanner"));
    layout->addWidget(unitBanner_);
    warmupBanner_ = new WarmupBanner(central);
    layout->addWidget(warmupBanner_);
    splitter_ = new QSplitter(Qt::Horizontal, central);
    // The time series with the temperature strip under it (issue 26: shown with a temperature).
    auto* left = new QWidget(splitter_);
    auto* leftLayout = new QVBoxLayout(left);
    leftLayout->setContentsMargins(0, 0, 0, 0);
    leftLayout->setSpacing(0);
    series_ = new TimeSeriesView(left);
    temperature_ = new TemperatureTrace(left);
    leftLayout->addWidget(series_, 1);
    leftLayout->addWidget(temperature_);
    allan_ = new AllanView(splitter_);
    splitter_->addWidget(left);
    splitter_->addWidget(allan_);
    thermalView_ = new ThermalView(allan_);
    thermalView_->addAsTab(*allan_);
    splitter_->setStretchFactor(0, 5);
    splitter_->setStretchFactor(1, 4);
    range_ = new RangeSelection(*series_, buffer_, *allan_, central);
    layout->addWidget(range_->motionBanner());
    layout->addWidget(range_->rangeBanner());
    layout->addWidget(splitter_, 1);
    setCentralWidget(central);
}

void MainWindow::buildControllers() {
    thermal_ =
        std::make_unique<ThermalController>(*warmupBanner_, *temperature_, *allan_, *thermalView_);
    // The strip follows the time span the time series shows.
    connect(series_->plot(), &QCustomPlot::afterReplot, temperature_, [this] {
        const auto [from, to] = series_->visibleRange();
        temperature_->follow(*series_->plot(), from, to);
    });
    timing_ = std::make_unique<TimingController>(*this, *timingBanner_);
    connect(timing_.get(), &TimingController::shown, this, &MainWindow::timingShown);
    units_ = std::make_unique<UnitCheckController>(
        *unitBanner_,
        [this](std::shared_ptr<const analysis::DataSet> data) { showDataSet(std::move(data)); });
    connect(units_.get(), &UnitCheckController::applied, this,
            [](const QString& source, const std::vector<analysis::UnitSuggestion>& applied) {
                MappingMemory::rememberUnits(source, applied);
            });

    // The status bar's permanent widgets in this order: opening, exporting, recording.
    opener_ =
        std::make_unique<FileOpener>(*this, [this](std::shared_ptr<const analysis::DataSet> data) {
            showDataSet(std::move(data));
        });
    connect(opener_.get(), &FileOpener::opening, error_, &QWidget::hide);
    connect(opener_.get(), &FileOpener::failed, this, &MainWindow::showError);
    connect(opener_.get(), &FileOpener::logTimingRead, this,
            [this](const QString& source, const logs::TimingQuality& quality) {
                // The log went beside the live board, or here.
                (lastBeside_ ? lastBeside_->timing_ : timing_)->setLogTiming(source, quality);
            });
    connect(opener_.get(), &FileOpener::opened, this, &MainWindow::fileOpened);

    exports_ = std::make_unique<TimeSeriesExportController>(*this, buffer_, *series_);
    connect(exports_.get(), &TimeSeriesExportController::failed, this, &MainWindow::showError);
    connect(exports_.get(), &TimeSeriesExportController::exported, this,
            &MainWindow::timeSeriesExported);

    reports_ = std::make_unique<ReportController>(*this);
    connect(reports_.get(), &ReportController::failed, this, &MainWindow::showError);
    connect(reports_.get(), &ReportController::compared, this, &MainWindow::showComparison);

    live_ = std::make_unique<LiveSessionController>(*this, *bar_, *series_, *allan_, buffer_);
    connect(live_.get(), &LiveSessionController::replacingData, range_, &RangeSelection::clear);
    connect(bar_, &ConnectionBar::connectRequested, live_.get(),
            &LiveSessionController::connectToPort);
    connect(bar_, &ConnectionBar::disconnectRequested, live_.get(),
            &LiveSessionController::disconnectFromPort);
    connect(live_.get(), &LiveSessionController::connecting, error_, &QWidget::hide);
    connect(live_.get(), &LiveSessionController::failed, this, &MainWindow::showError);
    connect(live_.get(), &LiveSessionController::replacingData, this, [this] {
        exports_->cancel(); // its rows are about to be replaced
        data_.reset();
        units_->check(nullptr); // the file's unit banner goes with it
        thermal_->show(nullptr);
    });
    connect(live_.get(), &LiveSessionController::sessionChanged, this, &MainWindow::updateTitle);
    liveThermal_ =
        std::make_unique<LiveThermal>(*live_, *thermal_, *temperature_, *thermalView_, *allan_);
    connect(live_.get(), &LiveSessionController::samplesDisplayed, this,
            &MainWindow::samplesDisplayed);
}

void MainWindow::restoreSettings() {
    QSettings settings;
    bar_->setRememberedPort(settings
                                .value(QStringLiteral("connection/port"),
                                       QString::fromLatin1(serial::kSimulatedPortName))
                                .toString());
    bar_->setBaud(settings.value(QStringLiteral("connection/baud"), 115200).toInt());
    resize(1500, 920);
    restoreGeometry(settings.value(QStringLiteral("window/geometry")).toByteArray());
    clampToScreen(this);
    splitter_->restoreState(settings.value(QStringLiteral("window/splitter")).toByteArray());
}

void MainWindow::buildMenus() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    QAction* open = file->addAction(tr("&Open\u2026"), this, &MainWindow::openFileDialog);
    open->setShortcut(QKeySequence::Open);
    opener_->setRecentMenu(file->addMenu(tr("Open &Recent")));
    file->addSeparator();
    QAction* image =
        file->addAction(tr("&Export Image\u2026"), this, &MainWindow::exportImageDialog);
    image->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_E));
    file->addAction(tr("Export Allan &Table (CSV, JSON)\u2026"), this,
                    &MainWindow::exportAllanTableDialog);
    file->addAction(tr("Export Time &Series (CSV)\u2026"), this,
                    &MainWindow::exportTimeSeriesDialog);
    file->addAction(tr("Export for &Estimators (Kalibr, OpenVINS, VINS, ORB-SLAM3)\u2026"), this,
                    &MainWindow::exportEstimatorDialog);
    file->addSeparator();
    // Issue 25: a batch against a datasheet spec, as `imutester-cli report`.
    file->addAction(tr("&Report\u2026"), reports_.get(), &ReportController::reportDialog);
    file->addAction(tr("&Compare Recordings\u2026"), reports_.get(),
                    &ReportController::compareDialog);
    file->addSeparator();
    QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
    quit->setShortcut(QKeySequence::Quit);

    QMenu* acquisition = menuBar()->addMenu(tr("&Acquisition"));
    connectAction_ =
        acquisition->addAction(tr("&Connect / Disconnect"), bar_, &ConnectionBar::toggleConnection);
    connectAction_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_K));
    QAction* pause =
        acquisition->addAction(tr("&Pause / Resume Plots"), this, &MainWindow::togglePause);
    pause->setShortcut(QKeySequence(Qt::Key_Space));
    pause->setShortcutContext(Qt::WindowShortcut);
    QAction* benchAction = benchDock_->toggleViewAction();
    benchAction->setText(tr("Board &Bench (Several Boards)"));
    benchAction->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_B));
    acquisition->addAction(benchAction);
    acquisition->addSeparator();
    QAction* autoConnect = acquisition->addAction(tr("Connect to the &Simulated Board at Start"));
    autoConnect->setCheckable(true);
    autoConnect->setChecked(
        QSettings().value(QStringLiteral("connection/autoConnectSimulator"), true).toBool());
    connect(autoConnect, &QAction::toggled, this, [](bool on) {
        QSettings().setValue(QStringLiteral("connection/autoConnectSimulator"), on);
    });
    acquisition->addAction(tr("Recording &Folder\u2026"), this, [this] {
        const QString folder =
            QFileDialog::getExistingDirectory(this, tr("Record into"), live_->recordingFolder());
        if (!folder.isEmpty()) {
            setRecordingFolder(folder);
            QSettings().setValue(QStringLiteral("recording/folder"), folder);
        }
    });

    QMenu* view = menuBar()->addMenu(tr("&View"));
    QAction* timing =
        view->addAction(tr("&Timing Quality\u2026"), this, [this] { (void)showTimingPanel(); });
    timing->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_T));
    timing->setStatusTip(tr("Rate, jitter, gaps and duplicated timestamps of the data on screen"));
    buildToolsAndHelpMenus();
}

void MainWindow::buildToolsAndHelpMenus() {
    QMenu* tools = menuBar()->addMenu(tr("&Tools"));
    tools->addAction(tr("&Reproduce: White Noise with Repeated Readings…"), this, [this] {
        auto* dialog = findChild<ReproduceDialog*>();
        if (dialog == nullptr) {
            dialog = new ReproduceDialog(this); // non-modal, kept for the session
        }
        dialog->show();
        dialog->raise();
        dialog->run();
    });
    tools->addAction(tr("&Applicability Procedure (Rotation Test)…"), this, [this] {
        ProcedureWizardOptions options;
        options.simulatedBoard = live_->simulatorConfig();
        options.simulatedSpeed = live_->simulatorSpeed();
        auto* wizard = new ProcedureWizard(this, options); // non-modal, deleted on close
        wizard->setAttribute(Qt::WA_DeleteOnClose);
        wizard->show();
    });

    QMenu* help = menuBar()->addMenu(tr("&Help"));
    help->addAction(tr("&About IMUTester"), this, [this] {
        QMessageBox::about(this, tr("About IMUTester"),
                           tr("<b>IMUTester %1</b><p>Allan deviation workbench for inertial "
                              "sensors.</p>")
                               .arg(QString::fromLatin1(kVersion)));
    });
}

QString MainWindow::errorText() const {
    return error_->isVisible() ? error_->text() : QString();
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event) {
    if (event->mimeData()->hasUrls() && event->mimeData()->urls().first().isLocalFile()) {
        event->acceptProposedAction();
    }
}

void MainWindow::dropEvent(QDropEvent* event) {
    const QList<QUrl> urls = event->mimeData()->urls();
    if (!urls.isEmpty() && urls.first().isLocalFile()) {
        event->acceptProposedAction();
        openFile(urls.first().toLocalFile());
    }
}

void MainWindow::closeEvent(QCloseEvent* event) {
    if (fileWindow_) {
        QMainWindow::closeEvent(event); // the main window's settings stay the user's
        return;
    }
    QSettings settings;
    settings.setValue(QStringLiteral("window/geometry"), saveGeometry());
    settings.setValue(QStringLiteral("window/splitter"), splitter_->saveState());
    settings.setValue(QStringLiteral("connection/port"), bar_->port());
    settings.setValue(QStringLiteral("connection/baud"), bar_->baud());
    disconnectFromPort();
    for (MainWindow* w : fileWindows()) {
        w->close(); // the files opened beside the board go with it
    }
    QMainWindow::closeEvent(event);
}

void MainWindow::showDataSet(std::shared_ptr<const analysis::DataSet> data) {
    if (live_->acquiring() || bench_->bench().anyRunning()) {
        showBeside(std::move(data)); // never ends a recording (issue 23 item 3)
        return;
    }
    lastBeside_.clear();
    exports_->cancel();   // the rows being written are about to be replaced
    disconnectFromPort(); // a session that ended (failed, gave up): its view is replaced
    bench_->list()->selectionModel()->clear(); // and a bench board's that ended: the file's now
    data_ = std::move(data);
    timing_->followData(*data_);
    units_->check(data_);
    thermal_->show(data_);
    std::vector<analysis::AllanChannelInput> inputs;
    for (const analysis::Channel& c : data_->channels) {
        inputs.push_back({c.name, c.unit, c.values, c.sensor, true, c.store, c.column, c.scale});
    }
    allan_->setChannels(std::move(inputs), data_->tau0());
    buffer_.resetFromDataSet(*data_);
    series_->setWindowSeconds(0.0);
    series_->setPaused(false);
    series_->setBuffer(&buffer_);
    range_->showDataSet(data_);
    liveMotion_->clear(); // the file's motion is RangeSelection's
    updateTitle();
    statusBar()->showMessage(tr("%1: %2 rows at %3 Hz")
                                 .arg(QString::fromStdString(data_->source))
                                 .arg(static_cast<qulonglong>(data_->rows))
                                 .arg(data_->sampleRateHz));
}

void MainWindow::showBeside(std::shared_ptr<const analysis::DataSet> data) {
    // A QMainWindow is a window of its own even with a parent; the parent owns it.
    auto* beside = new MainWindow(this);
    beside->fileWindow_ = true;
    beside->setAttribute(Qt::WA_DeleteOnClose);
    // A view of the file only: no port to show, nothing to connect (the board is here).
    beside->bar_->hide();
    beside->connectAction_->setEnabled(false);
    beside->resize(size());
    beside->move(pos() + QPoint(48, 48));
    clampToScreen(beside);
    const QString source = QFileInfo(QString::fromStdString(data->source)).fileName();
    beside->showDataSet(std::move(data));
    beside->show();
    fileWindows_.append(beside);
    lastBeside_ = beside;
    statusBar()->showMessage(
        tr("%1 opened in a window of its own: the board goes on recording here").arg(source),
        10000);
}

QList<MainWindow*> MainWindow::fileWindows() const {
    QList<MainWindow*> open;
    for (const QPointer<MainWindow>& w : fileWindows_) {
        if (w) {
            open << w.data();
        }
    }
    return open;
}

void MainWindow::showComparison(std::shared_ptr<const judge::BatchReport> batch) {
    // One comparison window, reused: a new batch replaces the one shown.
    if (comparison_ == nullptr) {
        comparison_ = new QDialog(this);
        comparison_->setWindowTitle(tr("Comparison"));
        auto* layout = new QVBoxLayout(comparison_);
        comparisonView_ = new ComparisonView(comparison_);
        layout->addWidget(comparisonView_);
        comparison_->resize(1000, 760);
        connect(comparisonView_, &ComparisonView::unitActivated, this,
                [this](const QString& file) { openFile(file); });
    }
    comparison_->setWindowTitle(
        tr("Comparison against %1").arg(QString::fromStdString(batch->spec.name)));
    comparisonView_->setBatch(std::move(batch));
    comparison_->show();
    comparison_->raise();
}

void MainWindow::showError(const QString& message) {
    // One banner, replaced by the next message: never a pile of modal dialogs. A reader's
    // "file:line:column: expected 2 cells, found 4" says what it means for the user first.
    const QString shown = explainInputError(message);
    error_->setText(shown);
    error_->show();
    emit openFailed(shown);
}

void MainWindow::updateTitle() {
    QString title = QStringLiteral("IMUTester");
    // The bench board shown, else the port the session reads, never the box's text (issue 23
    // item 2).
    if (const QString bench = bench_ ? bench_->views().shownTitle() : QString(); !bench.isEmpty()) {
        title += QStringLiteral(" \u2014 ") + bench;
    } else if (session()) {
        title += QStringLiteral(" \u2014 ") + LiveSessionController::displayName(live_->port());
    } else if (data_) {
        title += QStringLiteral(" \u2014 ") +
                 QFileInfo(QString::fromStdString(data_->source)).fileName();
    }
    setWindowTitle(title);
}

void MainWindow::togglePause() {
    series_->setPaused(!series_->paused());
}

// ---- Images and the Allan table -------------------------------------------------------------

ExportContext MainWindow::exportContext() const {
    ExportContext context;
    if (const QString bench = bench_->views().shownSource(); !bench.isEmpty()) {
        context.source = bench; // the bench board shown (issue 24 item 2)
    } else if (session()) {
        const QString recording = recordingPath();
        context.source = recording.isEmpty() ? bar_->port() : recording;
    } else if (data_) {
        context.source = QString::fromStdString(data_->source);
    }
    for (const analysis::AllanChannelResult& ch : allan_->result().channels) {
        if (ch.error.empty()) {
            context.channels << QString::fromStdString(ch.name);
        }
    }
    return context;
}

QString MainWindow::proposedExportName(const QString& suffix) const {
    const analysis::AllanJobResult& result = allan_->result();
    const std::string_view stat = allan::statisticName(result.settings.statistic);
    return exportContext().proposedName(
        result, QString::fromLatin1(stat.data(), static_cast<qsizetype>(stat.size())), suffix);
}

QString MainWindow::exportImage(const QString& path, ImageExportDialog::Target target, QSize size,
                                double dpi) {
    QList<QCustomPlot*> plots;
    if (target != ImageExportDialog::Target::AllanPlot) {
        plots << series_->plot();
    }
    if (target != ImageExportDialog::Target::TimeSeries) {
        plots << allan_->plot();
    }
    const ExportContext context = exportContext();
    const QString title = target == ImageExportDialog::Target::TimeSeries
                              ? context.title(tr("time series"))
                              : context.title(allan_->result());
    const QString error = PlotExporter::exportImage(plots, path, size, dpi, title);
    if (!error.isEmpty()) {
        showError(error);
    } else {
        statusBar()->showMessage(tr("Wrote %1").arg(path), 5000);
    }
    return error;
}

QString MainWindow::exportAllanTable(const QString& path) {
    const QString error = PlotExporter::exportAllanTable(allan_->result(), path, exportContext());
    if (!error.isEmpty()) {
        showError(error);
    } else {
        statusBar()->showMessage(tr("Wrote %1").arg(path), 5000);
    }
    return error;
}

void MainWindow::exportImageDialog() {
    ImageExportDialog dialog(allan_->plot()->size(), 96.0, this);
    if (dialog.exec() != QDialog::Accepted) {
        return;
    }
    const QString path = QFileDialog::getSaveFileName(
        this, tr("Export image"),
        FileOpener::lastFolder() + QLatin1Char('/') + proposedExportName(QStringLiteral("png")),
        tr("PNG (*.png);;JPEG (*.jpg *.jpeg);;PDF (*.pdf);;SVG (*.svg)"));
    if (!path.isEmpty()) {
        FileOpener::rememberFolder(path);
        (void)exportImage(path, dialog.target(), dialog.size(), dialog.dpi());
    }
}

QString MainWindow::exportEstimatorFile(const QString& path, noise::ExportFormat format,
                                        noise::AxisReduction axes, double inflate) {
    if (!data_ || allan_->result().channels.empty()) {
        return tr("Open a recording with gyroscope and accelerometer axes first.");
    }
    const QString date = QDateTime::currentDateTimeUtc().toString(Qt::ISODate);
    try {
        const std::string text = analysis::estimatorFile(*data_, allan_->result(), format, axes,
                                                         inflate, date.toStdString());
        QFile file(path);
        if (!file.open(QIODevice::WriteOnly | QIODevice::Truncate) ||
            file.write(text.data(), static_cast<qint64>(text.size())) !=
                static_cast<qint64>(text.size())) {
            return tr("Cannot write %1: %2").arg(path, file.errorString());
        }
    } catch (const io::InputError& e) {
        return QString::fromStdString(e.what());
    }
    return {};
}

void MainWindow::exportEstimatorDialog() {
    bool ok = false;
    const QStringList formats{QStringLiteral("kalibr"), QStringLiteral("openvins"),
                              QStringLiteral("vins"), QStringLiteral("orbslam3")};
    const QString format = QInputDialog::getItem(this, tr("Export for estimators"), tr("Format"),
                                                 formats, 0, false, &ok);
    if (!ok) {
        return;
    }
    const QStringList reductions{QStringLiteral("worst"), QStringLiteral("mean"),
                                 QStringLiteral("x"), QStringLiteral("y"), QStringLiteral("z")};
    const QString axes =
        QInputDialog::getItem(this, tr("Export for estimators"), tr("Axes (one figure per sensor)"),
                              reductions, 0, false, &ok);
    if (!ok) {
        return;
    }
    const double inflate = QInputDialog::getDouble(this, tr("Export for estimators"),
                                                   tr("Inflation factor (1: the values as fitted)"),
                                                   1.0, 1.0, 1000.0, 2, &ok);
    if (!ok) {
        return;
    }
    const QString path = QFileDialog::getSaveFileName(
        this, tr("Export for estimators"), FileOpener::lastFolder() + QStringLiteral("/imu.yaml"),
        tr("YAML (*.yaml)"));
    if (path.isEmpty()) {
        return;
    }
    FileOpener::rememberFolder(path);
    const QString error =
        exportEstimatorFile(path, *noise::parseExportFormat(format.toStdString()),
                            *noise::parseAxisReduction(axes.toStdString()), inflate);
    if (!error.isEmpty()) {
        showError(error);
    }
}

void MainWindow::exportAllanTableDialog() {
    const QString path = QFileDialog::getSaveFileName(this, tr("Export Allan table"),
                                                      FileOpener::lastFolder() + QLatin1Char('/') +
                                                          proposedExportName(QStringLiteral("csv")),
                                                      tr("CSV (*.csv);;JSON (*.json)"));
    if (path.isEmpty()) {
        return;
    }
    FileOpener::rememberFolder(path);
    (void)exportAllanTable(path);
}

bool MainWindow::eventFilter(QObject* watched, QEvent* event) {
    if (event->type() != QEvent::ShortcutOverride || !watched->isWidgetType() ||
        static_cast<QWidget*>(watched)->window() != this) {
        return QMainWindow::eventFilter(watched, event);
    }
    const auto* key = static_cast<QKeyEvent*>(event);
    if ((key->modifiers() & Qt::ControlModifier) == 0) {
        return QMainWindow::eventFilter(watched, event);
    }
    const QKeySequence pressed(key->keyCombination());
    for (const QAction* action : menuBar()->findChildren<QAction*>()) {
        if (action->isEnabled() && action->shortcut() == pressed) {
            event->ignore(); // not the line edit's: the shortcut goes to the action
            return true;
        }
    }
    return QMainWindow::eventFilter(watched, event);
}

} // namespace imutester::ui
