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

    // No out-of-order, duplicate or gap, and RMS jitter under 1 % of the interval.
    [[nodiscard]] bool equidistant() const noexcept;
};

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
