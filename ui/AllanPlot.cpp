#include "AllanPlot.h"

#include "AllanText.h"
#include "PlotStyle.h"

#include <QToolTip>

#include <algorithm>
#include <cmath>

namespace imutester::ui {
namespace {

// The reference slopes of IEEE Std 952 Annex C on a log-log Allan plot and the noise each one
// stands for (for a gyroscope; the accelerometer's words are in brackets).
struct ReferenceSlope {
    double slope;
    const char* label;  // at the guide's end, small: only the slope
    const char* legend; // in the legend, below the plot: what it stands for
    Qt::PenStyle pen;
};
constexpr ReferenceSlope kSlopes[] = {
    {-1.0, "\u22121", "\u22121 quantization", Qt::DashDotDotLine},
    {-0.5, "\u2212\u00bd", "\u2212\u00bd white noise (ARW, VRW)", Qt::DashLine},
    {0.0, "0", "0 bias instability", Qt::DotLine},
    {0.5, "+\u00bd", "+\u00bd rate random walk", Qt::DashDotLine},
    {1.0, "+1", "+1 rate ramp", Qt::DashDotDotLine},
};

// What the noise identification's alpha (S_y(f) ~ f^alpha) is called (SP 1065, Table 5), in
// the words of the sensor: a gyroscope's or accelerometer's samples are rates, so white FM is
// their white rate noise, the angle (velocity) random walk of IEEE Std 952.
QString noiseName(int alpha, noise::Sensor sensor) {
    const bool gyro = sensor == noise::Sensor::Gyroscope;
    if (gyro || sensor == noise::Sensor::Accelerometer) {
        switch (alpha) {
        case 2:
            return gyro ? QObject::tr("angle quantization") : QObject::tr("velocity quantization");
        case 1:
            return gyro ? QObject::tr("flicker angle noise")
                        : QObject::tr("flicker velocity noise");
        case 0:
            return gyro ? QObject::tr("white rate noise, angle random walk")
                        : QObject::tr("white acceleration noise, velocity random walk");
        case -1:
            return QObject::tr("flicker rate noise, bias instability");
        case -2:
            return gyro ? QObject::tr("rate random walk") : QObject::tr("acceleration random walk");
        default:
            return QString();
        }
    }
    switch (alpha) {
    case 2:
        return QObject::tr("white PM");
    case 1:
        return QObject::tr("flicker PM");
    case 0:
        return QObject::tr("white FM");
    case -1:
        return QObject::tr("flicker FM");
    case -2:
        return QObject::tr("random-walk FM");
    default:
        break;
    }
    return QString();
}

} // namespace

bool segmentCrossesRect(const QLineF& line, const QRectF& rect) {
    if (rect.contains(line.p1()) || rect.contains(line.p2())) {
        return true;
    }
    const QLineF edges[] = {{rect.topLeft(), rect.topRight()},
                            {rect.topRight(), rect.bottomRight()},
                            {rect.bottomRight(), rect.bottomLeft()},
                            {rect.bottomLeft(), rect.topLeft()}};
    return std::any_of(std::begin(edges), std::end(edges), [&](const QLineF& e) {
        return line.intersects(e) == QLineF::BoundedIntersection;
    });
}

AllanPlot::AllanPlot(QWidget* parent)
    : QCustomPlot(parent) {
    setObjectName(QStringLiteral("allanPlot"));
    setAccessibleName(tr("Allan deviation plot"));
    setMinimumSize(320, 240);
    setInteractions(QCP::iRangeDrag | QCP::iRangeZoom);
    for (QCPAxis* axis : {xAxis, yAxis}) {
        axis->setScaleType(QCPAxis::stLogarithmic);
        QSharedPointer<QCPAxisTickerLog> ticker(new QCPAxisTickerLog);
        axis->setTicker(ticker);
        axis->setNumberFormat(QStringLiteral("eb"));
        axis->setNumberPrecision(0);
        axis->grid()->setSubGridVisible(true);
    }
    xAxis->setLabel(tr("averaging time \u03c4 (s)"));
    yAxis->setLabel(tr("deviation"));
    // The legend below the axes, never over the long-tau end where bias instability is read
    // (issue 15), in the window and in exported images alike.
    legend->setVisible(true);
    axisRect()->insetLayout()->take(legend);
    plotLayout()->addElement(1, 0, legend);
    plotLayout()->setRowStretchFactor(1, 0.001);
    legend->setFillOrder(QCPLayoutGrid::foColumnsFirst);
    legend->setWrap(3);
    // As many columns as the width holds: fewer rows leave the axes their height (issue 23).
    connect(this, &QCustomPlot::beforeReplot, this, &AllanPlot::fitLegendColumns);
    // The slope labels keep off the curves at every size (the tables' tab resizes the plot).
    connect(this, &QCustomPlot::afterLayout, this, [this] {
        if (!labelPlaces_.empty() && axisRect()->rect() != placedFor_) {
            placeSlopeLabels();
        }
    });
    legend->setBorderPen(Qt::NoPen);
    legend->setMargins(QMargins(4, 0, 4, 2));
    PlotStyle::apply(this);
    // A zoom or pan is the user's: kept over refreshes until Reset zoom (issue 15).
    for (QCPAxis* axis : {xAxis, yAxis}) {
        connect(axis, qOverload<const QCPRange&>(&QCPAxis::rangeChanged), this, [this] {
            if (!drawing_) {
                zoomed_ = true;
                emit zoomedByUser();
            }
        });
    }
    connect(this, &QCustomPlot::mouseMove, this, [this](QMouseEvent* event) {
        const QString tip = pointToolTipAt(event->position());
        if (tip.isEmpty()) {
            QToolTip::hideText();
        } else {
            QToolTip::showText(event->globalPosition().toPoint(), tip, this);
        }
    });
}

void AllanPlot::fitLegendColumns() {
    // The grid's cells in their order; the empty ones a previous wrap left are no items.
    std::vector<int> widths;
    for (int i = 0; i < legend->itemCount(); ++i) {
        if (const QCPAbstractLegendItem* item = legend->item(i)) {
            widths.push_back(item->minimumOuterSizeHint().width());
        }
    }
    const int count = static_cast<int>(widths.size());
    if (count == 0) {
        return;
    }
    const int room = viewport().width() - legend->margins().left() - legend->margins().right();
    int columns = 1;
    for (int k = count; k > 1; --k) {
        int total = legend->columnSpacing() * (k - 1);
        for (int c = 0; c < k; ++c) {
            int widest = 0;
            for (int i = c; i < count; i += k) {
                widest = std::max(widest, widths[static_cast<std::size_t>(i)]);
            }
            total += widest;
        }
        if (total <= room) {
            columns = k;
            break;
        }
    }
    if (columns != legend->wrap()) {
        // Taken out under the old wrap (a linear index means a cell by the wrap), put back
        // under the new one, in their order.
        QList<QCPLayoutElement*> items;
        for (int i = 0; i < legend->elementCount(); ++i) {
            if (legend->elementAt(i) != nullptr) {
                items << legend->takeAt(i);
            }
        }
        legend->simplify();
        legend->setWrap(columns);
        for (QCPLayoutElement* item : items) {
            legend->addElement(item);
        }
    }
}

void AllanPlot::clearDrawing() {
    overlays_.clear();
    slopeGraphs_.clear();
    slopeLabels_.clear();
    labelPlaces_.clear();
    clearGraphs();
    clearItems();
    for (QCPErrorBars* b : bars_) {
        removePlottable(b);
    }
    bars_.clear();
    curves_.clear();
}

QStringList AllanPlot::draw(const analysis::AllanJobResult& result, const Layers& layers,
                            const SensorOf& sensorOf) {
    shown_ = &result;
    sensorOf_ = sensorOf;
    clearDrawing();
    Extent extent;
    QStringList units;
    QStringList errors;
    int index = 0;
    for (const analysis::AllanChannelResult& ch : result.channels) {
        const QString name = QString::fromStdString(ch.name);
        if (!ch.error.empty()) {
            errors << tr("%1: %2").arg(name, QString::fromStdString(ch.error));
            continue;
        }
        drawCurve(ch, PlotStyle::channelColor(name, index++), sensorOf(ch.name), layers.errorBars,
                  extent);
        const QString unit = QString::fromStdString(ch.unit);
        if (!unit.isEmpty() && !units.contains(unit)) {
            units << unit;
        }
    }
    const QString stat = statisticTitle(result.settings.statistic);
    yAxis->setLabel(units.isEmpty() ? stat : tr("%1 (%2)").arg(stat, units.join(", ")));
    setRanges(extent);
    if (layers.slopes) {
        drawSlopes();
    }
    drawOverlays(layers.repaired, layers.model);
    return errors;
}

void AllanPlot::drawCurve(const analysis::AllanChannelResult& ch, const QColor& color,
                          noise::Sensor sensor, bool errorBars, Extent& extent) {
    const QString name = QString::fromStdString(ch.name);
    QCPGraph* graph = addGraph();
    graph->setName(name);
    // Colour by axis (as in the time series), marker and line by sensor.
    graph->setPen(
        QPen(color, 1.8, sensor == noise::Sensor::Magnetometer ? Qt::DashLine : Qt::SolidLine));
    const QCPScatterStyle::ScatterShape shape =
        sensor == noise::Sensor::Gyroscope      ? QCPScatterStyle::ssSquare
        : sensor == noise::Sensor::Magnetometer ? QCPScatterStyle::ssTriangle
                                                : QCPScatterStyle::ssDisc;
    graph->setScatterStyle(QCPScatterStyle(shape, color, color, 6));
    QVector<double> keys;
    QVector<double> values;
    QVector<double> minus;
    QVector<double> plus;
    for (const allan::DeviationPoint& p : ch.deviation.points) {
        if (!(p.dev > 0.0)) {
            continue; // log axis: a zero deviation (constant data) cannot be drawn
        }
        keys << p.tau;
        values << p.dev;
        const bool haveInterval = p.devLow > 0.0 && p.devHigh >= p.dev;
        minus << (haveInterval ? p.dev - p.devLow : 0.0);
        plus << (haveInterval ? p.devHigh - p.dev : 0.0);
        extent.xMin = std::min(extent.xMin, p.tau);
        extent.xMax = std::max(extent.xMax, p.tau);
        extent.yMin = std::min(extent.yMin, haveInterval ? p.devLow : p.dev);
        extent.yMax = std::max(extent.yMax, haveInterval ? p.devHigh : p.dev);
    }
    graph->setData(keys, values, true);
    curves_.insert(name, graph);
    if (errorBars) {
        auto* bars = new QCPErrorBars(xAxis, yAxis);
        bars->removeFromLegend();
        bars->setDataPlottable(graph);
        bars->setData(minus, plus);
        QColor barColor = color;
        barColor.setAlpha(150);
        bars->setPen(QPen(barColor, 1));
        bars->setWhiskerWidth(5);
        bars_.push_back(bars);
    }
}

void AllanPlot::setRanges(const Extent& extent) {
    if (extent.xMax > 0.0) {
        autoX_ = QCPRange(extent.xMin / 1.6, extent.xMax * 1.6);
        autoY_ = QCPRange(extent.yMin / 2.0, extent.yMax * 2.0);
    } else {
        autoX_ = QCPRange(0.01, 1000);
        autoY_ = QCPRange(1e-4, 1);
    }
    if (!zoomed_) {
        drawing_ = true;
        xAxis->setRange(autoX_);
        yAxis->setRange(autoY_);
        drawing_ = false;
    }
}

void AllanPlot::resetRanges() {
    zoomed_ = false;
    drawing_ = true;
    xAxis->setRange(autoX_);
    yAxis->setRange(autoY_);
    drawing_ = false;
}

// Overlays of the oversampled sensors, for the channels on the plot.
void AllanPlot::drawOverlays(bool repaired, bool model) {
    for (const analysis::SensorOversampling& s : shown_->sensors) {
        if (!s.oversampled) {
            continue;
        }
        for (const analysis::SensorOversampling::Overlay& o : s.overlays) {
            const QString name = QString::fromStdString(o.channel);
            QCPGraph* base = curves_.value(name);
            if (base == nullptr) {
                continue;
            }
            const QColor color = base->pen().color();
            if (repaired && !o.repaired.points.empty()) {
                QCPGraph* g = addGraph();
                g->setName(tr("%1 repaired").arg(name));
                g->setPen(QPen(color.darker(130), 1.5, Qt::DashLine));
                g->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssTriangle, 6));
                for (const allan::DeviationPoint& p : o.repaired.points) {
                    if (p.dev > 0.0) {
                        g->addData(p.tau, p.dev);
                    }
                }
                overlays_.insert(g->name(), g);
            }
            if (model && !o.modelDev.empty()) {
                QCPGraph* g = addGraph();
                g->setName(tr("%1 model (R = %2)").arg(name).arg(s.refreshRatio, 0, 'f', 1));
                g->setPen(QPen(color.lighter(130), 2.0, Qt::DotLine));
                for (std::size_t i = 0; i < o.modelDev.size(); ++i) {
                    g->addData(o.modelTau[i], o.modelDev[i]);
                }
                overlays_.insert(tr("%1 model").arg(name), g);
            }
        }
    }
}

// What the plot shows, for a screen reader (the curves are pixels otherwise): per curve its
// range of tau and deviation and its minimum, where bias instability is read.
void AllanPlot::describe() {
    if (shown_ == nullptr) {
        return;
    }
    const QString stat = statisticTitle(shown_->settings.statistic);
    QStringList parts;
    for (const analysis::AllanChannelResult& ch : shown_->channels) {
        const allan::DeviationPoint* first = nullptr;
        const allan::DeviationPoint* last = nullptr;
        const allan::DeviationPoint* lowest = nullptr;
        for (const allan::DeviationPoint& p : ch.deviation.points) {
            if (!(p.dev > 0.0)) {
                continue;
            }
            first = first == nullptr ? &p : first;
            last = &p;
            lowest = lowest == nullptr || p.dev < lowest->dev ? &p : lowest;
        }
        const QString name = QString::fromStdString(ch.name);
        if (first == nullptr) {
            parts << tr("%1: no points").arg(name);
            continue;
        }
        const QString unit =
            ch.unit.empty() ? QString() : QStringLiteral(" ") + QString::fromStdString(ch.unit);
        parts << tr("%1: %2 %3%4 at %5 s to %6%4 at %7 s, lowest %8%4 at %9 s")
                     .arg(name, stat)
                     .arg(first->dev, 0, 'g', 3)
                     .arg(unit)
                     .arg(first->tau, 0, 'g', 3)
                     .arg(last->dev, 0, 'g', 3)
                     .arg(last->tau, 0, 'g', 3)
                     .arg(lowest->dev, 0, 'g', 3)
                     .arg(lowest->tau, 0, 'g', 3);
    }
    setAccessibleDescription(parts.isEmpty() ? tr("No curves") : parts.join(QStringLiteral("; ")));
}

std::optional<QPointF> AllanPlot::freeLabelPlace(QPointF at, QSizeF size, bool rightOf,
                                                 std::vector<QRectF>& taken) const {
    const QRectF area = axisRect()->rect();
    if (area.width() <= 50) {
        return at; // not laid out yet: pixels mean nothing
    }
    // The curves as pixel segments.
    std::vector<QLineF> segments;
    for (const QCPGraph* g : curves_) {
        for (int i = 1; i < g->dataCount(); ++i) {
            segments.emplace_back(xAxis->coordToPixel(g->dataMainKey(i - 1)),
                                  yAxis->coordToPixel(g->dataMainValue(i - 1)),
                                  xAxis->coordToPixel(g->dataMainKey(i)),
                                  yAxis->coordToPixel(g->dataMainValue(i)));
        }
    }
    for (int step = 0; step <= 16; ++step) {
        // 0, up, down, two up, two down, ... half a label's height at a time.
        const double dy = (step % 2 == 1 ? -1.0 : 1.0) * ((step + 1) / 2) * size.height() * 0.5;
        const QPointF p(at.x(), at.y() + dy);
        const QRectF rect(rightOf ? p.x() : p.x() - size.width(), p.y() - size.height(),
                          size.width(), size.height());
        if (!area.contains(rect) ||
            std::any_of(taken.begin(), taken.end(),
                        [&](const QRectF& r) { return r.intersects(rect); }) ||
            std::any_of(segments.begin(), segments.end(),
                        [&](const QLineF& l) { return segmentCrossesRect(l, rect); })) {
            continue;
        }
        taken.push_back(rect);
        return p;
    }
    return std::nullopt;
}

void AllanPlot::drawSlopes() {
    // The fan is anchored on the first curve: left of the anchor the falling slopes, right of it
    // the rising ones, so each guide lies where its noise dominates a typical IMU curve. The
    // anchor is the curve's minimum when first drawn and stays at that tau over refreshes (it
    // jumped on every live refresh before issue 15) until the curve, the statistic or the
    // channel changes or the minimum moves more than an octave away.
    const analysis::AllanChannelResult* first = nullptr;
    for (const analysis::AllanChannelResult& ch : shown_->channels) {
        if (ch.error.empty() && !ch.deviation.points.empty()) {
            first = &ch;
            break;
        }
    }
    if (first == nullptr) {
        return;
    }
    std::vector<allan::DeviationPoint> pts;
    for (const allan::DeviationPoint& p : first->deviation.points) {
        if (p.dev > 0.0) {
            pts.push_back(p);
        }
    }
    if (pts.empty()) {
        return;
    }
    const auto minIt = std::min_element(pts.begin(), pts.end(),
                                        [](const auto& a, const auto& b) { return a.dev < b.dev; });
    const double tauMin = pts.front().tau;
    const double tauMax = pts.back().tau;
    const bool keep = anchor_.channel == first->name &&
                      anchor_.statistic == shown_->settings.statistic && anchor_.tau >= tauMin &&
                      anchor_.tau <= tauMax && std::abs(std::log2(minIt->tau / anchor_.tau)) <= 1.0;
    if (!keep) {
        anchor_ = {first->name, shown_->settings.statistic, minIt->tau};
    }
    // The curve's level at the anchor (log-log interpolation between its neighbours).
    const double t0 = anchor_.tau;
    const auto after = std::lower_bound(pts.begin(), pts.end(), t0,
                                        [](const auto& p, double tau) { return p.tau < tau; });
    double d0 = after == pts.end() ? pts.back().dev : after->dev;
    if (after != pts.begin() && after != pts.end() && after->tau > t0) {
        const auto before = after - 1;
        const double f = std::log(t0 / before->tau) / std::log(after->tau / before->tau);
        d0 = std::exp(std::log(before->dev) + f * (std::log(after->dev) - std::log(before->dev)));
    }
    QColor color = palette().color(QPalette::WindowText);
    color.setAlpha(110);
    QFont f = font();
    f.setPointSizeF(f.pointSizeF() * 0.85);
    const QFontMetricsF metrics(f);
    for (const ReferenceSlope& s : kSlopes) {
        // The falling guides run from the leftmost tau to the anchor, the rising ones onwards.
        double a = t0;
        double b = t0;
        if (s.slope < 0.0) {
            a = tauMin;
        } else if (s.slope > 0.0) {
            b = tauMax;
        } else {
            a = std::max(tauMin, t0 / 10.0);
            b = std::min(tauMax, t0 * 10.0);
        }
        if (!(b > a)) {
            continue;
        }
        QCPGraph* g = addGraph();
        g->setName(QString::fromUtf8(s.legend));
        g->setPen(QPen(color, 1, s.pen));
        g->setData({a, b}, {d0 * std::pow(a / t0, s.slope), d0 * std::pow(b / t0, s.slope)}, true);
        slopeGraphs_.push_back(g);
        // Only the slope at the guide's end: its meaning is in the legend. The label goes where
        // no curve and no other label is (issue 23: they sat on the curves), moved up or down
        // from the guide's end, again whenever the axes change size (placeSlopeLabels); one
        // that finds no room is hidden.
        const double lx = s.slope < 0.0 ? a : b;
        const QString text = QString::fromUtf8(s.label);
        const QSizeF size = metrics.size(Qt::TextSingleLine, text) + QSizeF(4, 2);
        auto* label = new QCPItemText(this);
        label->setClipToAxisRect(true);
        label->setPositionAlignment((s.slope < 0.0 ? Qt::AlignLeft : Qt::AlignRight) |
                                    Qt::AlignBottom);
        label->setText(text);
        label->setColor(color.darker(100));
        label->setFont(f);
        slopeLabels_.push_back(label);
        labelPlaces_.push_back({label, lx, d0 * std::pow(lx / t0, s.slope), size, s.slope < 0.0});
    }
    placeSlopeLabels();
}

void AllanPlot::placeSlopeLabels() {
    placedFor_ = axisRect()->rect();
    std::vector<QRectF> taken;
    for (const LabelPlace& p : labelPlaces_) {
        const std::optional<QPointF> at =
            freeLabelPlace(QPointF(xAxis->coordToPixel(p.tau), yAxis->coordToPixel(p.dev)), p.size,
                           p.rightOf, taken);
        p.label->setVisible(at.has_value());
        if (at) {
            p.label->position->setCoords(p.tau, yAxis->pixelToCoord(at->y()));
        }
    }
}

QString AllanPlot::pointToolTip(const QString& channel, int index) const {
    if (shown_ == nullptr) {
        return {};
    }
    for (const analysis::AllanChannelResult& ch : shown_->channels) {
        if (QString::fromStdString(ch.name) != channel) {
            continue;
        }
        std::vector<const allan::DeviationPoint*> drawn;
        for (const allan::DeviationPoint& p : ch.deviation.points) {
            if (p.dev > 0.0) {
                drawn.push_back(&p); // the graph's points: the positive ones
            }
        }
        if (index < 0 || index >= static_cast<int>(drawn.size())) {
            return {};
        }
        const allan::DeviationPoint& p = *drawn[static_cast<std::size_t>(index)];
        const QString unit =
            ch.unit.empty() ? QString() : QStringLiteral(" ") + QString::fromStdString(ch.unit);
        QStringList lines;
        lines << tr("%1   %2").arg(channel, statisticTitle(shown_->settings.statistic));
        lines << tr("\u03c4 = %1 s   (m = %2)").arg(formatValue4(p.tau)).arg(p.m);
        lines << tr("\u03c3 = %1%2").arg(formatValue4(p.dev), unit);
        if (p.devLow > 0.0 && p.devHigh >= p.dev) {
            lines << tr("%1 % interval: %2 \u2026 %3%4   (edf %5)")
                         .arg(std::round(ch.deviation.confidence * 1000.0) / 10.0)
                         .arg(formatValue4(p.devLow), formatValue4(p.devHigh), unit)
                         .arg(p.edf, 0, 'f', 1);
        } else {
            lines << tr("no confidence interval for this point");
        }
        lines << tr("n = %1 terms").arg(p.n);
        const QString noise =
            noiseName(p.alpha, sensorOf_ ? sensorOf_(ch.name) : noise::Sensor::Other);
        if (p.edf > 0.0 && !noise.isEmpty()) {
            lines << tr("noise: \u03b1 = %1 (%2)").arg(p.alpha).arg(noise);
        }
        return lines.join(QLatin1Char('\n'));
    }
    return {};
}

QString AllanPlot::pointToolTipAt(QPointF pixel) const {
    // The nearest drawn point of a curve within a few pixels.
    constexpr double kReach = 8.0;
    double best = kReach * kReach;
    QString channel;
    int index = -1;
    for (auto it = curves_.cbegin(); it != curves_.cend(); ++it) {
        const QCPGraph* g = it.value();
        for (int i = 0; i < g->dataCount(); ++i) {
            const double dx = xAxis->coordToPixel(g->dataMainKey(i)) - pixel.x();
            const double dy = yAxis->coordToPixel(g->dataMainValue(i)) - pixel.y();
            if (dx * dx + dy * dy < best) {
                best = dx * dx + dy * dy;
                channel = it.key();
                index = i;
            }
        }
    }
    return index < 0 ? QString() : pointToolTip(channel, index);
}

std::vector<QRectF> AllanPlot::slopeLabelRects() const {
    std::vector<QRectF> rects;
    for (const QCPItemText* label : slopeLabels_) {
        if (!label->visible()) {
            continue;
        }
        const QPointF at = label->position->pixelPosition();
        const QSizeF size =
            QFontMetricsF(label->font()).size(Qt::TextSingleLine, label->text()) + QSizeF(4, 2);
        const bool left = (label->positionAlignment() & Qt::AlignLeft) != 0;
        rects.emplace_back(left ? at.x() : at.x() - size.width(), at.y() - size.height(),
                           size.width(), size.height());
    }
    return rects;
}

} // namespace imutester::ui
