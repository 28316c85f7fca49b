#include "noise/ImuNoiseSimulator.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace imutester::noise {
namespace {

// SplitMix64 (Steele, Lea & Flood 2014): decorrelates the per-term seeds derived from one seed.
std::uint64_t splitMix(std::uint64_t x) noexcept {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

std::uint64_t streamSeed(std::uint64_t seed, std::uint64_t stream) noexcept {
    return splitMix(splitMix(seed) ^ (stream * 0xd1b54a32d192ed03ULL));
}

// Corners two octaves apart: the sum of Lorentzians is 1/f within 0.33 % (docs/noise-terms.md).
constexpr double kCornerRatio = 4.0;
constexpr double kDefaultLowestHz = 1e-6;

} // namespace

ImuNoiseSimulator::ImuNoiseSimulator(const NoiseCoefficients& coefficients, double rateHz,
                                     std::uint64_t seed, const SimulatorOptions& options)
    : c_(coefficients)
    , rateHz_(rateHz)
    , dt_(1.0 / rateHz)
    , options_(options)
    , white_(streamSeed(seed, 1))
    , flicker_(streamSeed(seed, 2))
    , walk_(streamSeed(seed, 3))
    , quantisation_(streamSeed(seed, 4)) {
    if (!(rateHz > 0.0) || !std::isfinite(rateHz)) {
        throw std::invalid_argument("ImuNoiseSimulator: the rate must be positive and finite");
    }
    for (NoiseTerm term : kNoiseTerms) {
        if (!(c_[term] >= 0.0) || !std::isfinite(c_[term])) {
            throw std::invalid_argument("ImuNoiseSimulator: coefficients must be finite and >= 0");
        }
    }
    if (!std::isfinite(options_.bias)) {
        throw std::invalid_argument("ImuNoiseSimulator: the bias must be finite");
    }
    double lowest = options_.flickerLowestHz > 0.0 ? options_.flickerLowestHz : kDefaultLowestHz;
    if (!std::isfinite(lowest)) {
        throw std::invalid_argument("ImuNoiseSimulator: flickerLowestHz must be finite");
    }
    options_.flickerLowestHz = lowest;
    if (c_.B > 0.0) {
        // S_y(f) = h / f one-sided with h = B^2 / pi gives the floor (2 ln 2 / pi) B^2 (SP 1065
        // Table 5: flicker FM sigma^2 = 2 ln 2 h_-1; IEEE 952 eq. C.7 writes the same spectrum
        // two-sided). A Lorentzian of variance v per ln(r) of corner frequency sums to v / (ln r
        // f).
        const double h = c_.B * c_.B / std::numbers::pi;
        const double variance = h * std::log(kCornerRatio);
        // Anchored at the Nyquist frequency, down to the first corner at or below the lowest.
        std::vector<double> corners;
        for (double f = rateHz / 2.0; corners.empty() || corners.back() > lowest;
             f /= kCornerRatio) {
            corners.push_back(f);
        }
        for (auto it = corners.rbegin(); it != corners.rend(); ++it) {
            const double f = *it;
            MarkovPole p;
            p.cornerHz = f;
            p.decay = std::exp(-2.0 * std::numbers::pi * f * dt_);
            p.drive = std::sqrt(variance * (1.0 - p.decay * p.decay));
            // Started in the stationary distribution: no warm-up transient.
            p.state = std::sqrt(variance) * flicker_.normal();
            poles_.push_back(p);
        }
    }
    if (c_.Q > 0.0) {
        previousAngleError_ = std::sqrt(3.0) * c_.Q * (2.0 * quantisation_.uniform() - 1.0);
    }
}

double ImuNoiseSimulator::next() noexcept {
    double y = options_.bias;
    if (c_.N > 0.0) {
        // White rate noise of density N: per-sample sigma N sqrt(rate), so sigma^2(tau) = N^2/tau.
        y += c_.N / std::sqrt(dt_) * white_.normal();
    }
    if (!poles_.empty()) {
        double sum = 0.0;
        for (MarkovPole& p : poles_) {
            sum += p.state;
            p.state = p.decay * p.state + p.drive * flicker_.normal();
        }
        y += sum;
    }
    if (c_.K > 0.0) {
        // Random walk of the rate, K^2 per second, output as its mean over the sample period as
        // a sensor integrates it: the mean of Brownian motion between its two end points is their
        // average plus a bridge term of variance K^2 dt / 12. Point samples would add a spurious
        // white term K^2 dt^2 / (6 tau); the mean gives sigma^2 = K^2 tau / 3 exactly.
        const double start = walkState_;
        walkState_ += c_.K * std::sqrt(dt_) * walk_.normal();
        y += 0.5 * (start + walkState_) + c_.K * std::sqrt(dt_ / 12.0) * walk_.normal();
    }
    if (c_.Q > 0.0) {
        // Angle quantisation: an independent error of standard deviation Q (uniform over a step
        // of sqrt(12) Q) on the integrated angle, so the rate sees its first difference / dt and
        // sigma^2 = 3 Q^2 / tau^2 (IEEE 952 eq. C.2).
        const double error = std::sqrt(3.0) * c_.Q * (2.0 * quantisation_.uniform() - 1.0);
        y += (error - previousAngleError_) / dt_;
        previousAngleError_ = error;
    }
    if (c_.R > 0.0) {
        // The ramp's mean over the sample period.
        y += c_.R * (static_cast<double>(index_) + 0.5) * dt_;
    }
    ++index_;
    return y;
}

void ImuNoiseSimulator::fill(std::span<double> out) noexcept {
    for (double& v : out) {
        v = next();
    }
}

std::vector<double> simulateImuNoise(const NoiseCoefficients& coefficients, double rateHz,
                                     std::size_t samples, std::uint64_t seed,
                                     SimulatorOptions options) {
    if (options.flickerLowestHz <= 0.0 && rateHz > 0.0) {
        // Two decades below 1 / duration keeps the flicker floor flat out to the longest tau.
        const double duration = static_cast<double>(samples) / rateHz;
        options.flickerLowestHz = std::min(kDefaultLowestHz, 0.01 / std::max(duration, 1.0));
    }
    ImuNoiseSimulator simulator(coefficients, rateHz, seed, options);
    std::vector<double> out(samples);
    simulator.fill(out);
    return out;
}

} // namespace imutester::noise
