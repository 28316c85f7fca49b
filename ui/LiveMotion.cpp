#include "LiveMotion.h"

#include "Banner.h"
#include "BenchBoard.h"
#include "BenchViewController.h"
#include "LiveSessionController.h"
#include "TimeSeriesBuffer.h"
#include "TimeSeriesView.h"

#include "acquisition/AcquisitionSession.h"
#include "analysis/SourceHeader.h"
#include "protocol/Sample.h"
#include "store/SampleStore.h"

#include <QtConcurrent>
#include <qcustomplot.h>

#include <cmath>

namespace imutester::ui {
namespace {

constexpr int kSearchIntervalMs = 3000;      // as the live Allan refresh
const QColor kMovingColour(255, 140, 0, 60); // as RangeSelection's

} // namespace

LiveMotion::LiveMotion(LiveSessionController& live, BenchViewController& bench,
                       TimeSeriesView& series, const TimeSeriesBuffer& windowBuffer,
                       QWidget* bannerParent)
    : QObject(nullptr)
    , live_(live)
    , bench_(bench)
    , series_(series)
    , windowBuffer_(windowBuffer) {
    banner_ = new Banner(Banner::Kind::Warning, bannerParent);
    banner_->setObjectName(QStringLiteral("liveMotionBanner"));
    banner_->setDetails(
        tr("Why: the Allan deviation assumes a still sensor. A turn, a hand or a bump adds the "
           "motion's own variation to the noise: the curve bends up at the taus of the motion and "
           "the noise terms fitted to it are wrong. Segments where the accelerometer's magnitude "
           "leaves its still value, its direction turns, or the gyroscope reads more than its "
           "noise explains are shaded orange on the time series; the recording goes on. Open the "
           "recording afterwards to analyse its longest still segment."));
    banner_->addAction(
        tr("Why?"), [this](bool on) { banner_->setDetailsVisible(on); }, true);
    banner_->setClosable(true);
    banner_->hide();
    timer_.setInterval(kSearchIntervalMs);
    connect(&timer_, &QTimer::timeout, this, &LiveMotion::tick);
    timer_.start();
    connect(&watcher_, &QFutureWatcher<Search>::finished, this, &LiveMotion::searchDone);
    connect(&live_, &LiveSessionController::replacingData, this, &LiveMotion::clear);
    connect(&bench_, &BenchViewController::shownChanged, this, [this] {
        if (bench_.shownBoard() != shownBoard_) {
            shownBoard_ = bench_.shownBoard();
            clear(); // another board, or none: nothing of the one before stays
            tick();  // the one shown now: what was found in it, and a search
        }
    });
    // The time series rebuilds its axes (a session shown, a board's scale known) and deletes
    // the shading with them, or had not yet taken the rows of a segment's end: drawn again on
    // the next display tick (which replots).
    const auto redraw = [this] {
        if (!shades_.intact() || !complete_) {
            show(/*replot=*/false);
        }
    };
    connect(&live_, &LiveSessionController::samplesDisplayed, this, redraw);
    connect(&bench_, &BenchViewController::samplesDisplayed, this, redraw);
}

LiveMotion::~LiveMotion() {
    // The search holds the store; wait so it does not outlive the watcher.
    watcher_.waitForFinished();
}

void LiveMotion::setSearchSpan(double seconds) {
    spanS_ = seconds;
    clear();
    tracked_.clear(); // a running search's result finds no tracker and is dropped
}

void LiveMotion::clear() {
    shown_ = nullptr;
    drawnOn_ = nullptr;
    shownSegments_ = 0;
    shades_.clear(*series_.plot());
    banner_->hide();
}

const analysis::MotionReport& LiveMotion::motion() const noexcept {
    static const analysis::MotionReport none;
    return shown_ ? shown_->tracker.report() : none;
}

LiveMotion::Tracked& LiveMotion::trackedOf(const std::shared_ptr<const store::SampleStore>& store) {
    std::erase_if(tracked_, [&](const auto& entry) {
        return entry.second.store.expired() && &entry.second != shown_;
    });
    auto it = tracked_.find(store.get());
    if (it != tracked_.end() && it->second.store.lock() != store) {
        if (&it->second == shown_) {
            clear();
        }
        tracked_.erase(it); // another store at a freed one's address
        it = tracked_.end();
    }
    if (it == tracked_.end()) {
        it = tracked_.emplace(store.get(), Tracked{store, analysis::MotionTracker(spanS_)}).first;
    }
    return it->second;
}

LiveMotion::Subject LiveMotion::subject() const {
    Subject s;
    const acquisition::AcquisitionSession* session = nullptr;
    double measuredRate = 0.0;
    // Only what the time series draws: the bench board shown, else the window's own session.
    if (const BenchBoard* b = bench_.shownBoard(); b && series_.buffer() == &bench_.buffer()) {
        session = b->session();
        s.buffer = &bench_.buffer();
        measuredRate = b->rateHz();
    } else if (live_.acquiring() && series_.buffer() == &windowBuffer_) {
        session = live_.session();
        s.buffer = &windowBuffer_;
        measuredRate = session ? session->counters().decoder.rateHz() : 0.0;
    }
    if (session == nullptr) {
        return s;
    }
    s.store = session->history();
    const auto banner = session->board();
    // The banner's poll rate, else the device's timestamps' (as LiveThermal takes it).
    s.rateHz = banner && banner->pollHz > 0.0 ? banner->pollHz : measuredRate;
    if (banner) {
        s.scale = banner->scale;
    }
    return s;
}

std::shared_ptr<const analysis::DataSet> LiveMotion::dataSet(const Subject& s, std::size_t rows) {
    auto data = std::make_shared<analysis::DataSet>();
    data->sampleRateHz = s.rateHz;
    data->rateOrigin = "the live session";
    data->isRecording = true;
    data->rows = rows; // a prefix the store has published: every column holds it
    for (const std::string_view axis : protocol::kAxisNames) {
        const std::string name(axis);
        const analysis::Sensor sensor = analysis::sensorOf(name);
        const int column = s.store->columnIndex(name);
        if (column < 0 ||
            (sensor != analysis::Sensor::Accelerometer && sensor != analysis::Sensor::Gyroscope)) {
            continue;
        }
        analysis::Channel c;
        c.name = name;
        c.sensor = sensor;
        c.unit = analysis::physicalUnit(sensor);
        c.store = s.store;
        c.column = column;
        c.scale = analysis::countScale(sensor, s.scale);
        data->channels.push_back(std::move(c));
    }
    return data;
}

void LiveMotion::tick() {
    const Subject s = subject();
    if (!s.store) {
        return;
    }
    Tracked& t = trackedOf(s.store);
    if (&t != shown_) {
        // Another session on screen: nothing of the one before, what this one's showed.
        clear();
        shown_ = &t;
        drawnOn_ = s.buffer;
        show();
    }
    drawnOn_ = s.buffer;
    if (watcher_.isRunning()) {
        ++skipped_; // never two at once: this tick's rows go to the next search
        return;
    }
    const std::size_t rows = s.store->rows();
    if (!(s.rateHz > 0.0) || rows == 0 || rows == t.searched || t.failed) {
        return; // the rate not known yet, nothing new, or a store that cannot be read
    }
    t.searched = rows;
    searching_ = s.store;
    rows_ = rows;
    rateHz_ = s.rateHz;
    span_ = t.tracker.nextSpan(rows, s.rateHz);
    ++searches_;
    watcher_.setFuture(QtConcurrent::run([data = dataSet(s, rows), span = span_] {
        Search search;
        try {
            search.report = analysis::findMotion(*data, span);
        } catch (const std::exception& e) {
            search.error = e.what(); // a store that failed (its session says so too)
        }
        return search;
    }));
}

void LiveMotion::searchDone() {
    const std::shared_ptr<const store::SampleStore> store = std::move(searching_);
    const auto it = tracked_.find(store.get());
    if (!store || it == tracked_.end() || it->second.store.lock() != store) {
        return; // forgotten meanwhile (setSearchSpan)
    }
    // Its tracker takes it even when another session is on screen now: shown again, that
    // board's segments are all there.
    Tracked& t = it->second;
    const Search search = watcher_.result();
    if (!search.error.empty()) {
        // Said once; the segments found before stay shown.
        t.failed = true;
        if (&t == shown_) {
            banner_->setText(tr("The motion search stopped: %1. The segments shaded were found "
                                "before.")
                                 .arg(QString::fromStdString(search.error)));
            banner_->show();
        }
        return;
    }
    t.tracker.merge(search.report, span_, rows_, rateHz_);
    t.rateHz = rateHz_;
    if (&t == shown_) {
        show();
        emit searched();
    }
}

double LiveMotion::timeAt(double seconds) const {
    const std::size_t rows = drawnOn_ ? drawnOn_->size() : 0;
    const double rate = shown_ ? shown_->rateHz : 0.0;
    if (rows == 0 || !(rate > 0.0)) {
        return seconds;
    }
    const double row = std::nearbyint(seconds * rate);
    if (row >= static_cast<double>(rows)) {
        return drawnOn_->lastTime() + 1.0 / rate; // rows the plot has not taken yet
    }
    return drawnOn_->timeAt(static_cast<std::size_t>(std::max(0.0, row)));
}

void LiveMotion::show(bool replot) {
    QCustomPlot* plot = series_.plot();
    shades_.clear(*plot);
    const analysis::MotionReport& m = motion();
    complete_ = true;
    if (!m.moves()) {
        banner_->hide();
        return;
    }
    QString text = QString::fromStdString(m.summary());
    text[0] = text[0].toUpper();
    banner_->setText(text + tr(" so far. The Allan deviation assumes a still sensor: motion bends "
                               "its curve (moving segments shaded orange)."));
    // Closed, it comes back only for a new segment.
    if (m.moving.size() > shownSegments_) {
        banner_->show();
    }
    shownSegments_ = m.moving.size();
    const double rate = shown_ ? shown_->rateHz : 0.0;
    const std::size_t drawn = drawnOn_ ? drawnOn_->size() : 0;
    for (const analysis::TimeSegment& segment : m.moving) {
        shades_.add(*plot, timeAt(segment.startS), timeAt(segment.endS), kMovingColour);
        complete_ = complete_ && segment.endS * rate <= static_cast<double>(drawn);
    }
    if (replot) {
        plot->replot(QCustomPlot::rpQueuedReplot);
    }
}

} // namespace imutester::ui
