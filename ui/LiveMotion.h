#pragma once

#include "TimeShading.h"

#include "analysis/DataSet.h"
#include "analysis/Motion.h"
#include "analysis/MotionTracker.h"
#include "protocol/ScaleFactors.h"

#include <QFutureWatcher>
#include <QObject>
#include <QTimer>

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>

namespace imutester::ui {

class Banner;
class BenchViewController;
class LiveSessionController;
class TimeSeriesBuffer;
class TimeSeriesView;

// Motion while a board streams (issue 26 item 0, live): what RangeSelection shows for a file,
// for the session on screen (the window's own, or the bench board shown). Every few seconds
// (searchInterval) the session's store, as a data set whose channels stay in the store, is
// searched on a worker (analysis::findMotion); never two searches at once: a tick while one
// runs is skipped. Cost: each search reads only the newest rows (analysis::MotionTracker: the
// last minute, or back to the last search's end when more came since), so it does not grow
// with the history; the segments found before are kept, a board that stopped moving keeps its
// past ones. The moving segments are shaded on the time series and the banner says how much
// of the recording moves. Another session on screen (a reconnection to another board, another
// bench board shown, a file) clears them; each store keeps its own tracker while it lives, so a
// bench board shown again shows its segments and is searched from where its last search ended.
class LiveMotion : public QObject {
    Q_OBJECT
public:
    LiveMotion(LiveSessionController& live, BenchViewController& bench, TimeSeriesView& series,
               const TimeSeriesBuffer& windowBuffer, QWidget* bannerParent);
    ~LiveMotion() override; // waits for the search

    [[nodiscard]] Banner* banner() const noexcept { return banner_; }
    // Milliseconds between searches (default 3000).
    void setSearchInterval(int ms) { timer_.setInterval(ms); }
    // The seconds of newest rows a search looks at (default 60; analysis::MotionTracker).
    // Forgets what was found.
    void setSearchSpan(double seconds);
    // Nothing shown: a file replaced the session.
    void clear();
    // The motion found so far in the recording on screen (examined false before its first
    // search, or when none is on screen).
    [[nodiscard]] const analysis::MotionReport& motion() const noexcept;
    // The shaded spans on the time series' axis (one per axis rect), for tests.
    [[nodiscard]] std::vector<std::pair<double, double>> shadedSpans() const {
        return shades_.spans();
    }
    // Searches made, and ticks skipped because one was running.
    [[nodiscard]] std::uint64_t searches() const noexcept { return searches_; }
    [[nodiscard]] std::uint64_t skipped() const noexcept { return skipped_; }

signals:
    // A search ended and its result is shown.
    void searched();

private:
    // What is on screen: the session's store, its rate and scale, the buffer drawn.
    struct Subject {
        std::shared_ptr<const store::SampleStore> store;
        double rateHz = 0.0;
        protocol::ScaleFactors scale{};
        const TimeSeriesBuffer* buffer = nullptr;
    };
    // A session's store and what was found in it.
    struct Tracked {
        std::weak_ptr<const store::SampleStore> store;
        analysis::MotionTracker tracker;
        double rateHz = 0.0;      // of its last search
        std::size_t searched = 0; // the rows its last search started with
        bool failed = false;      // its store could not be read: not searched again
    };
    [[nodiscard]] Subject subject() const;
    // The tracker of store (made for a store not seen; those of stores gone are dropped).
    Tracked& trackedOf(const std::shared_ptr<const store::SampleStore>& store);
    void tick();
    void searchDone();
    // The banner and the shading of the motion of the store on screen.
    void show(bool replot = true);
    [[nodiscard]] double timeAt(double seconds) const; // the plot's time of a segment's seconds
    // The store's rows [0, rows) as a data set over its columns (no copy): the six axes of the
    // accelerometer and the gyroscope in physical units.
    [[nodiscard]] static std::shared_ptr<const analysis::DataSet> dataSet(const Subject& s,
                                                                          std::size_t rows);

    LiveSessionController& live_;
    BenchViewController& bench_;
    TimeSeriesView& series_;
    const TimeSeriesBuffer& windowBuffer_;
    Banner* banner_ = nullptr;
    QTimer timer_;
    double spanS_ = 60.0;
    // By store (the key compared, never read through; the weak pointer says it is the same).
    std::map<const store::SampleStore*, Tracked> tracked_;
    Tracked* shown_ = nullptr; // the tracker of the store on screen
    const TimeSeriesBuffer* drawnOn_ = nullptr;
    // A search's result, or why it failed (the store could not be read).
    struct Search {
        analysis::MotionReport report;
        std::string error;
    };
    QFutureWatcher<Search> watcher_;
    // The running search's store (kept alive until its result is merged), span and rows.
    std::shared_ptr<const store::SampleStore> searching_;
    analysis::RowSpan span_{};
    std::size_t rows_ = 0;
    double rateHz_ = 0.0;
    TimeShading shades_;
    bool complete_ = true;             // every segment's end was among the rows drawn
    std::size_t shownSegments_ = 0;    // the segments the banner said (closed: new ones)
    const void* shownBoard_ = nullptr; // the bench board shown (compared, never read)
    std::uint64_t searches_ = 0;
    std::uint64_t skipped_ = 0;
};

} // namespace imutester::ui
