#pragma once

#include "analysis/AllanJob.h"

#include <QHash>
#include <QLineF>
#include <QRectF>
#include <QStringList>
#include <qcustomplot.h>

#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace imutester::ui {

// True when the segment line touches rect (an end inside, or crossing an edge): a label there
// would sit on a curve.
[[nodiscard]] bool segmentCrossesRect(const QLineF& line, const QRectF& rect);

// The Allan view's log-log stability plot: one curve per channel with its confidence interval
// as error bars, the reference slopes of IEEE Std 952 with their labels, the overlays of the
// oversampled sensors (repaired curve, held-noise model), a tooltip per point and a zoom or pan
// that is the user's until resetRanges(). It draws a result; it computes nothing.
class AllanPlot : public QCustomPlot {
    Q_OBJECT
public:
    // What is drawn besides the curves (the view's check boxes and the banners' buttons).
    struct Layers {
        bool errorBars = true;
        bool slopes = true;
        bool repaired = false;
        bool model = false;
    };
    // The sensor of a channel, by name: its curve's line and marker.
    using SensorOf = std::function<noise::Sensor(const std::string& channel)>;

    explicit AllanPlot(QWidget* parent = nullptr);

    // Draws result (replacing what was drawn) and returns the channels' errors ("x: ...").
    // Hazard: the plot keeps a pointer to result for its tooltips; the owner keeps it alive
    // and unchanged until the next draw.
    QStringList draw(const analysis::AllanJobResult& result, const Layers& layers,
                     const SensorOf& sensorOf);
    // Describes the drawn curves for a screen reader (the plot's accessible description).
    void describe();

    [[nodiscard]] QCPGraph* curve(const QString& channel) const { return curves_.value(channel); }
    // Graph of an overlay: "<channel> repaired" or "<channel> model", null when not drawn.
    [[nodiscard]] QCPGraph* overlay(const QString& name) const { return overlays_.value(name); }

    // True after the user zoomed or panned: draws keep the ranges until resetRanges().
    [[nodiscard]] bool zoomed() const noexcept { return zoomed_; }
    // Another source: its own ranges at the next draw.
    void forgetZoom() noexcept { zoomed_ = false; }
    // Every point shown again (the ranges of the last draw).
    void resetRanges();

    // The tooltip of a drawn point (tau, sigma, interval, n, noise type); "" for none.
    [[nodiscard]] QString pointToolTip(const QString& channel, int index) const;
    // The reference slopes' labels on screen, in pixels (they never overlap), and the tau the
    // slope fan is anchored at.
    [[nodiscard]] std::vector<QRectF> slopeLabelRects() const;
    [[nodiscard]] double slopeAnchorTau() const noexcept { return anchor_.tau; }

signals:
    // The user zoomed or panned (not a draw).
    void zoomedByUser();

private:
    // The smallest and largest tau and deviation drawn (interval ends included).
    struct Extent {
        double xMin = std::numeric_limits<double>::infinity();
        double xMax = 0.0;
        double yMin = std::numeric_limits<double>::infinity();
        double yMax = 0.0;
    };
    void clearDrawing();
    // One channel's curve and its error bars; extent grows by its points.
    void drawCurve(const analysis::AllanChannelResult& channel, const QColor& color,
                   noise::Sensor sensor, bool errorBars, Extent& extent);
    void setRanges(const Extent& extent);
    void drawOverlays(bool repaired, bool model);
    void drawSlopes();
    // Places the slope labels off the curves and each other at the axes' current size.
    void placeSlopeLabels();
    // The legend's columns: as many as the plot's width holds.
    void fitLegendColumns();
    // Where a slope label of size fits near at (its anchor: bottom left when rightOf, else
    // bottom right) off every curve and every rect in taken (which it joins); nullopt when
    // there is no room.
    [[nodiscard]] std::optional<QPointF> freeLabelPlace(QPointF at, QSizeF size, bool rightOf,
                                                        std::vector<QRectF>& taken) const;
    [[nodiscard]] QString pointToolTipAt(QPointF pixel) const;

    const analysis::AllanJobResult* shown_ = nullptr; // the drawn result, owned by the caller
    SensorOf sensorOf_;                               // the tooltips' words for the noise
    QHash<QString, QCPGraph*> curves_;
    std::vector<QCPErrorBars*> bars_;
    std::vector<QCPGraph*> slopeGraphs_;
    std::vector<QCPItemText*> slopeLabels_;
    // Where each slope label belongs (its guide's end) and its size, to place it again when the
    // axes change size; placedFor_ the axes' rect it was placed for.
    struct LabelPlace {
        QCPItemText* label = nullptr;
        double tau = 0.0;
        double dev = 0.0;
        QSizeF size;
        bool rightOf = true;
    };
    std::vector<LabelPlace> labelPlaces_;
    QRect placedFor_;
    QHash<QString, QCPGraph*> overlays_;
    // Where the slope fan is anchored (kept over draws, see drawSlopes).
    struct SlopeAnchor {
        std::string channel;
        allan::Statistic statistic = allan::Statistic::Oadev;
        double tau = 0.0;
    };
    SlopeAnchor anchor_;
    bool zoomed_ = false;
    bool drawing_ = false; // range changes made by draw() are not the user's
    QCPRange autoX_{0.01, 1000};
    QCPRange autoY_{1e-4, 1};
};

} // namespace imutester::ui
