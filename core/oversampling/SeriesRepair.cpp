#include "oversampling/SeriesRepair.h"

#include <string>

#include "oversampling/ChanceRepeatModel.h"
#include "oversampling/RepeatStatistics.h"

#include <cmath>
#include <stdexcept>

namespace imutester::oversampling {

DedupResult dedup(std::span<const std::span<const double>> channels, double tau0) {
    if (!(tau0 > 0.0) || !std::isfinite(tau0)) {
        throw std::invalid_argument("dedup: the sample period must be positive");
    }
    const RepeatStatistics repeats = computeRepeatStatistics(channels);
    DedupResult out;
    out.kept = repeats.freshSamples;
    out.channels.resize(channels.size());
    for (std::size_t k = 0; k < channels.size(); ++k) {
        out.channels[k].reserve(out.kept.size());
        for (const std::size_t i : out.kept) {
            out.channels[k].push_back(channels[k][i]);
        }
    }
    out.meanRunLength = repeats.jointRuns.meanRunLength;
    out.samplePeriod = tau0 * out.meanRunLength;
    const ChanceRepeatEstimate chance =
        estimateChanceRepeats(channels, comparisonLag(repeats.jointRuns, repeats.samples));
    if (chance.fraction < 1.0) {
        out.expectedMergedRefreshes =
            static_cast<double>(out.kept.size()) * chance.fraction / (1.0 - chance.fraction);
    }
    return out;
}

DedupResult dedupByFlags(std::span<const std::span<const double>> channels,
                         std::span<const double> fresh, double tau0) {
    if (!(tau0 > 0.0) || !std::isfinite(tau0)) {
        throw std::invalid_argument("dedup: the sample period must be positive");
    }
    DedupResult out;
    for (std::size_t i = 0; i < fresh.size(); ++i) {
        if (fresh[i] != 0.0 && fresh[i] != 1.0) {
            throw std::invalid_argument("sample " + std::to_string(i + 1) +
                                        " has no fresh flag (0 or 1): dedup by values instead");
        }
        if (fresh[i] == 1.0) {
            out.kept.push_back(i);
        }
    }
    if (out.kept.empty()) {
        throw std::invalid_argument("the board flagged no sample as a new reading");
    }
    out.channels.resize(channels.size());
    for (std::size_t k = 0; k < channels.size(); ++k) {
        if (channels[k].size() != fresh.size()) {
            throw std::invalid_argument("dedup: the flags and channel " + std::to_string(k + 1) +
                                        " differ in length");
        }
        out.channels[k].reserve(out.kept.size());
        for (const std::size_t i : out.kept) {
            out.channels[k].push_back(channels[k][i]);
        }
    }
    out.meanRunLength = static_cast<double>(fresh.size()) / static_cast<double>(out.kept.size());
    out.samplePeriod = tau0 * out.meanRunLength;
    return out;
}

} // namespace imutester::oversampling
