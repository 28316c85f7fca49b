#include "MainWindow.h"

#include "AllanView.h"
#include "Banner.h"
#include "ColumnMappingDialog.h"
#include "ConnectionBar.h"
#include "ElidedLabel.h"
#include "InputErrorText.h"
#include "PlotExporter.h"
#include "ProcedureWizard.h"
#include "ReproduceDialog.h"
#include "TimeSeriesView.h"
#include "TimingPanel.h"

#include "analysis/LiveAnalysis.h"
#include "io/InputError.h"
#include "logs/LogReader.h"
#include "logstore/LogStore.h"
#include "recording/RecordingError.h"
#include "serial/SimulatedTransport.h"
#include "store/TableImport.h"

#include "Version.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QDateTime>
#include <QDir>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QProgressBar>
#include <QScreen>
#include <QSettings>
#include <QSplitter>
#include <QStandardPaths>
#include <QStatusBar>
#include <QToolButton>
#include <QVBoxLayout>
#include <QtConcurrent>

#include <qcustomplot.h>

#include <algorithm>
#include <array>
#include <exception>
#include <numbers>
#include <thread>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace imutester::ui {
namespace {

constexpr int kMaxRecent = 8;
// Whether a log's rad/s are shown as deg/s (the topic picker's choice, remembered).
const QString kDegreesSetting = QStringLiteral("units/angularRateInDegrees");
constexpr int kDisplayTickMs = 33;      // about 30 Hz
constexpr qint64 kDisplayBudgetMs = 15; // reading new rows on one display tick, at most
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
    livePool_.setMaxThreadCount(1);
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
    splitter_ = new QSplitter(Qt::Horizontal, central);
    series_ = new TimeSeriesView(splitter_);
    allan_ = new AllanView(splitter_);
    splitter_->addWidget(series_);
    splitter_->addWidget(allan_);
    splitter_->setStretchFactor(0, 5);
    splitter_->setStretchFactor(1, 4);
    layout->addWidget(splitter_, 1);
    setCentralWidget(central);
    buildMenus();

    connect(&loader_, &QFutureWatcher<LoadResult>::finished, this, &MainWindow::loadFinished);
    connect(&timingWatcher_, &QFutureWatcher<logs::TimingQuality>::finished, this, [this] {
        statusBar()->clearMessage();
        if (auto* panel = findChild<TimingPanel*>(); panel != nullptr) {
            presentTiming(*panel, timingPendingSource_, timingWatcher_.result());
        }
    });
    loadWidget_ = new QWidget(this);
    auto* loadLayout = new QHBoxLayout(loadWidget_);
    loadLayout->setContentsMargins(0, 0, 0, 0);
    loadLabel_ = new QLabel(loadWidget_);
    loadBar_ = new QProgressBar(loadWidget_);
    loadBar_->setRange(0, 1000);
    loadBar_->setTextVisible(false);
    loadBar_->setFixedWidth(160);
    auto* cancelLoad = new QToolButton(loadWidget_);
    cancelLoad->setText(tr("Cancel"));
    cancelLoad->setAccessibleName(tr("Cancel opening the file"));
    connect(cancelLoad, &QToolButton::clicked, this, &MainWindow::cancelLoading);
    loadLayout->addWidget(loadLabel_);
    loadLayout->addWidget(loadBar_);
    loadLayout->addWidget(cancelLoad);
    statusBar()->addPermanentWidget(loadWidget_);
    loadWidget_->hide();
    exportWidget_ = new QWidget(this);
    auto* exportLayout = new QHBoxLayout(exportWidget_);
    exportLayout->setContentsMargins(0, 0, 0, 0);
    exportLayout->addWidget(new QLabel(tr("Exporting the time series\u2026"), exportWidget_));
    exportBar_ = new QProgressBar(exportWidget_);
    exportBar_->setRange(0, 1000);
    exportBar_->setTextVisible(false);
    exportBar_->setFixedWidth(160);
    exportLayout->addWidget(exportBar_);
    auto* cancelExport = new QToolButton(exportWidget_);
    cancelExport->setText(tr("Cancel"));
    cancelExport->setAccessibleName(tr("Cancel the export"));
    connect(cancelExport, &QToolButton::clicked, this, [this] {
        if (export_) {
            export_->cancel();
            endExport(QStringLiteral("cancelled"));
        }
    });
    exportLayout->addWidget(cancelExport);
    statusBar()->addPermanentWidget(exportWidget_);
    exportWidget_->hide();
    exportTimer_.setInterval(0);
    connect(&exportTimer_, &QTimer::timeout, this, &MainWindow::exportStep);
    loadTimer_.setInterval(100);
    connect(&loadTimer_, &QTimer::timeout, this, [this] {
        if (loadProgress_) {
            loadBar_->setValue(static_cast<int>(1000.0 * loadProgress_->load()));
        }
    });
    connect(bar_, &ConnectionBar::connectRequested, this, &MainWindow::connectToPort);
    connect(bar_, &ConnectionBar::disconnectRequested, this, &MainWindow::disconnectFromPort);
    connect(&displayTimer_, &QTimer::timeout, this, &MainWindow::displayTick);
    displayTimer_.setInterval(kDisplayTickMs);
    connect(&analysisTimer_, &QTimer::timeout, this, &MainWindow::startLiveAnalysis);
    analysisTimer_.setInterval(3000);
    connect(&liveWatcher_, &QFutureWatcher<analysis::AllanJobResult>::finished, this,
            &MainWindow::liveAnalysisFinished);
    connect(allan_, &AllanView::settingsChanged, this, [this] {
        analysisWanted_ = true;
        startLiveAnalysis();
    });

    QSettings settings;
    bar_->setPort(settings
                      .value(QStringLiteral("connection/port"),
                             QString::fromLatin1(serial::kSimulatedPortName))
                      .toString());
    bar_->setBaud(settings.value(QStringLiteral("connection/baud"), 115200).toInt());
    recordingFolder_ =
        settings
            .value(QStringLiteral("recording/folder"),
                   QStandardPaths::writableLocation(QStandardPaths::DocumentsLocation) +
                       QStringLiteral("/IMUTester"))
            .toString();
    resize(1500, 920);
    restoreGeometry(settings.value(QStringLiteral("window/geometry")).toByteArray());
    clampToScreen(this);
    splitter_->restoreState(settings.value(QStringLiteral("window/splitter")).toByteArray());
    updateTitle();
}

void MainWindow::setRecordingIndicator(bool recording) {
    // Permanent: a temporary message (an export's "Wrote ...") must not hide that recording
    // goes on (issue 15).
    if (recordingIndicator_ == nullptr) {
        recordingIndicator_ = new ElidedLabel(this);
        recordingIndicator_->setObjectName(QStringLiteral("recordingIndicator"));
        recordingIndicator_->setSizePolicy(QSizePolicy::Preferred, QSizePolicy::Preferred);
        recordingIndicator_->setMinimumWidth(30 * fontMetrics().averageCharWidth());
        statusBar()->addPermanentWidget(recordingIndicator_);
    }
    recordingIndicator_->setText(recording ? tr("\u25cf Recording to %1").arg(recordingPath_)
                                           : tr("Not recording (last: %1)").arg(recordingPath_));
    recordingIndicator_->setVisible(true);
}

MainWindow::~MainWindow() {
    displayTimer_.stop();
    if (session_) {
        session_->stop(); // joins the session's threads before anything they post to goes
    }
    liveWatcher_.waitForFinished();
    loader_.waitForFinished();
    timingWatcher_.waitForFinished();
}

void MainWindow::buildMenus() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    QAction* open = file->addAction(tr("&Open\u2026"), this, &MainWindow::openFileDialog);
    open->setShortcut(QKeySequence::Open);
    recentMenu_ = file->addMenu(tr("Open &Recent"));
    rebuildRecentMenu();
    file->addSeparator();
    QAction* image =
        file->addAction(tr("&Export Image\u2026"), this, &MainWindow::exportImageDialog);
    image->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_E));
    file->addAction(tr("Export Allan &Table (CSV, JSON)\u2026"), this,
                    &MainWindow::exportAllanTableDialog);
    file->addAction(tr("Export Time &Series (CSV)\u2026"), this,
                    &MainWindow::exportTimeSeriesDialog);
    file->addSeparator();
    QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
    quit->setShortcut(QKeySequence::Quit);

    QMenu* acquisition = menuBar()->addMenu(tr("&Acquisition"));
    QAction* connectAction =
        acquisition->addAction(tr("&Connect / Disconnect"), bar_, &ConnectionBar::toggleConnection);
    connectAction->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_K));
    QAction* pause =
        acquisition->addAction(tr("&Pause / Resume Plots"), this, &MainWindow::togglePause);
    pause->setShortcut(QKeySequence(Qt::Key_Space));
    pause->setShortcutContext(Qt::WindowShortcut);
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
            QFileDialog::getExistingDirectory(this, tr("Record into"), recordingFolder_);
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
        options.simulatedBoard = simConfig_;
        options.simulatedSpeed = simSpeed_;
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

QStringList MainWindow::recentFiles() const {
    return QSettings().value(QStringLiteral("files/recent")).toStringList();
}

void MainWindow::addRecentFile(const QString& path) {
    QStringList recent = recentFiles();
    const QString absolute = QFileInfo(path).absoluteFilePath();
    recent.removeAll(absolute);
    recent.prepend(absolute);
    while (recent.size() > kMaxRecent) {
        recent.removeLast();
    }
    QSettings().setValue(QStringLiteral("files/recent"), recent);
    rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu() {
    recentMenu_->clear();
    const QStringList recent = recentFiles();
    for (const QString& path : recent) {
        recentMenu_->addAction(QFileInfo(path).fileName(), this, [this, path] { openFile(path); })
            ->setToolTip(path);
    }
    recentMenu_->setEnabled(!recent.isEmpty());
}

QString MainWindow::lastFolder() const {
    return QSettings().value(QStringLiteral("files/lastFolder"), QDir::homePath()).toString();
}

void MainWindow::rememberFolder(const QString& path) {
    QSettings().setValue(QStringLiteral("files/lastFolder"), QFileInfo(path).absolutePath());
}

void MainWindow::openFileDialog() {
    const QString path = QFileDialog::getOpenFileName(
        this, tr("Open a recording, a numeric text file or an IMU log"), lastFolder(),
        tr("Recordings, tables and logs (*.csv *.txt *.dat *.tsv *.ulg *.bag *.mcap *.db3 "
           "metadata.yaml);;Text tables (*.csv *.txt *.dat *.tsv);;PX4 ULog (*.ulg);;ROS 1 "
           "bags (*.bag);;ROS 2 bags (*.mcap *.db3 metadata.yaml);;All files (*)"));
    if (!path.isEmpty()) {
        openFile(path);
    }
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
    QSettings settings;
    settings.setValue(QStringLiteral("window/geometry"), saveGeometry());
    settings.setValue(QStringLiteral("window/splitter"), splitter_->saveState());
    settings.setValue(QStringLiteral("connection/port"), bar_->port());
    settings.setValue(QStringLiteral("connection/baud"), bar_->baud());
    disconnectFromPort();
    QMainWindow::closeEvent(event);
}

namespace {

// The time series' block extremes of a big file's columns as the mapping dialog proposes them
// (and |B| of its magnetometer axes), computed on the loading worker and kept in the store's
// derived cache: showing the file, and reopening it, then costs the GUI thread no pass over the
// rows. A mapping that differs computes what it lacks when it is shown.
void precomputeTimeSeries(const store::ImportedTable& imported,
                          const analysis::ColumnMapping& mapping) {
    std::vector<std::array<int, 3>> sets;
    try {
        const analysis::DataSet proposal = analysis::makeDataSet(imported, mapping);
        for (const analysis::Channel& c : proposal.channels) {
            sets.push_back({c.column, -1, -1});
        }
        const analysis::Channel* m[3] = {proposal.channel("mx"), proposal.channel("my"),
                                         proposal.channel("mz")};
        if (m[0] != nullptr && m[1] != nullptr && m[2] != nullptr) {
            sets.push_back({m[0]->column, m[1]->column, m[2]->column});
        }
    } catch (const std::exception&) {
        return; // the mapping's own error comes when the user confirms it
    }
    TimeSeriesBuffer::precomputeExtremes(*imported.store, sets,
                                         std::max(1u, std::thread::hardware_concurrency()));
}

} // namespace

void MainWindow::startLoading(const QString& path, std::function<LoadResult()> work) {
    error_->hide();
    loadingPath_ = path;
    loader_.setFuture(QtConcurrent::run(std::move(work)));
    // Progress in the status bar, not a dialog: the column mapping that follows is the only
    // modal step of opening a file (issue 15: two modal dialogs competed).
    loadLabel_->setText(tr("Opening %1…").arg(QFileInfo(path).fileName()));
    loadBar_->setValue(0);
    loadWidget_->show();
    loadTimer_.start();
}

bool MainWindow::refuseWhileOpening(const QString& path) {
    if (!loader_.isRunning()) {
        return false;
    }
    showError(tr("Still opening %1; open %2 when it is done (or cancel it in the status bar).")
                  .arg(loadingPath_, path));
    return true;
}

void MainWindow::openFile(const QString& path, std::optional<analysis::ColumnMapping> mapping) {
    if (refuseWhileOpening(path)) {
        return;
    }
    if (logs::isLogFile(path.toStdString())) {
        if (!mapping) {
            openLog(path);
            return;
        }
        // A log named with its columns (the command line): its IMU topic, no dialog.
        LogSelection selection;
        selection.columns = mapping->columns;
        selection.angularRateInDegrees = QSettings().value(kDegreesSetting, true).toBool();
        openLog(path, selection);
        return;
    }
    loadingMapping_ = std::move(mapping);
    loadingLog_.reset();
    const std::string file = path.toStdString();
    loadProgress_ = std::make_shared<std::atomic<double>>(0.0);
    loadCancel_ = std::make_shared<std::atomic<bool>>(false);
    store::ImportOptions options = importOptions_;
    // A small file parses in a blink: only big ones leave a cached store behind (as the CLI).
    if (QFileInfo(path).size() < (qint64{16} << 20) && options.cacheFolder.empty()) {
        options.useCache = false;
    }
    // Parsed once into a store (both cores, cached by size and mtime, so reopening is
    // immediate): nothing of the file is held in memory here (issue 12).
    startLoading(path, [file, options, progress = loadProgress_, cancel = loadCancel_]() {
        LoadResult r;
        store::ImportProgress report;
        report.progress = [progress](double fraction) { progress->store(fraction); };
        report.cancel = cancel.get();
        try {
            r.imported = store::importTable(file, options, report);
            r.proposal = analysis::defaultMapping(*r.imported);
            if (options.useCache) {
                precomputeTimeSeries(*r.imported, *r.proposal);
            }
        } catch (const store::ImportCancelled&) {
            r.cancelled = true;
        } catch (const std::exception& e) {
            r.error = QString::fromStdString(e.what());
        }
        return r;
    });
}

void MainWindow::openLog(const QString& path, std::optional<LogSelection> selection) {
    if (refuseWhileOpening(path)) {
        return;
    }
    loadingMapping_.reset();
    loadingLog_ = std::move(selection);
    const std::string file = path.toStdString();
    loadProgress_ = std::make_shared<std::atomic<double>>(0.0);
    loadCancel_ = std::make_shared<std::atomic<bool>>(false);
    if (!loadingLog_) {
        // One pass over the log lists its topics, with progress; Cancel stops it.
        startLoading(path, [file, progress = loadProgress_, cancel = loadCancel_]() {
            LoadResult r;
            logs::ReadProgress report;
            report.progress = [progress](double fraction) { progress->store(fraction); };
            report.cancel = cancel.get();
            try {
                r.contents =
                    std::make_shared<const logs::LogContents>(logs::listTopics(file, &report));
            } catch (const logs::ReadCancelled&) {
                r.cancelled = true;
            } catch (const std::exception& e) {
                r.error = QString::fromStdString(e.what());
            }
            return r;
        });
        return;
    }
    store::ImportOptions options = importOptions_;
    // As for tables: only big logs leave a cached store behind (a rosbag2 folder has no size).
    if (QFileInfo(path).isFile() && QFileInfo(path).size() < (qint64{16} << 20) &&
        options.cacheFolder.empty()) {
        options.useCache = false;
    }
    // One streaming pass into a store (cached, so reopening is immediate): the window holds
    // none of the log's samples in memory (issues 12 and 13).
    startLoading(path, [file, options, selection = *loadingLog_, progress = loadProgress_,
                        cancel = loadCancel_]() {
        LoadResult r;
        r.fromLog = true;
        logs::ReadProgress report;
        report.progress = [progress](double fraction) { progress->store(fraction); };
        report.cancel = cancel.get();
        try {
            logs::ReadOptions read;
            read.topic = selection.topic;
            read.columns = selection.columns;
            read.csvTimeUnit = selection.csvTimeUnit;
            read.report = &report;
            r.imported = logstore::importLog(file, read, options);
            r.logTiming = logstore::storedTiming(*r.imported->store);
            if (options.useCache) {
                precomputeTimeSeries(*r.imported, analysis::defaultMapping(r.imported->table));
            }
        } catch (const logs::ReadCancelled&) {
            r.imported.reset();
            r.cancelled = true;
        } catch (const std::exception& e) {
            r.imported.reset();
            r.error = QString::fromStdString(e.what());
        }
        return r;
    });
}

void MainWindow::cancelLoading() {
    if (loadCancel_) {
        loadCancel_->store(true);
    }
}

void MainWindow::loadFinished() {
    loadTimer_.stop();
    loadWidget_->hide();
    LoadResult r = loader_.result();
    const QString path = loadingPath_;
    loadingPath_.clear();
    if (r.cancelled) {
        statusBar()->showMessage(tr("Opening %1 cancelled").arg(path), 5000);
        return;
    }
    if (r.contents || r.fromLog) {
        logLoaded(r, path);
        return;
    }
    if (!r.imported) {
        showError(r.error);
        return;
    }
    const io::TextTable& table = r.imported->table;
    const analysis::ColumnMapping proposal =
        r.proposal ? *r.proposal : analysis::defaultMapping(table);
    analysis::ColumnMapping mapping;
    if (loadingMapping_) {
        // Blanks in a given mapping mean "as the file proposes".
        mapping = *loadingMapping_;
        if (mapping.columns.empty()) {
            mapping.columns = proposal.columns;
        }
        if (!(mapping.sampleRateHz > 0.0)) {
            mapping.sampleRateHz = proposal.sampleRateHz;
            mapping.rateOrigin = proposal.rateOrigin;
            mapping.timeGaps = proposal.timeGaps;
        }
    } else {
        // The dialog previews the first rows: only those are read from the store.
        io::TextTable preview = table;
        const std::size_t rows = std::min<std::size_t>(table.rows, 6);
        preview.columns.assign(table.names.size(), std::vector<double>(rows));
        for (std::size_t k = 0; k < table.names.size(); ++k) {
            r.imported->store->read(k, 0, std::span<double>(preview.columns[k]));
        }
        ColumnMappingDialog dialog(preview, proposal, this);
        if (dialog.exec() != QDialog::Accepted) {
            return;
        }
        mapping = dialog.mapping();
        // The rate box shows four decimals: the file's rate untouched is the file's exactly
        // (the command line analyses at the same rate, to the bit).
        if (proposal.sampleRateHz > 0.0 &&
            std::fabs(mapping.sampleRateHz - proposal.sampleRateHz) <= 0.5e-4) {
            mapping.sampleRateHz = proposal.sampleRateHz;
            mapping.rateOrigin = proposal.rateOrigin;
            mapping.timeGaps = proposal.timeGaps;
        } else {
            mapping.rateOrigin = "the mapping dialog";
        }
    }
    if (mapping.columns.empty()) {
        showError(tr("%1: no column chosen; open it again and tick at least one.").arg(path));
        return;
    }
    try {
        showDataSet(
            std::make_shared<const analysis::DataSet>(analysis::makeDataSet(*r.imported, mapping)));
    } catch (const std::exception& e) {
        showError(QString::fromStdString(e.what()));
        return;
    }
    addRecentFile(path);
    rememberFolder(path);
    emit fileOpened(path);
}

void MainWindow::logLoaded(LoadResult& r, const QString& path) {
    if (r.contents) {
        // The topics are listed: ask which one and which fields, then read them.
        const std::optional<LogSelection> proposal = proposedLogSelection(*r.contents);
        if (!proposal) {
            showError(QString::fromStdString(r.contents->noImuTopicError().what()));
            return;
        }
        LogSelection chosen = *proposal;
        chosen.angularRateInDegrees = QSettings().value(kDegreesSetting, true).toBool();
        LogOpenDialog dialog(*r.contents, chosen, this);
        if (dialog.exec() != QDialog::Accepted) {
            return;
        }
        chosen = dialog.selection();
        QSettings().setValue(kDegreesSetting, chosen.angularRateInDegrees);
        openLog(path, chosen);
        return;
    }
    if (!r.imported) {
        showError(r.error);
        return;
    }
    const io::TextTable& table = r.imported->table;
    const std::string topic = std::string(table.headerValue("topic"));
    analysis::ColumnMapping mapping;
    mapping.columns = table.names;
    mapping.sampleRateHz = r.logTiming ? r.logTiming->rateHz : 0.0;
    for (std::size_t k = 0; k < table.names.size(); ++k) {
        const std::string& name = table.names[k];
        const std::string unit = analysis::columnUnit(table.header, table.fileColumns, k);
        const noise::Sensor byName = analysis::sensorOf(name);
        mapping.kinds.push_back(
            {name, unit,
             byName != noise::Sensor::Other ? byName : analysis::columnSensor(name, unit)});
    }
    if (!(mapping.sampleRateHz > 0.0)) {
        showError(tr("%1: topic %2 has fewer than two samples with distinct timestamps; there is "
                     "no rate to analyse at")
                      .arg(path, QString::fromStdString(topic)));
        return;
    }
    const bool degrees = loadingLog_ ? loadingLog_->angularRateInDegrees
                                     : QSettings().value(kDegreesSetting, true).toBool();
    try {
        analysis::DataSet set = analysis::makeDataSet(*r.imported, mapping);
        // Units follow the file; rad/s shown as deg/s when preferred, tesla (ROS) as uT, which
        // the noise units know. The store keeps the file's values; the scale converts.
        for (analysis::Channel& c : set.channels) {
            if (c.unit == "rad/s" && degrees) {
                c.scale *= 180.0 / std::numbers::pi;
                c.unit = "deg/s";
            } else if (c.unit == "T") {
                c.scale *= 1e6;
                c.unit = "uT";
            }
        }
        showDataSet(std::make_shared<const analysis::DataSet>(std::move(set)));
    } catch (const std::exception& e) {
        showError(QString::fromStdString(e.what()));
        return;
    }
    if (r.logTiming) {
        logTiming_ = *r.logTiming;
        timingSource_ = tr("Timestamps of %1 in %2")
                            .arg(QString::fromStdString(topic), QFileInfo(path).fileName());
        const QString summary = timingSummary(*r.logTiming);
        if (!summary.isEmpty()) {
            timingBanner_->setText(summary);
            timingBanner_->show();
        }
    }
    addRecentFile(path);
    rememberFolder(path);
    emit fileOpened(path);
}

QString MainWindow::timingBannerText() const {
    return timingBanner_->isVisible() ? timingBanner_->text() : QString();
}

void MainWindow::presentTiming(TimingPanel& panel, const QString& source,
                               const logs::TimingQuality& quality) {
    panel.setQuality(source, quality);
    panel.show();
    panel.raise();
    emit timingShown(panel.summaryText());
}

bool MainWindow::showTimingPanel() {
    auto* panel = findChild<TimingPanel*>();
    if (panel == nullptr) {
        panel = new TimingPanel(this); // non-modal, kept for the session
    }
    if (logTiming_) {
        presentTiming(*panel, timingSource_, *logTiming_);
        return true;
    }
    std::shared_ptr<const store::SampleStore> store = session_ ? session_->history() : timingStore_;
    const int column = store ? store->columnIndex("t_us") : -1;
    if (column < 0) {
        statusBar()->showMessage(tr("No timestamps in the data on screen: its timing cannot be "
                                    "measured"),
                                 8000);
        return false;
    }
    if (timingWatcher_.isRunning()) {
        return true; // its result shows the panel
    }
    const std::size_t rows = store->rows();
    timingPendingSource_ = session_ ? tr("Device clock t_us of the live board, %1 rows so far")
                                          .arg(static_cast<qulonglong>(rows))
                                    : timingSource_;
    statusBar()->showMessage(
        tr("Measuring the timing of %1 rows\u2026").arg(static_cast<qulonglong>(rows)));
    timingWatcher_.setFuture(QtConcurrent::run([store, column, rows] {
        // Read in pieces of the store's chunks, in seconds; the device clock's microseconds are
        // exact in a double up to 285 years.
        std::vector<double> seconds(rows);
        constexpr std::size_t kPiece = std::size_t{1} << 20;
        for (std::size_t begin = 0; begin < rows; begin += kPiece) {
            const std::size_t n = std::min(kPiece, rows - begin);
            store->read(static_cast<std::size_t>(column), begin,
                        std::span<double>(seconds.data() + begin, n));
        }
        for (double& v : seconds) {
            v *= 1e-6;
        }
        return logs::analyseTiming(seconds);
    }));
    return true;
}

void MainWindow::showDataSet(std::shared_ptr<const analysis::DataSet> data) {
    if (export_) {
        // The rows being written are about to be replaced.
        export_->cancel();
        endExport(QStringLiteral("cancelled"));
    }
    disconnectFromPort(); // a file replaces the live view
    data_ = std::move(data);
    // The timing panel follows the data: a log's figures are set by openLog after this; a
    // recording's device clock is measured when the panel is asked for.
    logTiming_.reset();
    timingBanner_->hide();
    timingStore_.reset();
    timingSource_.clear();
    if (!data_->channels.empty() && data_->channels.front().store &&
        data_->channels.front().store->columnIndex("t_us") >= 0) {
        timingStore_ = data_->channels.front().store;
        timingSource_ = tr("Device clock t_us of %1")
                            .arg(QFileInfo(QString::fromStdString(data_->source)).fileName());
    }
    std::vector<analysis::AllanChannelInput> inputs;
    for (const analysis::Channel& c : data_->channels) {
        inputs.push_back({c.name, c.unit, c.values, c.sensor, true, c.store, c.column, c.scale});
    }
    allan_->setChannels(std::move(inputs), data_->tau0());
    buffer_.resetFromDataSet(*data_);
    series_->setWindowSeconds(0.0);
    series_->setPaused(false);
    series_->setBuffer(&buffer_);
    updateTitle();
    statusBar()->showMessage(tr("%1: %2 rows at %3 Hz")
                                 .arg(QString::fromStdString(data_->source))
                                 .arg(static_cast<qulonglong>(data_->rows))
                                 .arg(data_->sampleRateHz));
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
    if (session_) {
        title += QStringLiteral(" \u2014 ") + bar_->port();
    } else if (data_) {
        title += QStringLiteral(" \u2014 ") +
                 QFileInfo(QString::fromStdString(data_->source)).fileName();
    }
    setWindowTitle(title);
}

// ---- Export -------------------------------------------------------------------------------

QString MainWindow::exportImage(const QString& path, ImageExportDialog::Target target, QSize size,
                                double dpi) {
    QList<QCustomPlot*> plots;
    if (target != ImageExportDialog::Target::AllanPlot) {
        plots << series_->plot();
    }
    if (target != ImageExportDialog::Target::TimeSeries) {
        plots << allan_->plot();
    }
    const QString error = PlotExporter::exportImage(plots, path, size, dpi);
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
        this, tr("Export image"), lastFolder() + QStringLiteral("/allan.png"),
        tr("PNG (*.png);;JPEG (*.jpg *.jpeg);;PDF (*.pdf);;SVG (*.svg)"));
    if (!path.isEmpty()) {
        rememberFolder(path);
        (void)exportImage(path, dialog.target(), dialog.size(), dialog.dpi());
    }
}

void MainWindow::exportAllanTableDialog() {
    const QString path = QFileDialog::getSaveFileName(this, tr("Export Allan table"),
                                                      lastFolder() + QStringLiteral("/allan.csv"),
                                                      tr("CSV (*.csv);;JSON (*.json)"));
    if (path.isEmpty()) {
        return;
    }
    rememberFolder(path);
    const QString error = PlotExporter::exportAllanTable(allan_->result(), path);
    if (!error.isEmpty()) {
        showError(error);
    }
}

void MainWindow::exportTimeSeriesDialog() {
    QMessageBox ask(QMessageBox::Question, tr("Export time series"),
                    tr("Export the range on screen or the whole recording?"), QMessageBox::NoButton,
                    this);
    QPushButton* visible = ask.addButton(tr("Visible range"), QMessageBox::AcceptRole);
    ask.addButton(tr("All"), QMessageBox::AcceptRole);
    ask.addButton(QMessageBox::Cancel);
    ask.exec();
    if (ask.clickedButton() == ask.button(QMessageBox::Cancel)) {
        return;
    }
    const QString path = QFileDialog::getSaveFileName(
        this, tr("Export time series"), lastFolder() + QStringLiteral("/timeseries.csv"),
        tr("CSV (*.csv)"));
    if (path.isEmpty()) {
        return;
    }
    rememberFolder(path);
    exportTimeSeries(path, ask.clickedButton() == visible);
}

void MainWindow::exportTimeSeries(const QString& path, bool visibleRangeOnly) {
    if (export_) {
        showError(tr("Still exporting to %1; export again when it is done (or cancel it in the "
                     "status bar).")
                      .arg(exportPath_));
        return;
    }
    std::optional<std::pair<double, double>> range;
    if (visibleRangeOnly) {
        range = series_->visibleRange();
    }
    export_ = std::make_unique<TimeSeriesExport>(buffer_, path, series_->rawCounts(), range);
    exportPath_ = path;
    if (const QString error = export_->start(); !error.isEmpty()) {
        endExport(error);
        return;
    }
    // A short series is written at once; a long one (an overnight recording: tens of millions
    // of rows, gigabytes of text) in slices of 30 ms, the window staying usable.
    if (export_->rows() <= 200000) {
        while (!export_->step(1000)) {
        }
        endExport(export_->finish());
        return;
    }
    exportBar_->setValue(0);
    exportWidget_->show();
    exportTimer_.start();
}

void MainWindow::exportStep() {
    if (!export_) {
        exportTimer_.stop();
        return;
    }
    if (export_->step(30)) {
        endExport(export_->finish());
        return;
    }
    exportBar_->setValue(static_cast<int>(1000.0 * export_->progress()));
}

void MainWindow::endExport(const QString& error) {
    exportTimer_.stop();
    exportWidget_->hide();
    export_.reset();
    const QString path = exportPath_;
    exportPath_.clear();
    if (error == QStringLiteral("cancelled")) {
        statusBar()->showMessage(tr("Export to %1 cancelled; nothing written").arg(path), 5000);
    } else if (!error.isEmpty()) {
        showError(error);
    } else {
        statusBar()->showMessage(tr("Wrote %1").arg(path), 5000);
    }
    emit timeSeriesExported(path, error);
}

void MainWindow::togglePause() {
    series_->setPaused(!series_->paused());
}

// ---- Live acquisition ---------------------------------------------------------------------

void MainWindow::setSimulatorConfig(const sim::BoardConfig& config, double speed) {
    simConfig_ = config;
    simSpeed_ = speed;
}

void MainWindow::setRecordingFolder(const QString& folder) {
    recordingFolder_ = folder;
}

void MainWindow::setAnalysisInterval(int ms) {
    analysisTimer_.setInterval(ms);
}

void MainWindow::connectToPort(const QString& port, int baud) {
    disconnectFromPort();
    error_->hide();
    errorShownThisAttempt_ = false;
    if (port.isEmpty()) {
        showError(tr("Choose a port, or the simulated board, then connect."));
        return;
    }
    QDir().mkpath(recordingFolder_);
    recordingPath_ = QDir(recordingFolder_)
                         .filePath(QStringLiteral("imutester-%1.csv")
                                       .arg(QDateTime::currentDateTime().toString(
                                           QStringLiteral("yyyyMMdd-HHmmss-zzz"))));

    acquisition::SessionSettings settings;
    settings.port.port = port.toStdString();
    settings.port.baud = baud;
    settings.recordingPath = recordingPath_.toStdString();
    settings.appVersion = kVersion;
    // The plots and the live analysis read the history from the store beside the CSV: nothing
    // of it is kept in memory (issue 12), so no samples are handed over.
    settings.storePath = store::storeFolderBeside(recordingPath_.toStdString());
    settings.keepSamples = false;
    serial::TransportFactory factory;
    const bool simulated = port == QLatin1String(serial::kSimulatedPortName);
    if (simulated) {
        factory = serial::simulatedTransportFactory(simConfig_, simSpeed_);
    }
    session_ = std::make_unique<acquisition::AcquisitionSession>(settings, factory);
    // Runs on a session thread: post to the GUI thread, never touch widgets here.
    session_->setStateCallback([this](acquisition::SessionState state, const std::string& message) {
        QMetaObject::invokeMethod(
            this,
            [this, state, text = QString::fromStdString(message)] {
                sessionStateChanged(state, text);
            },
            Qt::QueuedConnection);
    });
    try {
        session_->start();
    } catch (const std::exception& e) {
        session_.reset();
        showError(tr("Cannot record %1: %2").arg(port, QString::fromStdString(e.what())));
        bar_->setState(ConnectionBar::State::Disconnected);
        return;
    }
    if (export_) {
        export_->cancel(); // its rows are about to be replaced
        endExport(QStringLiteral("cancelled"));
    }
    data_.reset();
    haveBoardScale_ = false;
    scale_ = protocol::ScaleFactors{};
    buffer_.resetForBoard(session_->history(), scale_);
    storeErrorShown_ = false;
    series_->setWindowSeconds(series_->windowSeconds() > 0.0 ? series_->windowSeconds() : 30.0);
    series_->setPaused(false);
    series_->setBuffer(&buffer_);
    live_ = std::make_shared<analysis::LiveAnalysis>();
    allan_->setLiveMode(true);
    QStringList names;
    for (const std::string_view n : protocol::kAxisNames) {
        names << QString::fromLatin1(n.data(), static_cast<qsizetype>(n.size()));
    }
    allan_->setChannelNames(names);
    bar_->setState(ConnectionBar::State::Connecting);
    displayTimer_.start();
    analysisTimer_.start();
    QSettings().setValue(QStringLiteral("connection/port"), port);
    QSettings().setValue(QStringLiteral("connection/baud"), baud);
    updateTitle();
    statusBar()->showMessage(tr("Recording to %1").arg(recordingPath_));
    setRecordingIndicator(true);
}

void MainWindow::disconnectFromPort() {
    if (!session_) {
        return;
    }
    displayTimer_.stop();
    analysisTimer_.stop();
    session_->stop();
    takeRows(true); // after stop: the last samples recorded are in the view too
    session_.reset();
    bar_->setState(ConnectionBar::State::Disconnected);
    updateTitle();
    statusBar()->showMessage(tr("Recorded %1").arg(recordingPath_));
    setRecordingIndicator(false);
}

void MainWindow::sessionStateChanged(acquisition::SessionState state, const QString& message) {
    if (!session_) {
        return; // a late message from a session already stopped
    }
    switch (state) {
    case acquisition::SessionState::Idle:
    case acquisition::SessionState::Connecting:
        bar_->setState(ConnectionBar::State::Connecting, message);
        break;
    case acquisition::SessionState::Connected:
        bar_->setState(ConnectionBar::State::Streaming, message);
        break;
    case acquisition::SessionState::Disconnected:
        bar_->setState(ConnectionBar::State::Reconnecting, message);
        // The session retries with backoff: one message per attempt to connect, not per retry.
        if (!errorShownThisAttempt_ && !message.isEmpty()) {
            errorShownThisAttempt_ = true;
            showError(tr("%1: %2 \u2014 retrying; the recording goes on when the board is back.")
                          .arg(bar_->port(), message));
        }
        break;
    case acquisition::SessionState::Stopped:
    case acquisition::SessionState::Failed:
        if (state == acquisition::SessionState::Failed && !errorShownThisAttempt_) {
            errorShownThisAttempt_ = true;
            showError(tr("%1: %2").arg(
                bar_->port(),
                message.isEmpty() ? QString::fromStdString(session_->lastError()) : message));
        }
        takeRows(true);
        displayTimer_.stop();
        analysisTimer_.stop();
        bar_->setState(ConnectionBar::State::Disconnected, message);
        break;
    }
}

void MainWindow::displayTick() {
    takeRows(false);
}

void MainWindow::takeRows(bool forceReplot) {
    if (!session_) {
        return;
    }
    // On the display tick: the rows the worker published to the store since the last tick
    // (at most kDisplayBudget of reading, so a backlog after a stall is taken over a few ticks).
    QElapsedTimer budget;
    budget.start();
    std::size_t taken = 0;
    while (const std::size_t n = buffer_.update()) {
        taken += n;
        if (budget.elapsed() >= kDisplayBudgetMs) {
            break;
        }
    }
    if (!haveBoardScale_) {
        if (const auto board = session_->board()) {
            scale_ = board->scale;
            buffer_.setBoardScale(scale_);
            haveBoardScale_ = true;
            bar_->setBoard(*board); // names the board and its firmware
        }
    }
    const acquisition::SessionCounters counters = session_->counters();
    bar_->setCounters(counters);
    if (!counters.storeError.empty() && !storeErrorShown_) {
        storeErrorShown_ = true; // once: the recording goes on, the plots stop where it failed
        showError(QString::fromStdString(counters.storeError));
    }
    // The plot follows on every tick unless its own replots take the GUI thread for more than
    // a third of the time (a slow machine, a huge window): then it skips ticks, so input and
    // the 30 Hz timer still get their turn. Acquisition and recording never wait on it.
    const double replotMs =
        series_->lastRefreshMs() + series_->plot()->replotTime(/*average=*/true);
    pendingReplot_ = pendingReplot_ || taken > 0;
    const bool due = forceReplot || !sinceReplot_.isValid() ||
                     static_cast<double>(sinceReplot_.elapsed()) >= 3.0 * replotMs;
    if (pendingReplot_ && due) {
        pendingReplot_ = false;
        sinceReplot_.restart();
        series_->refresh();
        if (live_ && live_->samples() == 0 && !liveWatcher_.isRunning()) {
            startLiveAnalysis(); // the first curve as soon as there are samples
        }
        emit samplesDisplayed(static_cast<qulonglong>(buffer_.size()));
    }
}

void MainWindow::startLiveAnalysis() {
    if (!live_) {
        return;
    }
    if (liveWatcher_.isRunning()) {
        analysisWanted_ = true; // run again as soon as this one ends
        return;
    }
    analysisWanted_ = false;
    analysis::LiveAnalysisRequest request;
    request.generation = ++liveGeneration_;
    request.settings = allan_->settings();
    // The device's polling rate: the banner's, else measured from its timestamps.
    double pollHz = 0.0;
    if (session_) {
        if (const auto board = session_->board(); board && board->pollHz > 0.0) {
            pollHz = board->pollHz;
        } else {
            pollHz = session_->counters().decoder.rateHz();
        }
    }
    if (!(pollHz > 0.0)) {
        return; // not enough samples to know the rate yet
    }
    request.settings.tau0 = 1.0 / pollHz;
    for (const QString& c : allan_->checkedChannels()) {
        request.channels.push_back(c.toStdString());
    }
    request.physicalUnits = !series_->rawCounts();
    request.scale = scale_;
    request.store = buffer_.store();
    request.rows = buffer_.size();
    liveWatcher_.setFuture(
        QtConcurrent::run(&livePool_, [live = live_, request = std::move(request)]() {
            // Background work on its own thread, below the GUI thread (nice 10: raising a
            // thread's nice needs no privilege, lowering it would, hence a thread of its own),
            // so a busy machine delays the curves, not the window.
            (void)::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), 10);
            return live->run(request);
        }));
}

void MainWindow::liveAnalysisFinished() {
    analysis::AllanJobResult result = liveWatcher_.result();
    if (result.generation == liveGeneration_ && allan_->liveMode()) {
        allan_->showResult(std::move(result));
    }
    if (analysisWanted_) {
        startLiveAnalysis();
    }
}

} // namespace imutester::ui
