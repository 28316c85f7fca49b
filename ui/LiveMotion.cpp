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
    connect(&watcher_, &QFutureWatcher<analysis::MotionReport>::finished, this,
            &LiveMotion::searchDone);
    connect(&live_, &LiveSessionController::replacingData, this, &LiveMotion::clear);
    connect(&bench_, &BenchViewController::shownChanged, this, [this] {
        if (bench_.shownBoard() != shownBoard_) {
            shownBoard_ = bench_.shownBoard();
            clear(); // another board, or none: nothing of the one before stays
        }
    });
    // The time series rebuilds its axes (a session shown, a board's scale known) and deletes
    // the shading with them: drawn again on the next display tick.
    const auto redraw = [this] {
        if (!shades_.intact()) {
            show();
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
    tracker_ = analysis::MotionTracker(seconds);
    clear();
}

void LiveMotion::clear() {
    ++generation_;
    tracker_.clear();
    tracked_ = nullptr;
    drawnOn_ = nullptr;
    rows_ = 0;
    shownSegments_ = 0;
    shades_.clear(*series_.plot());
    banner_->hide();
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
    if (s.store.get() != tracked_) {
        clear(); // a new session (a reconnection to another board): its own segments only
        tracked_ = s.store.get();
    }
    if (watcher_.isRunning()) {
        ++skipped_; // never two at once: this tick's rows go to the next search
        return;
    }
    const std::size_t rows = s.store->rows();
    if (!(s.rateHz > 0.0) || rows == 0 || rows == rows_) {
        return; // the rate not known yet, or nothing new
    }
    rateHz_ = s.rateHz;
    drawnOn_ = s.buffer;
    rows_ = rows;
    span_ = tracker_.nextSpan(rows, s.rateHz);
    searching_ = generation_;
    ++searches_;
    watcher_.setFuture(QtConcurrent::run(
        [data = dataSet(s, rows), span = span_] { return analysis::findMotion(*data, span); }));
}

void LiveMotion::searchDone() {
    if (searching_ != generation_) {
        return; // another session came meanwhile
    }
    tracker_.merge(watcher_.result(), span_, rows_, rateHz_);
    show();
    emit searched();
}

double LiveMotion::timeAt(double seconds) const {
    const std::size_t rows = drawnOn_ ? drawnOn_->size() : 0;
    if (rows == 0 || !(rateHz_ > 0.0)) {
        return seconds;
    }
    const double row = std::nearbyint(seconds * rateHz_);
    if (row >= static_cast<double>(rows)) {
        return drawnOn_->lastTime() + 1.0 / rateHz_; // rows the plot has not taken yet
    }
    return drawnOn_->timeAt(static_cast<std::size_t>(std::max(0.0, row)));
}

void LiveMotion::show() {
    QCustomPlot* plot = series_.plot();
    shades_.clear(*plot);
    const analysis::MotionReport& m = tracker_.report();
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
    for (const analysis::TimeSegment& segment : m.moving) {
        shades_.add(*plot, timeAt(segment.startS), timeAt(segment.endS), kMovingColour);
    }
    plot->replot(QCustomPlot::rpQueuedReplot);
}

} // namespace imutester::ui
