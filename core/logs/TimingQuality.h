#pragma once

#include "logs/LogTable.h"

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace imutester::logs {

// A stretch between two samples longer than 1.5 nominal intervals.
struct TimingGap {
    std::size_t row = 0; // the sample after the gap (in time order)
    double atS = 0.0;
    double durationS = 0.0;
    double missing = 0.0; // samples that would fit in it at the nominal rate
};

// How equidistant a series of timestamps is: what the Allan analysis assumes.
struct TimingQuality {
    std::size_t samples = 0;
    double medianIntervalS = 0.0; // nominal interval: the median of the positive intervals
    double rateHz = 0.0;          // 1 / median interval
    double meanIntervalS = 0.0;   // span / (samples - 1)
    double jitterRmsS = 0.0;      // RMS of (interval - median) over intervals that are no gap
    double jitterMaxS = 0.0;      // largest |interval - median| among them
    std::size_t outOfOrder = 0;   // intervals < 0 in the file's order
    std::size_t duplicates = 0;   // intervals == 0 (in time order)
    std::size_t gaps = 0;         // intervals > 1.5 median
    double longestGapS = 0.0;
    double missingSamples = 0.0;
    std::size_t bursts = 0;         // intervals in (0, 0.5 median)
    std::vector<TimingGap> gapList; // the first 100
    // Intervals per bin of interval / median, bins centred on 0, 0.1, ..., 3.0 (0.1 wide); the
    // last bin also holds every longer interval.
    std::vector<double> histogramCentres;
    std::vector<std::size_t> histogram;
    std::vector<std::string> actions; // what the app does about each problem, one line each
    // What the jitter does to an Allan plot: the largest relative change of the first three
    // overlapping Allan deviations (m = 1, 2, 4) of a reference white rate noise when it is
    // integrated over the timestamps' own intervals instead of tau0 each (gaps left out).
    double jitterAllanChange = 0.0;

    // The jitter changes the first Allan points by 1 % or more (jitterAllanChange).
    [[nodiscard]] bool jitterMatters() const noexcept;
    // No out-of-order, duplicate or gap, and no jitter that matters.
    [[nodiscard]] bool equidistant() const noexcept;
};

// The nominal sample interval of timestamps timesS (seconds, any order): the median of the
// positive intervals in time order, to the nanosecond; 0 when there is none. The one estimator
// of a log's rate: the topic picker, the analysis's tau0 and the status bar (issue 23: they
// said 199.657 and 204.583 Hz of one topic).
[[nodiscard]] double nominalIntervalS(std::span<const double> timesS);

// TimingQuality::jitterAllanChange of the intervals of sorted timestamps with nominal interval
// tau0 (the first 2^17 intervals; a gap's interval counts as tau0).
[[nodiscard]] double jitterAllanChange(std::span<const double> sortedS, double tau0);

// Measures the timestamps timesS (seconds, in the file's order). Log dropouts (LogTable::gaps)
// are added to the gap count by analyseTable.
[[nodiscard]] TimingQuality analyseTiming(std::span<const double> timesS);

// Timing of a log table, counting its log-reported gaps too.
[[nodiscard]] TimingQuality analyseTable(const LogTable& table);

// What the Allan analysis needs and the app does, never silently (TimingQuality::actions says it):
// rows sorted by time (stable), rows with a timestamp equal to the previous one dropped (the
// first kept). Gaps stay; repairTiming's result lists them for marking. Returns the quality
// measured before the repair.
TimingQuality repairTiming(LogTable& table);

} // namespace imutester::logs
