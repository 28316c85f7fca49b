#include "TimeSeriesView.h"

#include "ElidedLabel.h"
#include "PlotStyle.h"
#include "TimeSeriesBuffer.h"

#include <QCheckBox>
#include <QComboBox>
#include <QElapsedTimer>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QVBoxLayout>

#include <qcustomplot.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace imutester::ui {
namespace {

QString plotTitle(noise::Sensor sensor) {
    switch (sensor) {
    case noise::Sensor::Accelerometer:
        return QObject::tr("Accelerometer");
    case noise::Sensor::Gyroscope:
        return QObject::tr("Gyroscope");
    case noise::Sensor::Magnetometer:
        return QObject::tr("Magnetometer");
    case noise::Sensor::Other:
        break;
    }
    return QObject::tr("Channels");
}

} // namespace

TimeSeriesView::TimeSeriesView(QWidget* parent)
    : QWidget(parent) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(4, 4, 4, 4);
    layout->setSpacing(4);
    auto* controls = new QHBoxLayout;
    controls->addWidget(new QLabel(tr("Window:"), this));
    window_combo_ = new QComboBox(this);
    window_combo_->setObjectName(QStringLiteral("windowCombo"));
    const std::pair<const char*, double> windows[] = {
        {"10 s", 10.0},    {"30 s", 30.0},     {"1 min", 60.0}, {"5 min", 300.0},
        {"10 min", 600.0}, {"30 min", 1800.0}, {"1 h", 3600.0}, {"Whole recording", 0.0}};
    for (const auto& [label, seconds] : windows) {
        window_combo_->addItem(tr(label), seconds);
    }
    window_combo_->setCurrentIndex(1);
    controls->addWidget(window_combo_);
    pause_ = new QPushButton(tr("Pause"), this);
    pause_->setObjectName(QStringLiteral("pauseButton"));
    pause_->setCheckable(true);
    pause_->setToolTip(tr("Freeze the plots (acquisition and recording go on)  [Space]"));
    controls->addWidget(pause_);
    raw_check_ = new QCheckBox(tr("Raw counts"), this);
    raw_check_->setObjectName(QStringLiteral("rawCountsCheck"));
    controls->addWidget(raw_check_);
    // The cursor readout (t, nine axes, |B|) is elided to the room left: it never widens the
    // window (issue 15); the whole line is its tooltip and accessible name.
    readout_ = new ElidedLabel(this);
    readout_->setObjectName(QStringLiteral("crosshairReadout"));
    readout_->setAlignment(Qt::AlignRight | Qt::AlignVCenter);
    controls->addWidget(readout_, 1);
    layout->addLayout(controls);

    plot_ = new QCustomPlot(this);
    plot_->setObjectName(QStringLiteral("timeSeriesPlot"));
    plot_->setAccessibleName(tr("Time series plot"));
    plot_->setMinimumSize(320, 360);
    plot_->setNoAntialiasingOnDrag(true);
    plot_->setPlottingHint(QCP::phFastPolylines, true);
    plot_->setAutoAddPlottableToLegend(false); // each sensor's axes have their own legend
    // Nothing is drawn on the overlay layer here (no selection rectangle): without its own paint
    // buffer a replot clears and composes one full-size buffer instead of two.
    if (QCPLayer* overlay = plot_->layer(QStringLiteral("overlay"))) {
        overlay->setMode(QCPLayer::lmLogical);
    }
    // The traces are decimated to one min/max pair per pixel column: when a replot's layout gives
    // the plot another width (the window shown for the first time, or resized), decimate again,
    // or a recording opened before the window was laid out stays drawn at the 100 columns of an
    // unsized plot.
    connect(plot_, &QCustomPlot::afterLayout, this, [this] {
        if (!rects_.empty() && rects_.front()->width() != decimatedPixels_) {
            redraw();
        }
    });
    layout->addWidget(plot_, 1);

    connect(window_combo_, &QComboBox::currentIndexChanged, this,
            [this] { setWindowSeconds(window_combo_->currentData().toDouble()); });
    connect(pause_, &QPushButton::toggled, this, &TimeSeriesView::setPaused);
    connect(raw_check_, &QCheckBox::toggled, this, &TimeSeriesView::setRawCounts);
    connect(plot_, &QCustomPlot::mouseMove, this, &TimeSeriesView::mouseMoved);
    plot_->installEventFilter(this);
    rebuild();
}

void TimeSeriesView::setBuffer(const TimeSeriesBuffer* buffer) {
    buffer_ = buffer;
    rebuild();
    refresh();
}

void TimeSeriesView::rebuild() {
    plot_->clearGraphs();
    plot_->clearItems();
    plot_->plotLayout()->clear();
    readout_->clear(); // the previous source's channels are gone with their traces
    rects_.clear();
    legends_.clear();
    cursors_.clear();
    traces_.clear();

    std::vector<noise::Sensor> sensors;
    if (buffer_ != nullptr) {
        for (const TimeSeriesBuffer::Column& c : buffer_->columns()) {
            if (std::find(sensors.begin(), sensors.end(), c.sensor) == sensors.end()) {
                sensors.push_back(c.sensor);
            }
        }
        std::sort(sensors.begin(), sensors.end());
    }
    if (sensors.empty()) {
        sensors = {noise::Sensor::Accelerometer, noise::Sensor::Gyroscope,
                   noise::Sensor::Magnetometer};
    }
    auto* group = new QCPMarginGroup(plot_);
    QStringList description; // for a screen reader: which plot holds which channels
    int row = 0;
    for (const noise::Sensor sensor : sensors) {
        auto* rect = new QCPAxisRect(plot_);
        plot_->plotLayout()->addElement(row++, 0, rect);
        rect->setMarginGroup(QCP::msLeft | QCP::msRight, group);
        rect->setRangeDrag(Qt::Horizontal);
        rect->setRangeZoom(Qt::Horizontal);
        rect->axis(QCPAxis::atBottom)
            ->setLabel(row == static_cast<int>(sensors.size()) ? tr("time (s)") : QString());
        auto* legend = new QCPLegend;
        rect->insetLayout()->addElement(legend, Qt::AlignTop | Qt::AlignRight);
        legend->setLayer(QStringLiteral("legend"));
        legend->setFillOrder(QCPLayoutGrid::foColumnsFirst);
        legend->setWrap(4);
        legend->setBrush(QBrush(palette().color(QPalette::Base)));
        legend->setTextColor(palette().color(QPalette::WindowText));
        legend->setBorderPen(Qt::NoPen);
        rects_.push_back(rect);
        legends_.push_back(legend);
        QString unit;
        if (buffer_ != nullptr) {
            int index = 0;
            for (std::size_t k = 0; k < buffer_->columns().size(); ++k) {
                const TimeSeriesBuffer::Column& c = buffer_->columns()[k];
                if (c.sensor != sensor) {
                    continue;
                }
                QCPGraph* g =
                    plot_->addGraph(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
                const QString name = QString::fromStdString(c.name);
                g->setName(name);
                // A cosmetic one-pixel pen without antialiasing: a dense trace costs its pixels,
                // not its segments' geometry.
                g->setPen(QPen(PlotStyle::channelColor(name, index++), 1));
                g->setAntialiased(false);
                g->setAdaptiveSampling(false); // the data are decimated already
                legend->addItem(new QCPPlottableLegendItem(legend, g));
                traces_.push_back({static_cast<int>(k), g});
                unit = raw_ && c.scale != 1.0 ? tr("counts") : QString::fromStdString(c.unit);
            }
        }
        const QString title =
            unit.isEmpty() ? plotTitle(sensor) : tr("%1 (%2)").arg(plotTitle(sensor), unit);
        rect->axis(QCPAxis::atLeft)->setLabel(title);
        QStringList names;
        for (const Trace& t : traces_) {
            if (t.graph->valueAxis() == rect->axis(QCPAxis::atLeft)) {
                names << t.graph->name();
            }
        }
        description << (names.isEmpty() ? title : tr("%1: %2").arg(title, names.join(", ")));
        connect(rect->axis(QCPAxis::atBottom), qOverload<const QCPRange&>(&QCPAxis::rangeChanged),
                this, [this](const QCPRange& range) {
                    if (drawing_) {
                        return;
                    }
                    // Every rect shows the same time span.
                    drawing_ = true;
                    for (QCPAxisRect* r : rects_) {
                        r->axis(QCPAxis::atBottom)->setRange(range);
                    }
                    drawing_ = false;
                    userRangeChanged();
                });
        auto* cursor = new QCPItemStraightLine(plot_);
        cursor->setClipAxisRect(rect);
        cursor->point1->setAxes(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
        cursor->point2->setAxes(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
        cursor->point1->setCoords(-1e30, 0);
        cursor->point2->setCoords(-1e30, 1);
        QColor cc = palette().color(QPalette::WindowText);
        cc.setAlpha(120);
        cursor->setPen(QPen(cc, 1, Qt::DashLine));
        cursors_.push_back(cursor);
    }
    plot_->setAccessibleDescription(tr("Time series, one plot per sensor against time: %1")
                                        .arg(description.join(QStringLiteral("; "))));
    plot_->setInteractions(QCP::iRangeDrag | QCP::iRangeZoom);
    PlotStyle::apply(plot_);
    plot_->replot(QCustomPlot::rpQueuedReplot);
}

void TimeSeriesView::setPaused(bool paused) {
    if (paused == paused_) {
        return;
    }
    paused_ = paused;
    const QSignalBlocker block(pause_);
    pause_->setChecked(paused);
    pause_->setText(paused ? tr("Resume") : tr("Pause"));
    if (!paused) {
        redraw(); // back to following the newest data
    }
}

void TimeSeriesView::setWindowSeconds(double seconds) {
    window_ = seconds;
    const int index = window_combo_->findData(seconds);
    if (index >= 0 && index != window_combo_->currentIndex()) {
        const QSignalBlocker block(window_combo_);
        window_combo_->setCurrentIndex(index);
    }
    redraw();
}

void TimeSeriesView::setRawCounts(bool raw) {
    raw_ = raw;
    const QSignalBlocker block(raw_check_);
    raw_check_->setChecked(raw);
    rebuild();
    redraw();
}

void TimeSeriesView::refresh() {
    if (!paused_) {
        redraw();
    }
}

void TimeSeriesView::userRangeChanged() {
    // A drag or wheel zoom: stop following so the view stays where the user put it, and
    // decimate again for the new span.
    if (!paused_) {
        setPaused(true);
    }
    redraw();
}

void TimeSeriesView::redraw() {
    QElapsedTimer timer;
    timer.start();
    if (buffer_ == nullptr || rects_.empty()) {
        return;
    }
    double t0 = 0.0;
    double t1 = 1.0;
    if (paused_) {
        const QCPRange r = rects_.front()->axis(QCPAxis::atBottom)->range();
        t0 = r.lower;
        t1 = r.upper;
    } else {
        t1 = std::max(buffer_->lastTime(), window_ > 0.0 ? window_ : 1.0);
        t0 = window_ > 0.0 ? t1 - window_ : 0.0;
        if (window_ > 0.0 && buffer_->lastTime() < window_) {
            t0 = 0.0;
            t1 = window_;
        } else if (window_ <= 0.0) {
            t1 = std::max(buffer_->lastTime(), 1e-3);
        }
    }
    decimatedPixels_ = rects_.front()->width();
    const int pixels = std::max(100, decimatedPixels_);
    std::vector<std::pair<double, double>> yRange(
        rects_.size(),
        {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()});
    for (const Trace& trace : traces_) {
        const TimeSeriesBuffer::Column& c =
            buffer_->columns()[static_cast<std::size_t>(trace.column)];
        buffer_->decimate(trace.column, t0, t1, pixels, raw_ ? 1.0 : c.scale, scratch_);
        const auto rectIt =
            std::find(rects_.begin(), rects_.end(), trace.graph->keyAxis()->axisRect());
        auto& yr = yRange[static_cast<std::size_t>(rectIt - rects_.begin())];
        for (const QCPGraphData& d : scratch_) {
            if (d.key >= t0 && d.key <= t1) {
                yr.first = std::min(yr.first, d.value);
                yr.second = std::max(yr.second, d.value);
            }
        }
        trace.graph->data()->set(scratch_, true);
    }
    drawing_ = true;
    for (std::size_t i = 0; i < rects_.size(); ++i) {
        rects_[i]->axis(QCPAxis::atBottom)->setRange(t0, t1);
        auto [lo, hi] = yRange[i];
        if (lo <= hi) {
            const double pad = std::max((hi - lo) * 0.08, std::max(std::abs(hi), 1e-9) * 1e-4);
            // Room above the data for the legend in the top corner, so that it never covers a
            // trace (issue 15, item 6: |B|, the top trace, ran under it): the top of the range
            // is raised until the highest value lies below the legend's bottom edge.
            const double height = std::max(1, rects_[i]->height());
            const double legend = legends_[i]->minimumOuterSizeHint().height() + 6.0;
            const double f = std::clamp(legend / height, 0.0, 0.45);
            const double bottom = lo - pad;
            const double top = std::max(hi + pad, (hi - f * bottom) / (1.0 - f));
            rects_[i]->axis(QCPAxis::atLeft)->setRange(bottom, top);
        }
    }
    drawing_ = false;
    // Queued: many refreshes within one frame make one replot.
    plot_->replot(QCustomPlot::rpQueuedReplot);
    lastRefreshMs_ = static_cast<double>(timer.nsecsElapsed()) * 1e-6;
}

std::pair<double, double> TimeSeriesView::visibleRange() const {
    if (rects_.empty()) {
        return {0.0, 0.0};
    }
    const QCPRange r = rects_.front()->axis(QCPAxis::atBottom)->range();
    return {r.lower, r.upper};
}

int TimeSeriesView::drawnPoints(const QString& channel) const {
    for (const Trace& t : traces_) {
        if (t.graph->name() == channel) {
            return t.graph->dataCount();
        }
    }
    return -1;
}

QString TimeSeriesView::readout() const {
    return readout_->text();
}

bool TimeSeriesView::eventFilter(QObject* watched, QEvent* event) {
    if (watched == plot_ && event->type() == QEvent::Leave) {
        clearCursor();
    }
    return QWidget::eventFilter(watched, event);
}

void TimeSeriesView::clearCursor() {
    readout_->clear();
    for (QCPItemStraightLine* c : cursors_) {
        c->point1->setCoords(-1e30, 0); // off every axis, as before the first move
        c->point2->setCoords(-1e30, 1);
    }
    plot_->replot(QCustomPlot::rpQueuedReplot);
}

void TimeSeriesView::mouseMoved(QMouseEvent* event) {
    if (buffer_ == nullptr || buffer_->size() == 0 || rects_.empty()) {
        return;
    }
    const double t = rects_.front()->axis(QCPAxis::atBottom)->pixelToCoord(event->position().x());
    for (QCPItemStraightLine* c : cursors_) {
        c->point1->setCoords(t, 0);
        c->point2->setCoords(t, 1);
    }
    const auto [i, unused] = buffer_->indexRange(t, t);
    Q_UNUSED(unused);
    const std::size_t row = std::min(i, buffer_->size() - 1);
    QString text = tr("t = %1 s").arg(buffer_->timeAt(row), 0, 'f', 3);
    for (const Trace& trace : traces_) {
        const TimeSeriesBuffer::Column& c =
            buffer_->columns()[static_cast<std::size_t>(trace.column)];
        const double v = buffer_->valueAt(trace.column, row) * (raw_ ? 1.0 : c.scale);
        text += QStringLiteral("  %1 %2").arg(trace.graph->name(), QString::number(v, 'g', 5));
    }
    readout_->setText(text);
    plot_->replot(QCustomPlot::rpQueuedReplot);
}

} // namespace imutester::ui
