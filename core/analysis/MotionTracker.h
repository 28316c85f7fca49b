#pragma once

#include "analysis/Motion.h"

#include <cstddef>

namespace imutester::analysis {

// Motion in a recording that grows (a live session, issue 26), at a bounded cost per search.
// Each search looks at the newest rows only: the last spanS seconds, or back to a margin before
// where the previous search ended when more rows than that came since (so every row is
// searched, and the cost is that of spanS plus the new rows, however long the history). What
// lies more than marginS past the searched span's start is the search's; what lies before it
// is kept from the searches before, so a board that stopped moving keeps its past segments,
// and a segment that crosses that point is joined. The span is long (a minute) so that the still
// value and the noise each search takes from its own rows are those of a mostly still board:
// findMotion's gyro still value needs a tenth of its rows still.
class MotionTracker {
public:
    explicit MotionTracker(double spanS = 60.0, double marginS = 1.0) noexcept;

    // The rows the next search of a recording of `rows` rows at rateHz looks at.
    [[nodiscard]] RowSpan nextSpan(std::size_t rows, double rateHz) const noexcept;
    // Takes what findMotion(data, span) found in a recording of `rows` rows at rateHz (its
    // times from span.first); returns the whole recording's motion so far.
    const MotionReport& merge(const MotionReport& found, RowSpan span, std::size_t rows,
                              double rateHz);
    // The whole recording's motion so far (examined false before the first search).
    [[nodiscard]] const MotionReport& report() const noexcept { return report_; }
    // A new recording: nothing found.
    void clear() noexcept;

private:
    double spanS_;
    double marginS_;
    std::size_t searchedEnd_ = 0; // the rows the last search reached
    MotionReport report_;
};

} // namespace imutester::analysis
