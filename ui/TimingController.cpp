#include "TimingController.h"

#include "Banner.h"
#include "TimingPanel.h"

#include "acquisition/AcquisitionSession.h"
#include "analysis/DataSet.h"
#include "store/SampleStore.h"

#include <QFileInfo>
#include <QMainWindow>
#include <QStatusBar>
#include <QtConcurrent>

#include <algorithm>
#include <vector>

namespace imutester::ui {

TimingController::TimingController(QMainWindow& window, Banner& banner)
    : QObject(nullptr)
    , window_(window)
    , banner_(banner) {
    connect(&watcher_, &QFutureWatcher<logs::TimingQuality>::finished, this, [this] {
        window_.statusBar()->clearMessage();
        if (auto* panel = window_.findChild<TimingPanel*>(); panel != nullptr) {
            present(*panel, pendingSource_, watcher_.result());
        }
    });
}

TimingController::~TimingController() {
    watcher_.waitForFinished();
}

void TimingController::followData(const analysis::DataSet& data) {
    // A log's figures are set by setLogTiming after this; a recording's device clock is
    // measured when the panel is asked for.
    logTiming_.reset();
    banner_.hide();
    // An open panel holds the previous source's figures: they would contradict the new banner.
    if (auto* panel = window_.findChild<TimingPanel*>(); panel != nullptr) {
        panel->hide();
    }
    store_.reset();
    source_.clear();
    if (!data.channels.empty() && data.channels.front().store &&
        data.channels.front().store->columnIndex("t_us") >= 0) {
        store_ = data.channels.front().store;
        source_ = tr("Device clock t_us of %1")
                      .arg(QFileInfo(QString::fromStdString(data.source)).fileName());
    }
}

void TimingController::setLogTiming(const QString& source, const logs::TimingQuality& quality) {
    logTiming_ = quality;
    source_ = source;
    const QString summary = timingSummary(quality);
    if (!summary.isEmpty()) {
        banner_.setText(summary);
        banner_.show();
    }
}

QString TimingController::bannerText() const {
    return banner_.isVisible() ? banner_.text() : QString();
}

void TimingController::present(TimingPanel& panel, const QString& source,
                               const logs::TimingQuality& quality) {
    panel.setQuality(source, quality);
    panel.show();
    panel.raise();
    emit shown(panel.summaryText());
}

bool TimingController::showPanel(const acquisition::AcquisitionSession* session) {
    auto* panel = window_.findChild<TimingPanel*>();
    if (panel == nullptr) {
        panel = new TimingPanel(&window_); // non-modal, kept for the session
    }
    if (logTiming_) {
        present(*panel, source_, *logTiming_);
        return true;
    }
    std::shared_ptr<const store::SampleStore> store = session ? session->history() : store_;
    const int column = store ? store->columnIndex("t_us") : -1;
    if (column < 0) {
        window_.statusBar()->showMessage(tr("No timestamps in the data on screen: its timing "
                                            "cannot be measured"),
                                         8000);
        return false;
    }
    if (watcher_.isRunning()) {
        return true; // its result shows the panel
    }
    const std::size_t rows = store->rows();
    pendingSource_ = session ? tr("Device clock t_us of the live board, %1 rows so far")
                                   .arg(static_cast<qulonglong>(rows))
                             : source_;
    window_.statusBar()->showMessage(
        tr("Measuring the timing of %1 rows\u2026").arg(static_cast<qulonglong>(rows)));
    watcher_.setFuture(QtConcurrent::run([store, column, rows] {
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

} // namespace imutester::ui
