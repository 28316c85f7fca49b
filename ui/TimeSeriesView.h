#pragma once

#include "analysis/DataSet.h"

#include <QVector>

#include <QWidget>
#include <qcustomplot.h>

#include <vector>

class QCheckBox;
class QComboBox;
class QCPAxisRect;
class QCPGraph;
class QCPItemStraightLine;
class QCustomPlot;
class QMouseEvent;
class QPushButton;

namespace imutester::ui {

class ElidedLabel;
class TimeSeriesBuffer;

// The stacked time-series plots: accelerometer, gyroscope and magnetometer (with |B|), each on
// its own axes over a shared time axis; physical units or raw counts; a time window from 10 s to
// the whole recording; pause (the drawing stops, acquisition does not), zoom and pan in time, a
// crosshair readout. Draws only on refresh() (the display tick), decimated per pixel.
class TimeSeriesView : public QWidget {
    Q_OBJECT
public:
    explicit TimeSeriesView(QWidget* parent = nullptr);

    // The buffer to draw (owned by the caller, read on the GUI thread only). Rebuilds the axes.
    void setBuffer(const TimeSeriesBuffer* buffer);
    [[nodiscard]] const TimeSeriesBuffer* buffer() const noexcept { return buffer_; }
    // Takes the buffer's new rows into the plots, unless paused. Cheap: decimated per pixel.
    void refresh();

    [[nodiscard]] bool paused() const noexcept { return paused_; }
    void setPaused(bool paused);
    // Seconds of data in view while following; 0 shows the whole recording.
    void setWindowSeconds(double seconds);
    [[nodiscard]] double windowSeconds() const noexcept { return window_; }
    void setRawCounts(bool raw);
    [[nodiscard]] bool rawCounts() const noexcept { return raw_; }

    [[nodiscard]] QCustomPlot* plot() const noexcept { return plot_; }
    // The time range on screen, in seconds since the first sample.
    [[nodiscard]] std::pair<double, double> visibleRange() const;
    // Points drawn by the graph of a channel (after decimation), -1 when it has none.
    [[nodiscard]] int drawnPoints(const QString& channel) const;
    // Milliseconds the last refresh took (decimation and replot).
    [[nodiscard]] double lastRefreshMs() const noexcept { return lastRefreshMs_; }
    [[nodiscard]] QString readout() const;

protected:
    // The mouse leaving the plot clears the readout and hides the cursor (issue 23).
    bool eventFilter(QObject* watched, QEvent* event) override;

private:
    struct Trace {
        int column = -1;
        QCPGraph* graph = nullptr;
    };
    void rebuild();
    void redraw();
    void userRangeChanged();
    void mouseMoved(QMouseEvent* event);
    void clearCursor();

    QComboBox* window_combo_ = nullptr;
    QPushButton* pause_ = nullptr;
    QCheckBox* raw_check_ = nullptr;
    ElidedLabel* readout_ = nullptr;
    QCustomPlot* plot_ = nullptr;
    std::vector<QCPAxisRect*> rects_;
    std::vector<QCPLegend*> legends_; // one per rect, in its top right corner
    std::vector<QCPItemStraightLine*> cursors_;
    std::vector<Trace> traces_;
    const TimeSeriesBuffer* buffer_ = nullptr;
    QVector<QCPGraphData> scratch_;

    bool paused_ = false;
    bool raw_ = false;
    bool drawing_ = false; // range changes made by redraw() itself are not the user's
    double window_ = 30.0;
    double lastRefreshMs_ = 0.0;
    int decimatedPixels_ = 0; // the plot width the traces were last decimated for
};

} // namespace imutester::ui
