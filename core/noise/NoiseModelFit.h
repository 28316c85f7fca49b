#pragma once

#include "allan/Deviation.h"
#include "allan/PhaseSeries.h"
#include "noise/NoiseCoefficients.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace imutester::noise {

// What the fit uses and how strictly it calls a term resolved.
struct NoiseFitOptions {
    // Fit range in seconds; 0: from tau0, and up to the Stable32 limit (N - 1) / 4.
    double tauMin = 0.0;
    double tauMax = 0.0;
    // Terms the model may use; a disabled term is reported as 0, not resolved.
    std::array<bool, 5> enabled = {true, true, true, true, true};
    // A term is resolved when its variance coefficient is at least this many standard errors
    // above zero (2: an absent term is called present in about 2.3 % of data sets).
    double resolvedSigmas = 2.0;
    int maxIterations = 12;
};

// One term's estimate, in the coefficients' unit (NoiseCoefficients).
struct TermEstimate {
    NoiseTerm term = NoiseTerm::N;
    double value = 0.0;      // sqrt of the fitted variance coefficient; 0 when at the bound
    double sigma = 0.0;      // 68 % standard uncertainty of value (see docs/noise-terms.md)
    double upperLimit = 0.0; // sqrt(c + 2 sigma_c): the 97.7 % upper bound, for unresolved terms
    bool resolved = false;
    double coefficient = 0.0;      // c: the fitted multiplier of the term's basis (value^2)
    double coefficientSigma = 0.0; // standard uncertainty of c
};

// One point of the curve the fit saw.
struct FitPoint {
    std::int64_t m = 0;
    double tau = 0.0;
    double variance = 0.0; // measured overlapping Allan variance
    double model = 0.0;    // fitted model at tau
    double sigma = 0.0;    // standard uncertainty of variance under the fitted model
    double edf = 0.0;      // its equivalent degrees of freedom, 2 model^2 / sigma^2
};

// The IEEE Std 952 fit of an overlapping Allan variance curve.
struct NoiseModelFit {
    std::array<TermEstimate, 5> terms{}; // in NoiseTerm order
    NoiseCoefficients coefficients;      // the fitted values, resolved or not
    std::vector<FitPoint> points;
    double tau0 = 1.0;
    std::size_t samples = 0;
    double tauMin = 0.0;
    double tauMax = 0.0;
    double chiSquare = 0.0; // generalized (correlated) chi-square of the final fit
    int degreesOfFreedom = 0;
    double uncertaintyScale = 1.0; // sqrt(chi^2 / dof) when above 1, else 1 (Birge ratio)
    int iterations = 0;

    [[nodiscard]] const TermEstimate& operator[](NoiseTerm term) const noexcept {
        return terms[termIndex(term)];
    }
};

// Fits sigma^2(tau) = 3Q^2/tau^2 + N^2/tau + (2 ln2/pi) B^2 + K^2 tau/3 + R^2 tau^2/2 to the
// overlapping Allan variance of rate samples at octave-spaced tau, by generalized least squares
// with non-negative coefficients: the weight matrix is the inverse of the covariance of the OAVAR
// points under the current model (AllanCovariance), iterated to convergence. Deterministic.
// Throws io::InputError for constant data, fewer than 16 samples, non-finite samples, a bad
// tau0 or a tau range with no more octave points than enabled terms.
[[nodiscard]] NoiseModelFit fitNoiseModel(std::span<const double> rate, double tau0,
                                          const NoiseFitOptions& options = {});
// The checks of the rate overload alone (its io::InputError when they fail), for callers that
// build the phase series themselves and fit from it or from its variances.
void checkFitInput(std::span<const double> rate, double tau0);
[[nodiscard]] NoiseModelFit fitNoiseModel(const allan::PhaseSeries& series,
                                          const NoiseFitOptions& options = {});
// The same fit from overlapping Allan variances already computed (a live session's running
// sums) over `samples` rate samples: the points at octave factors within Stable32's limit and
// the options' tau range are used, the others ignored, so given the batch engine's variances it
// returns the batch fit.
[[nodiscard]] NoiseModelFit fitNoiseModel(std::span<const allan::VariancePoint> oadev,
                                          std::size_t samples, double tau0,
                                          const NoiseFitOptions& options = {});

} // namespace imutester::noise
