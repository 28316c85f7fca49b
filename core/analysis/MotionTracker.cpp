#include "analysis/MotionTracker.h"

#include <algorithm>
#include <cmath>

namespace imutester::analysis {

MotionTracker::MotionTracker(double spanS, double marginS) noexcept
    : spanS_(spanS)
    , marginS_(marginS) {}

void MotionTracker::clear() noexcept {
    searchedEnd_ = 0;
    report_ = MotionReport{};
}

RowSpan MotionTracker::nextSpan(std::size_t rows, double rateHz) const noexcept {
    if (!(rateHz > 0.0)) {
        return {0, rows};
    }
    const auto span = static_cast<std::size_t>(std::ceil(spanS_ * rateHz));
    // Two margins before the last search's end: the part of it this search takes over (one
    // margin) begins where the last search saw a full smoothing window on both sides.
    const auto overlap = static_cast<std::size_t>(std::ceil(2.0 * marginS_ * rateHz));
    const std::size_t trailing = rows > span ? rows - span : 0;
    const std::size_t resume = searchedEnd_ > overlap ? searchedEnd_ - overlap : 0;
    return {std::min({trailing, resume, rows}), rows};
}

const MotionReport& MotionTracker::merge(const MotionReport& found, RowSpan span, std::size_t rows,
                                         double rateHz) {
    const double offset = static_cast<double>(span.first) / rateHz;
    // From cut on, the new search decides; before it, the earlier ones did.
    const double cut = span.first == 0 ? 0.0 : offset + marginS_;
    std::vector<TimeSegment> moving;
    for (const TimeSegment& s : report_.moving) {
        if (s.startS < cut) {
            moving.push_back({s.startS, std::min(s.endS, cut)});
        }
    }
    for (const TimeSegment& f : found.moving) {
        const TimeSegment s{std::max(f.startS + offset, cut), f.endS + offset};
        if (s.endS <= s.startS) {
            continue;
        }
        // A segment that crosses the cut is one segment, not two.
        if (!moving.empty() && moving.back().endS >= s.startS - 1e-9) {
            moving.back().endS = std::max(moving.back().endS, s.endS);
        } else {
            moving.push_back(s);
        }
    }
    searchedEnd_ = std::max(searchedEnd_, span.end);
    report_.examined = report_.examined || found.examined;
    if (!found.sensors.empty()) {
        report_.sensors = found.sensors;
    }
    report_.durationS = static_cast<double>(rows) / rateHz;
    report_.moving = std::move(moving);
    report_.longestStill = longestStillSegment(report_.moving, report_.durationS);
    return report_;
}

} // namespace imutester::analysis
