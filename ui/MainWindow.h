#pragma once

#include "ComparisonView.h"
#include "FileOpener.h"
#include "ImageExportDialog.h"
#include "LiveSessionController.h"
#include "LogOpenDialog.h"
#include "PlotExporter.h"
#include "ReportController.h"
#include "ThermalController.h"
#include "TimeSeriesBuffer.h"
#include "TimeSeriesExportController.h"
#include "TimingController.h"
#include "UnitCheckController.h"
#include "noise/EstimatorExport.h"

#include "acquisition/AcquisitionSession.h"
#include "analysis/DataSet.h"
#include "sim/Board.h"
#include "store/TableImport.h"

#include <QMainWindow>
#include <QPointer>

#include <memory>
#include <optional>

class QDialog;
class QDockWidget;
class QSplitter;

namespace imutester::ui {

class AllanView;
class Banner;
class BoardBenchPanel;
class ConnectionBar;
class LiveMotion;
class LiveThermal;
class TemperatureTrace;
class ThermalView;
class RangeSelection;
class TimeSeriesView;
class WarmupBanner;

// The window a technician works in: the connection bar at the top, the stacked time series and
// the Allan view side by side. A frame: it lays out the views, builds the menus and owns the
// controllers that do the work (FileOpener, LiveSessionController, TimeSeriesExportController,
// TimingController, ReportController), wiring their signals; it shows the data set on screen and
// the one error banner.
class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    // Opens a file in the background (imported into a cached store, progress and Cancel in the
    // status bar); asks for the column mapping unless one is given. A log (ULog, ROS 1 bag,
    // MCAP, rosbag2, timestamped CSV: logs::isLogFile) goes to openLog.
    void openFile(const QString& path,
                  std::optional<analysis::ColumnMapping> mapping = std::nullopt) {
        opener_->openFile(path, std::move(mapping));
    }
    // Opens a log's topic: lists its topics in the background and asks which topic and fields
    // (LogOpenDialog) unless a selection is given, then reads them in the background. Units
    // follow the file (rad/s as deg/s when the selection says so, tesla as uT); the timing of
    // its timestamps is measured and, when they are not equidistant, said in a banner.
    void openLog(const QString& path, std::optional<LogSelection> selection = std::nullopt) {
        opener_->openLog(path, std::move(selection));
    }
    // The timing of the samples on screen (a log's timestamps, a recording's or the live
    // board's device clock t_us), measured in the background; shown in the timing panel.
    // false when the data has no timestamps.
    bool showTimingPanel() { return timing_->showPanel(live_->session()); }
    [[nodiscard]] QString timingBannerText() const { return timing_->bannerText(); }
    // The units of the data on screen that cannot be right (issue 23), checked in the background.
    [[nodiscard]] UnitCheckController* unitCheck() const noexcept { return units_.get(); }
    // Where opened files' stores are cached, and how many threads parse (benchmarks, tests).
    void setImportOptions(const store::ImportOptions& options) {
        opener_->setImportOptions(options);
    }
    [[nodiscard]] bool isOpening() const { return opener_->isOpening(); }
    [[nodiscard]] const analysis::DataSet* dataSet() const noexcept { return data_.get(); }

    // Connects to a port (or serial::kSimulatedPortName) and records to the recording folder.
    void connectToPort(const QString& port, int baud) { live_->connectToPort(port, baud); }
    void disconnectFromPort() { live_->disconnectFromPort(); }
    // The simulated board's configuration and speed (simulated seconds per second).
    void setSimulatorConfig(const sim::BoardConfig& config, double speed = 1.0) {
        live_->setSimulatorConfig(config, speed);
    }
    // Opens the single connection's ports other than the simulated board (tests: in-process
    // boards); empty: the serial ports.
    void setTransportFactory(serial::TransportFactory factory) {
        live_->setTransportFactory(std::move(factory));
    }
    // The single board's and the bench's recording folder.
    void setRecordingFolder(const QString& folder);
    [[nodiscard]] QString recordingPath() const { return live_->recordingPath(); }
    [[nodiscard]] acquisition::AcquisitionSession* session() const noexcept {
        return live_->session();
    }
    // Milliseconds between live Allan refreshes (default 3000).
    void setAnalysisInterval(int ms) { live_->setAnalysisInterval(ms); }

    // Writes an image of a plot or the whole view, titled with the source, the date and the
    // channels (exportContext); returns "" or the error shown.
    QString exportImage(const QString& path, ImageExportDialog::Target target, QSize size,
                        double dpi);
    // Writes the Allan table and fit (CSV or JSON) with the source and the date.
    QString exportAllanTable(const QString& path);
    // What the exports say about the data on screen, and the names they propose.
    [[nodiscard]] ExportContext exportContext() const;
    [[nodiscard]] QString proposedExportName(const QString& suffix) const;

    // Writes the estimator's file (Kalibr, OpenVINS, VINS, ORB-SLAM3) of the analysed gyroscope
    // and accelerometer axes on screen (analysis::estimatorFile); returns "" or the error.
    QString exportEstimatorFile(const QString& path, noise::ExportFormat format,
                                noise::AxisReduction axes, double inflate);
    // Shows a judged batch in the comparison window (File > Compare Recordings...).
    void showComparison(std::shared_ptr<const judge::BatchReport> batch);
    [[nodiscard]] ComparisonView* comparisonView() const noexcept { return comparisonView_; }
    // File > Report...: the batch report's controller (its report() runs without dialogs).
    [[nodiscard]] ReportController* reportController() const noexcept { return reports_.get(); }
    [[nodiscard]] AllanView* allanView() const noexcept { return allan_; }
    [[nodiscard]] TimeSeriesView* timeSeriesView() const noexcept { return series_; }
    // The analysed range and the motion found (issue 26 item 0).
    [[nodiscard]] RangeSelection* rangeSelection() const noexcept { return range_; }
    [[nodiscard]] const TimeSeriesBuffer& timeSeriesBuffer() const noexcept { return buffer_; }
    [[nodiscard]] ConnectionBar* connectionBar() const noexcept { return bar_; }
    // Acquisition > Board Bench: up to 8 boards recording at once (issue 24 item 2).
    [[nodiscard]] BoardBenchPanel* boardBench() const noexcept { return bench_; }
    // Issue 26: the temperature under the time series, the warm-up banner, the Thermal tab and
    // the controller that fills them.
    [[nodiscard]] TemperatureTrace* temperatureTrace() const noexcept { return temperature_; }
    [[nodiscard]] WarmupBanner* warmupBanner() const noexcept { return warmupBanner_; }
    [[nodiscard]] ThermalView* thermalView() const noexcept { return thermalView_; }
    [[nodiscard]] ThermalController* thermal() const noexcept { return thermal_.get(); }
    // The live session's temperature strip and Thermal tab (issue 26 item 2).
    [[nodiscard]] LiveThermal* liveThermal() const noexcept { return liveThermal_.get(); }
    // Motion while a board streams (issue 26 item 0, live).
    [[nodiscard]] LiveMotion* liveMotion() const noexcept { return liveMotion_.get(); }
    // The error banner's text ("" when none is shown).
    [[nodiscard]] QString errorText() const;
    [[nodiscard]] QStringList recentFiles() const { return FileOpener::recentFiles(); }
    // The windows of their own that files opened while a board was acquiring went to (issue 23
    // item 3: opening a file never ends a recording); closed ones are gone from the list.
    [[nodiscard]] QList<MainWindow*> fileWindows() const;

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
    void openFileDialog() { opener_->openDialog(); }
    void exportImageDialog();
    void exportAllanTableDialog();
    void exportEstimatorDialog();
    void exportTimeSeriesDialog() { exports_->exportDialog(); }
    // Writes the time series (all rows, or the range on screen) to path. A long one is written
    // in slices on the GUI thread with its progress and a Cancel in the status bar; the result
    // comes with timeSeriesExported.
    void exportTimeSeries(const QString& path, bool visibleRangeOnly) {
        exports_->exportTo(path, visibleRangeOnly);
    }
    [[nodiscard]] bool isExporting() const noexcept { return exports_->isExporting(); }
    void togglePause();

protected:
    // The window's Ctrl shortcuts win over a focused line edit's own bindings (Ctrl+E, Ctrl+K
    // move and cut in the Port box on X11): issue 23.
    bool eventFilter(QObject* watched, QEvent* event) override;
    void dragEnterEvent(QDragEnterEvent* event) override;
    void dropEvent(QDropEvent* event) override;
    void closeEvent(QCloseEvent* event) override;

private:
    void buildViews();
    void buildControllers();
    void buildMenus();
    void buildToolsAndHelpMenus();
    // The board bench's dock (hidden until Acquisition > Board Bench), wired to the views.
    void buildBench();
    void restoreSettings();
    void showDataSet(std::shared_ptr<const analysis::DataSet> data);
    // Shows data in a window of its own (a file opened while the board acquires), so the live
    // view and its recording go on untouched.
    void showBeside(std::shared_ptr<const analysis::DataSet> data);
    void showError(const QString& message);
    void updateTitle();

    ConnectionBar* bar_ = nullptr;
    Banner* error_ = nullptr;
    Banner* timingBanner_ = nullptr; // a file whose timestamps are not equidistant
    Banner* unitBanner_ = nullptr;   // units that cannot be right
    WarmupBanner* warmupBanner_ = nullptr;
    TemperatureTrace* temperature_ = nullptr;
    ThermalView* thermalView_ = nullptr;
    QSplitter* splitter_ = nullptr;
    TimeSeriesView* series_ = nullptr;
    AllanView* allan_ = nullptr;
    std::shared_ptr<const analysis::DataSet> data_;
    TimeSeriesBuffer buffer_;
    // Windows of this one (deleted with it, or when closed): files opened beside the board.
    QList<QPointer<MainWindow>> fileWindows_;
    QPointer<MainWindow> lastBeside_;  // where the file being opened went (its log's timing)
    bool fileWindow_ = false;          // a window of its own for a file: it keeps no settings
    QAction* connectAction_ = nullptr; // Acquisition > Connect / Disconnect
    QDockWidget* benchDock_ = nullptr;
    BoardBenchPanel* bench_ = nullptr; // in benchDock_; deleted first (~MainWindow)

    // They hold references to the views and buffer_ above, so they are declared after them and
    // go first, in the reverse order: the session's threads and the live analysis stop first,
    // then the export, the loading and the timing workers.
    std::unique_ptr<ThermalController> thermal_;
    std::unique_ptr<TimingController> timing_;
    std::unique_ptr<UnitCheckController> units_;
    std::unique_ptr<FileOpener> opener_;
    std::unique_ptr<TimeSeriesExportController> exports_;
    std::unique_ptr<ReportController> reports_; // File > Report..., Compare Recordings...
    QDialog* comparison_ = nullptr;             // the comparison's window, made when first used
    ComparisonView* comparisonView_ = nullptr;
    std::unique_ptr<LiveSessionController> live_;
    std::unique_ptr<LiveThermal> liveThermal_; // holds live_ and thermal_: goes first
    std::unique_ptr<LiveMotion> liveMotion_;   // holds live_: goes before it
    RangeSelection* range_ = nullptr;          // owned by the central widget
};

} // namespace imutester::ui
