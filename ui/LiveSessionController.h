#pragma once

#include "acquisition/AcquisitionSession.h"
#include "analysis/AllanJob.h"
#include "protocol/ScaleFactors.h"
#include "sim/Board.h"

#include <QElapsedTimer>
#include <QFutureWatcher>
#include <QObject>
#include <QString>
#include <QThreadPool>
#include <QTimer>

#include <cstdint>
#include <memory>

class QMainWindow;

namespace imutester::analysis {
class LiveAnalysis;
}

namespace imutester::ui {

class AllanView;
class ConnectionBar;
class ElidedLabel;
class TimeSeriesBuffer;
class TimeSeriesView;

// The acquisition session: connects to a port or the simulated board and records into the
// recording folder; follows the session's state (reconnecting, failed) on the connection bar
// with its counters, and the recording in the status bar. On a display tick the time series
// takes the rows the session's store published; the live Allan curves come from one
// background analysis::LiveAnalysis job at a time.
class LiveSessionController : public QObject {
    Q_OBJECT
public:
    // window: the status bar's owner; the bar, the views and the buffer are the window's.
    LiveSessionController(QMainWindow& window, ConnectionBar& bar, TimeSeriesView& series,
                          AllanView& allan, TimeSeriesBuffer& buffer);
    ~LiveSessionController() override; // stops the session, waits for the live analysis

    // Connects to a port (or serial::kSimulatedPortName) and records to the recording folder.
    void connectToPort(const QString& port, int baud);
    void disconnectFromPort();
    // The simulated board's configuration and speed (simulated seconds per second).
    void setSimulatorConfig(const sim::BoardConfig& config, double speed = 1.0);
    [[nodiscard]] const sim::BoardConfig& simulatorConfig() const noexcept { return simConfig_; }
    [[nodiscard]] double simulatorSpeed() const noexcept { return simSpeed_; }
    void setRecordingFolder(const QString& folder) { recordingFolder_ = folder; }
    [[nodiscard]] QString recordingFolder() const { return recordingFolder_; }
    [[nodiscard]] QString recordingPath() const { return recordingPath_; }
    [[nodiscard]] acquisition::AcquisitionSession* session() const noexcept {
        return session_.get();
    }
    // The port the session reads ("" without a session): what the window names, never the
    // port box's text (issue 23 item 2: the box kept a remembered port while the simulator
    // streamed). The identity of the board is the controller's, so a bench can hold several.
    [[nodiscard]] QString port() const { return session_ ? port_ : QString(); }
    // True while the session reads the built-in simulated board.
    [[nodiscard]] bool simulated() const noexcept { return session_ && simulated_; }
    // True while a session acquires (connecting, streaming or reconnecting): a file opened
    // now must not end it (issue 23 item 3).
    [[nodiscard]] bool acquiring() const;
    // How the window names a port: the simulated board as such, a device by its path.
    [[nodiscard]] static QString displayName(const QString& port);
    // Milliseconds between live Allan refreshes (default 3000).
    void setAnalysisInterval(int ms) { analysisTimer_.setInterval(ms); }
    // Opens the ports other than the simulated board (tests: in-process boards); empty: the
    // serial ports (serial::openTransport). Taken at the next connect.
    void setTransportFactory(serial::TransportFactory factory) {
        portFactory_ = std::move(factory);
    }
    // The views show something else (a board of the bench): the session records on, its rows
    // and curves are not drawn until it is shown again (the next connect shows it).
    void setViewsLent(bool lent) noexcept { viewsLent_ = lent; }
    [[nodiscard]] bool viewsLent() const noexcept { return viewsLent_; }

signals:
    // A connection is being attempted: errors shown before are stale.
    void connecting();
    // The session started: the data on screen (a file, an export of it) is about to be replaced.
    void replacingData();
    // A session started or ended (the window's title names the port).
    void sessionChanged();
    // An error to show (the window's banner).
    void failed(const QString& message);
    // Emitted after every display tick that took new samples.
    void samplesDisplayed(qulonglong rows);

private:
    // The session's settings, recording into a new file of the recording folder (recordingPath_).
    [[nodiscard]] acquisition::SessionSettings settingsForNewRecording(const QString& port,
                                                                       int baud);
    // Shows the live session in the views (its store in the buffer, the Allan view live).
    void showSession();
    void setRecordingIndicator(bool recording);
    // The bar's state for the session's: another unit on the port (the counters' foreignUnit,
    // issue 24) is named, not shown as a reconnection; said once per unit in the banner.
    void showState(acquisition::SessionState state, const QString& message,
                   const acquisition::SessionCounters& counters);
    void sessionStateChanged(acquisition::SessionState state, const QString& message);
    // Takes the rows the store published; replots unless the plot's own cost says wait.
    void takeRows(bool forceReplot);
    void startLiveAnalysis();
    void liveAnalysisFinished();

    QMainWindow& window_;
    ConnectionBar& bar_;
    TimeSeriesView& series_;
    AllanView& allan_;
    TimeSeriesBuffer& buffer_;
    ElidedLabel* recordingIndicator_ = nullptr; // permanent in the status bar once connected

    // The session's threads post state changes to this object (queued).
    std::unique_ptr<acquisition::AcquisitionSession> session_;
    // The embedded board a newcomer meets first: polled at 75 Hz, the accelerometer and the
    // gyroscope refresh faster (100 Hz) and the magnetometer at its default 15 Hz, the seed paper's
    // case. So one banner shows the trap, on the magnetometer only.
    sim::BoardConfig simConfig_{
        .pollHz = 75.0, .accelOdrHz = 100.0, .gyroOdrHz = 100.0, .magOdrHz = 15.0};
    double simSpeed_ = 1.0;
    QString recordingFolder_;
    QString recordingPath_;
    QString port_;           // the port of the session (kept after it ends: the last recording's)
    bool simulated_ = false; // port_ is serial::kSimulatedPortName
    bool errorShownThisAttempt_ = false;
    QString foreignSaid_; // the other unit on the port that was said, until ours is back
    serial::TransportFactory portFactory_;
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
    bool viewsLent_ = false;
};

} // namespace imutester::ui
