#pragma once

#include "oversampling/OversamplingAnalysis.h"

#include <cstdint>
#include <span>

namespace imutester::oversampling {

// The board's own account of a sensor's repeats: its fresh flags (the chip's data-ready bit read
// with each sample, docs/protocol.md), beside the statistical verdict of analyseOversampling.
struct BoardRepeats {
    std::uint64_t flagged = 0; // samples with a flag (1 or 0; -1 means none was sent)
    std::uint64_t fresh = 0;   // flagged 1: a new reading
    std::uint64_t repeats = 0; // flagged 0: the chip had nothing new
    double refreshRatio = 0.0; // flagged / fresh: polls per refresh; 0 when nothing is fresh
    bool oversampled = false;  // refreshRatio at least the options' minimumRatio
    // Whether the statistics agree: the same verdict, and (where it was determined) a refresh
    // ratio within three standard errors, or 5 %, of the board's.
    bool agrees = false;
};

// Counts the flags (1, 0, or -1 for none) and compares them with the statistical analysis of
// the same samples. std::invalid_argument for a value that is none of the three.
[[nodiscard]] BoardRepeats compareBoardFlags(std::span<const double> flags,
                                             const OversamplingAnalysis& statistical,
                                             const OversamplingOptions& options = {});

} // namespace imutester::oversampling
