#pragma once

#include "TimeShading.h"
#include "analysis/DataSet.h"

#include "analysis/Motion.h"

#include <QFutureWatcher>
#include <QObject>
#include <QPointer>
#include <QString>

#include <memory>
#include <optional>
#include <vector>

class QCPItemRect;
class QMouseEvent;

namespace imutester::ui {

class AllanView;
class Banner;
class TimeSeriesBuffer;
class TimeSeriesView;

// What is analysed, and where the sensor moves (issue 26 item 0). A range of rows dragged on
// the time series with Shift held (shaded, its ends in the range banner with a Whole Recording
// button) is the rows the Allan view, its fit and its verdicts use; it is kept per file in
// QSettings and restored when the file is opened again. The moving segments
// (analysis::findMotion, on a worker) are shaded in another colour, and the motion banner says
// how much of the recording moves and offers its longest still segment.
class RangeSelection : public QObject {
    Q_OBJECT
public:
    RangeSelection(TimeSeriesView& series, const TimeSeriesBuffer& buffer, AllanView& allan,
                   QWidget* bannerParent);
    ~RangeSelection() override;

    // The banners, for the window's layout.
    [[nodiscard]] Banner* motionBanner() const noexcept { return motionBanner_; }
    [[nodiscard]] Banner* rangeBanner() const noexcept { return rangeBanner_; }

    // A file's data set is on screen (after the time series took its buffer): restores its
    // range and looks for motion in the background.
    void showDataSet(std::shared_ptr<const analysis::DataSet> data);
    // A live session replaced the file: no range, no motion shown.
    void clear();

    // Analyses [fromS, toS) seconds of the time axis (the rows between); saved for the file.
    void setRange(double fromS, double toS);
    // The whole recording again.
    void resetRange();
    // The range in seconds, nullopt for the whole recording.
    [[nodiscard]] std::optional<std::pair<double, double>> range() const noexcept { return range_; }
    // What the motion search found (nullopt while it runs or for no data).
    [[nodiscard]] const std::optional<analysis::MotionReport>& motion() const noexcept {
        return motion_;
    }
    // Selects the longest still segment (the banner's button).
    void analyseLongestStill();

signals:
    // The motion search ended (its banner shown or not).
    void motionFound();

protected:
    bool eventFilter(QObject* watched, QEvent* event) override;

private:
    void motionDone();
    void draw();
    void showRangeBanner();
    [[nodiscard]] double timeAt(double seconds) const; // row time of a segment's seconds
    [[nodiscard]] QString settingsKey() const;

    TimeSeriesView& series_;
    const TimeSeriesBuffer& buffer_;
    AllanView& allan_;
    Banner* motionBanner_ = nullptr;
    Banner* rangeBanner_ = nullptr;
    std::shared_ptr<const analysis::DataSet> data_;
    std::optional<std::pair<double, double>> range_;     // shown (follows a drag)
    std::optional<std::pair<double, double>> committed_; // analysed
    std::optional<analysis::MotionReport> motion_;
    QFutureWatcher<analysis::MotionReport> watcher_;
    std::uint64_t generation_ = 0; // of the data shown
    std::uint64_t searching_ = 0;  // of the data the running search looks at
    TimeShading shades_;
    std::optional<double> dragStart_;
};

} // namespace imutester::ui
