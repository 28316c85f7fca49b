#pragma once

#include "analysis/DataSet.h"

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace imutester::analysis {

// A stretch of a recording, in seconds from its first row (row / rate, as --from and --to).
struct TimeSegment {
    double startS = 0.0;
    double endS = 0.0;
    [[nodiscard]] double seconds() const noexcept { return endS - startS; }
};

// How motion is told from noise (issue 26). The defaults suit handling on a bench, a flight
// and a bump: a centred window of windowS (no delay: an end found moves by at most half of it),
// a threshold in units of the still scatter the data's own noise explains, with hysteresis.
struct MotionOptions {
    double blockS = 0.01;      // samples are reduced to block means of this length first
    double windowS = 0.2;      // the centred smoothing window
    double enterScore = 100.0; // a window whose score (chi-square-like) exceeds this moves...
    double leaveScore = 25.0;  // ...and the segment goes on while it exceeds this
    double minMoveS = 0.05;    // shorter movements are dropped
    double mergeStillS = 0.2;  // still gaps shorter than this join their neighbours
};

// What findMotion found: the moving segments, and the longest still one between them.
struct MotionReport {
    // False when the source has neither an accelerometer nor a gyroscope (nothing looked at).
    bool examined = false;
    std::string sensors;    // what was looked at: "accelerometer and gyroscope", ...
    double durationS = 0.0; // rows / rate
    std::vector<TimeSegment> moving;
    TimeSegment longestStill; // the whole recording when nothing moves

    [[nodiscard]] bool moves() const noexcept { return !moving.empty(); }
    [[nodiscard]] double movingSeconds() const noexcept;
    // One line: "the sensor moves in 3 segments (12.4 % of 3600.0 s: 2.0-6.1 s, ...); the
    // longest still segment is 6.1-3600.0 s". Empty when nothing moves.
    [[nodiscard]] std::string summary(std::size_t listed = 4) const;
};

// The longest stretch of [0, durationS) between the moving segments (sorted, disjoint).
[[nodiscard]] TimeSegment longestStillSegment(const std::vector<TimeSegment>& moving,
                                              double durationS);

// The samples of one sensor's axes (one to three) at rateHz, in any unit.
struct MotionSensor {
    std::vector<std::span<const double>> axes;
};

// Finds where a sensor moves, from its own noise: the accelerometer's magnitude against its
// still value (the median) and its vector's change over a window (gravity turning with the
// board), the gyroscope's rate against its still value (per axis; the scatter the first
// differences' MAD and the still stretches' drift explain). Either may be empty.
[[nodiscard]] MotionReport findMotion(const MotionSensor& accel, const MotionSensor& gyro,
                                      double rateHz, const MotionOptions& options = {});
// The same for a data set's accelerometer and gyroscope channels (in memory or in a store;
// read in pieces, reduced to block means: a big file costs no copy).
[[nodiscard]] MotionReport findMotion(const DataSet& data, const MotionOptions& options = {});

// Rows [first, end) of a recording of `rows` rows.
struct RowSpan {
    std::size_t first = 0;
    std::size_t end = 0;
};
// The same over rows [span.first, span.end) of the data set only, as if they were the whole
// recording: the report's times are seconds from row span.first, its still values and noise
// those of the span (a live session's newest rows, ui/LiveMotion; clamped to data.rows).
[[nodiscard]] MotionReport findMotion(const DataSet& data, RowSpan span,
                                      const MotionOptions& options = {});

// Rows [first, end) of a recording of `rows` rows at rateHz between fromS and toS seconds; a
// negative toS means the end. Throws io::InputError naming fromOption / toOption for from >= to,
// a time outside the recording, or fewer than minRows rows.
[[nodiscard]] RowSpan rowsBetween(double fromS, double toS, double rateHz, std::size_t rows,
                                  const std::string& fromOption = "--from",
                                  const std::string& toOption = "--to", std::size_t minRows = 16);
// The rows of a time segment (rounded to the nearest rows, within the recording).
[[nodiscard]] RowSpan rowsOf(const TimeSegment& segment, double rateHz, std::size_t rows) noexcept;

} // namespace imutester::analysis
