#pragma once

#include "ImageExportDialog.h"
#include "LogOpenDialog.h"
#include "PlotExporter.h"
#include "TimeSeriesBuffer.h"

#include "analysis/AllanJob.h"
#include "analysis/DataSet.h"
#include "logs/LogTable.h"
#include "logs/TimingQuality.h"

#include "acquisition/AcquisitionSession.h"
#include "sim/Board.h"
#include "store/TableImport.h"

#include <QElapsedTimer>
#include <QFutureWatcher>
#include <QMainWindow>
#include <QThreadPool>
#include <QTimer>

#include <atomic>
#include <functional>
#include <memory>
#include <optional>

class QMenu;
class QLabel;
class QProgressBar;
class QSplitter;

namespace imutester::analysis {
class LiveAnalysis;
}

namespace imutester::ui {

class AllanView;
class Banner;
class ElidedLabel;
class ConnectionBar;
class TimeSeriesView;
class TimingPanel;

// The window a technician works in: the connection bar at the top, the stacked time series and
// the Allan view side by side. Owns the data on screen and the acquisition session; hands
// frozen settings and shared samples to background jobs and draws on a display tick.
class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    // Opens a file in the background (imported into a cached store, progress and Cancel in the
    // status bar); asks for the column mapping unless one is given. A log (ULog, ROS 1 bag,
    // MCAP, rosbag2, timestamped CSV: logs::isLogFile) goes to openLog.
    void openFile(const QString& path,
                  std::optional<analysis::ColumnMapping> mapping = std::nullopt);
    // Opens a log's topic: lists its topics in the background and asks which topic and fields
    // (LogOpenDialog) unless a selection is given, then reads them in the background. Units
    // follow the file (rad/s as deg/s when the selection says so, tesla as uT); the timing of
    // its timestamps is measured and, when they are not equidistant, said in a banner.
    void openLog(const QString& path, std::optional<LogSelection> selection = std::nullopt);
    // The timing of the samples on screen (a log's timestamps, a recording's or the live
    // board's device clock t_us), measured in the background; shown in the timing panel.
    // false when the data has no timestamps.
    bool showTimingPanel();
    [[nodiscard]] QString timingBannerText() const;
    // Where opened files' stores are cached, and how many threads parse (benchmarks, tests).
    void setImportOptions(const store::ImportOptions& options) { importOptions_ = options; }
    [[nodiscard]] bool isOpening() const { return loader_.isRunning(); }
    [[nodiscard]] const analysis::DataSet* dataSet() const noexcept { return data_.get(); }

    // Connects to a port (or serial::kSimulatedPortName) and records to the recording folder.
    void connectToPort(const QString& port, int baud);
    void disconnectFromPort();
    // The simulated board's configuration and speed (simulated seconds per second).
    void setSimulatorConfig(const sim::BoardConfig& config, double speed = 1.0);
    void setRecordingFolder(const QString& folder);
    [[nodiscard]] QString recordingPath() const { return recordingPath_; }
    [[nodiscard]] acquisition::AcquisitionSession* session() const noexcept {
        return session_.get();
    }
    // Milliseconds between live Allan refreshes (default 3000).
    void setAnalysisInterval(int ms);

    // Writes an image of a plot or the whole view; returns "" or the error shown.
    QString exportImage(const QString& path, ImageExportDialog::Target target, QSize size,
                        double dpi);

    [[nodiscard]] AllanView* allanView() const noexcept { return allan_; }
    [[nodiscard]] TimeSeriesView* timeSeriesView() const noexcept { return series_; }
    [[nodiscard]] const TimeSeriesBuffer& timeSeriesBuffer() const noexcept { return buffer_; }
    [[nodiscard]] ConnectionBar* connectionBar() const noexcept { return bar_; }
    // The error banner's text ("" when none is shown).
    [[nodiscard]] QString errorText() const;
    [[nodiscard]] QStringList recentFiles() const;

signals:
    void fileOpened(const QString& path);
    void openFailed(const QString& message);
    // The timing panel got its figures (showTimingPanel).
    void timingShown(const QString& summary);
    // A time series export ended: error is "" when the file was written, "cancelled" when the
    // user stopped it.
    void timeSeriesExported(const QString& path, const QString& error);
    // Emitted after every display tick that took new samples.
    void samplesDisplayed(qulonglong rows);

public slots:
    void openFileDialog();
    void exportImageDialog();
    void exportAllanTableDialog();
    void exportTimeSeriesDialog();
    // Writes the time series (all rows, or the range on screen) to path. A long one is written
    // in slices on the GUI thread with its progress and a Cancel in the status bar; the result
    // comes with timeSeriesExported.
    void exportTimeSeries(const QString& path, bool visibleRangeOnly);
    [[nodiscard]] bool isExporting() const noexcept { return export_ != nullptr; }
    void togglePause();

protected:
    void dragEnterEvent(QDragEnterEvent* event) override;
    void dropEvent(QDropEvent* event) override;
    void closeEvent(QCloseEvent* event) override;

private:
    struct LoadResult {
        std::optional<store::ImportedTable> imported;
        // What the file proposes (analysis::defaultMapping), measured on the loading worker.
        std::optional<analysis::ColumnMapping> proposal;
        // A log: its topics (listing, before the topic picker), or the selected topic in
        // imported and the timing of its timestamps.
        std::shared_ptr<const logs::LogContents> contents;
        bool fromLog = false;
        std::optional<logs::TimingQuality> logTiming;
        QString error;
        bool cancelled = false;
    };

    void buildMenus();
    void loadFinished();
    void logLoaded(LoadResult& r, const QString& path);
    void startLoading(const QString& path, std::function<LoadResult()> work);
    // Whether a file is being opened (then says so, naming path, which waits).
    bool refuseWhileOpening(const QString& path);
    void cancelLoading();
    void showDataSet(std::shared_ptr<const analysis::DataSet> data);
    void showError(const QString& message);
    void setRecordingIndicator(bool recording);
    void updateTitle();
    void addRecentFile(const QString& path);
    void rebuildRecentMenu();
    [[nodiscard]] QString lastFolder() const;
    void rememberFolder(const QString& path);

    void sessionStateChanged(acquisition::SessionState state, const QString& message);
    void displayTick();
    // Takes the rows the store published; replots unless the plot's own cost says wait.
    void takeRows(bool forceReplot);
    void startLiveAnalysis();
    void liveAnalysisFinished();

    ConnectionBar* bar_ = nullptr;
    Banner* error_ = nullptr;
    Banner* timingBanner_ = nullptr;            // a file whose timestamps are not equidistant
    ElidedLabel* recordingIndicator_ = nullptr; // permanent in the status bar while connected
    QSplitter* splitter_ = nullptr;
    TimeSeriesView* series_ = nullptr;
    AllanView* allan_ = nullptr;
    QMenu* recentMenu_ = nullptr;
    std::shared_ptr<const analysis::DataSet> data_;
    TimeSeriesBuffer buffer_;

    QFutureWatcher<LoadResult> loader_;
    QString loadingPath_;
    std::optional<LogSelection> loadingLog_; // the log read now (nullopt: listing or a table)
    // Where the timing panel's figures come from: a log's, measured as it was read, or a
    // store's t_us column (recordings, the live board), measured when asked for.
    std::optional<logs::TimingQuality> logTiming_;
    std::shared_ptr<const store::SampleStore> timingStore_;
    QString timingSource_;
    QFutureWatcher<logs::TimingQuality> timingWatcher_;
    QString timingPendingSource_; // what the running measurement measures
    // Shows quality in the panel, raised, and says so (timingShown).
    void presentTiming(TimingPanel& panel, const QString& source,
                       const logs::TimingQuality& quality);
    std::optional<analysis::ColumnMapping> loadingMapping_;
    std::shared_ptr<std::atomic<double>> loadProgress_;
    std::shared_ptr<std::atomic<bool>> loadCancel_;
    store::ImportOptions importOptions_;
    QWidget* loadWidget_ = nullptr; // in the status bar while a file is opened
    QLabel* loadLabel_ = nullptr;
    QProgressBar* loadBar_ = nullptr;
    QTimer loadTimer_;

    // A time series export in progress (exportTimeSeries), a slice per timer tick.
    std::unique_ptr<TimeSeriesExport> export_;
    QString exportPath_;
    QTimer exportTimer_;
    QWidget* exportWidget_ = nullptr;
    QProgressBar* exportBar_ = nullptr;
    void exportStep();
    void endExport(const QString& error);

    // Live acquisition. The session's threads post state changes to this object (queued).
    std::unique_ptr<acquisition::AcquisitionSession> session_;
    // The embedded board a newcomer meets first: polled at 75 Hz, the accelerometer and the
    // gyroscope refresh faster (100 Hz) and the magnetometer at its default 15 Hz, the seed paper's
    // case. So one banner shows the trap, on the magnetometer only.
    sim::BoardConfig simConfig_{
        .pollHz = 75.0, .accelOdrHz = 100.0, .gyroOdrHz = 100.0, .magOdrHz = 15.0};
    double simSpeed_ = 1.0;
    QString recordingFolder_;
    QString recordingPath_;
    bool errorShownThisAttempt_ = false;
    bool haveBoardScale_ = false;
    bool storeErrorShown_ = false;
    QElapsedTimer sinceReplot_;  // since the time series last followed the data
    bool pendingReplot_ = false; // rows came while a replot was not due
    protocol::ScaleFactors scale_;
    QTimer displayTimer_;

    // Live Allan: one background job at a time; samples queue up between jobs.
    std::shared_ptr<analysis::LiveAnalysis> live_;
    QThreadPool livePool_; // one low-priority thread for the live analysis
    QFutureWatcher<analysis::AllanJobResult> liveWatcher_;
    QTimer analysisTimer_;
    std::uint64_t liveGeneration_ = 0;
    bool analysisWanted_ = false;
};

} // namespace imutester::ui
