#pragma once

#include <QColor>
#include <QPointer>

#include <utility>
#include <vector>

class QCPItemRect;
class QCustomPlot;

namespace imutester::ui {

// Spans of the time axis shaded on every axis rect of a time-series plot (the moving segments,
// the range analysed), under the curves. The plot owns the items: a rebuild of its axes
// deletes them, which intact() then says.
class TimeShading {
public:
    // Adds the span [from, to) of the time axis in colour.
    void add(QCustomPlot& plot, double from, double to, const QColor& colour);
    // Removes the spans added (those the plot still holds).
    void clear(QCustomPlot& plot);
    // True when every span added is still on the plot.
    [[nodiscard]] bool intact() const noexcept;
    [[nodiscard]] bool empty() const noexcept { return items_.empty(); }
    // The spans added, in plot coordinates (one per axis rect), for tests.
    [[nodiscard]] std::vector<std::pair<double, double>> spans() const;

private:
    std::vector<QPointer<QCPItemRect>> items_;
};

} // namespace imutester::ui
