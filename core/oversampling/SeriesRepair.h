#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace imutester::oversampling {

// A series with its stale readings removed.
struct DedupResult {
    // Index in the input of each kept sample: the first sample of each run.
    std::vector<std::size_t> kept;
    // The repaired channels, one value per run, in input order.
    std::vector<std::vector<double>> channels;
    double meanRunLength = 1.0; // input samples / runs
    double samplePeriod = 1.0;  // tau0 * meanRunLength: the tau0 to analyse the result with
    // Refreshes that were merged with their predecessor because every channel repeated by
    // chance, expected from the joint chance model: runs * c / (1 - c). Dedup is a sound repair
    // only while this is a small share of the runs.
    double expectedMergedRefreshes = 0.0;
};

// The repair of the seed paper: each run of identical consecutive readings becomes one reading.
// For a sensor the runs are those of the joint events (a run ends where any channel changes),
// so the axes stay aligned. Requirements as computeRepeatStatistics (std::invalid_argument),
// and tau0 > 0.
[[nodiscard]] DedupResult dedup(std::span<const std::span<const double>> channels, double tau0);

// The same repair by the board's fresh flags (1 a new reading, 0 a repeat; docs/protocol.md)
// instead of equality of values: a new reading that happens to equal the last is kept, and
// nothing is merged by chance. std::invalid_argument for a flag that is not 0 or 1 (naming the
// sample), sizes that differ, no fresh sample, or tau0 <= 0.
[[nodiscard]] DedupResult dedupByFlags(std::span<const std::span<const double>> channels,
                                       std::span<const double> fresh, double tau0);

} // namespace imutester::oversampling
