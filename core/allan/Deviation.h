#pragma once

#include "allan/AveragingGrid.h"
#include "allan/PhaseSeries.h"
#include "allan/Statistic.h"

#include <cstdint>
#include <span>
#include <vector>

namespace imutester::allan {

// One point of a stability plot, as Stable32 reports it.
struct DeviationPoint {
    double tau = 0.0;     // m * tau0, seconds
    std::int64_t m = 0;   // averaging factor
    std::int64_t n = 0;   // number of terms in the estimate ("#" in Stable32)
    double dev = 0.0;     // the deviation, in the input's rate units
    double devLow = 0.0;  // confidence interval, lower bound
    double devHigh = 0.0; // confidence interval, upper bound
    double edf = 0.0;     // equivalent degrees of freedom behind the interval
    int alpha = 0;        // identified power-law noise exponent of S_y(f) ~ f^alpha
};

struct DeviationResult {
    Statistic statistic = Statistic::Oadev;
    DataKind data = DataKind::Rate;
    double tau0 = 1.0;
    std::size_t samples = 0; // input samples
    double confidence = 0.683;
    std::vector<DeviationPoint> points;
};

struct DeviationOptions {
    Statistic statistic = Statistic::Oadev;
    // Two-sided probability of the interval (0.683 as Stable32); 0 skips intervals and noise
    // identification, which the live views do not need on every refresh.
    double confidence = 0.683;
    // Worker threads; 0 uses every core. Results do not depend on this number.
    unsigned threads = 0;
    // Where noise identification starts carrying the previous factor's alpha forward (see
    // NoiseIdentifier); 0: Stable32's largest factor (N-1)/k. The grid overload sets it to the
    // last factor for octave grids, as Stable32 does.
    double noiseCarryLimit = 0.0;
};

// The deviation of series at each averaging factor. Every factor must lie within
// largestValidFactor(options.statistic, series.size()) (std::invalid_argument otherwise).
[[nodiscard]] DeviationResult computeDeviation(const PhaseSeries& series,
                                               std::span<const std::int64_t> factors,
                                               const DeviationOptions& options = {});

// The same from raw samples and a grid: what `imutester-cli adev` and its benchmark call.
// Throws io::InputError when the data are too short for the grid or tau0 is not positive.
[[nodiscard]] DeviationResult computeDeviation(std::span<const double> samples, DataKind kind,
                                               double tau0, const AveragingGrid& grid,
                                               const DeviationOptions& options = {},
                                               GridRange range = GridRange::Stable32);

// The bare variance sums, without intervals: sigma^2 at each factor (DeviationPoint.dev squared)
// and the number of terms. Used by live views and by the model fits.
struct VariancePoint {
    std::int64_t m = 0;
    std::int64_t n = 0;
    double variance = 0.0;
};
// computeDeviation that also hands back the variances behind its points (for a noise fit from
// the same sweep, when the statistic is OADEV).
[[nodiscard]] DeviationResult computeDeviation(const PhaseSeries& series,
                                               std::span<const std::int64_t> factors,
                                               const DeviationOptions& options,
                                               std::vector<VariancePoint>& variances);

[[nodiscard]] std::vector<VariancePoint> computeVariances(const PhaseSeries& series,
                                                          Statistic statistic,
                                                          std::span<const std::int64_t> factors,
                                                          unsigned threads = 0);

} // namespace imutester::allan
