#pragma once

#include "noise/NoiseCoefficients.h"
#include "random/RandomSource.h"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace imutester::noise {

// How the simulator approximates the terms that have no finite-state exact form.
struct SimulatorOptions {
    // Bias instability is flicker (1/f) rate noise, built as a sum of first-order Gauss-Markov
    // processes with corner frequencies two octaves apart from the Nyquist frequency (half
    // the sample rate) down to flickerLowestHz (Keshner 1982; see docs/noise-terms.md). The Allan
    // variance is flat at (2 ln 2 / pi) B^2 for 4/rate << tau << 1/(2 pi flickerLowestHz); below
    // the lowest corner the bias is a stationary Gauss-Markov process. 0: chosen by
    // simulateImuNoise from the length, else 1e-6 Hz (a period of 11.6 days).
    double flickerLowestHz = 0.0;
    // Constant bias added to every sample (u).
    double bias = 0.0;
};

// Rate-sensor noise with given IEEE Std 952 coefficients, one sample at a time: what the
// simulated board and `imutester-cli simulate imu` read. Each term draws from its own random
// stream derived from the seed, so the sequence depends only on the seed, the rate, the options
// and the coefficients, on every platform. Not thread-safe: one simulator per channel.
class ImuNoiseSimulator {
public:
    // rateHz > 0 and finite, non-negative finite coefficients; std::invalid_argument otherwise.
    ImuNoiseSimulator(const NoiseCoefficients& coefficients, double rateHz, std::uint64_t seed,
                      const SimulatorOptions& options = {});

    // The next rate sample, in the coefficients' unit u.
    [[nodiscard]] double next() noexcept;
    // Fills out with the next samples, in order.
    void fill(std::span<double> out) noexcept;

    [[nodiscard]] std::uint64_t samplesProduced() const noexcept { return index_; }
    [[nodiscard]] double rateHz() const noexcept { return rateHz_; }
    [[nodiscard]] const NoiseCoefficients& coefficients() const noexcept { return c_; }

private:
    struct MarkovPole {
        double decay = 0.0; // a = exp(-2 pi f_c dt)
        double drive = 0.0; // sigma_p sqrt(1 - a^2)
        double state = 0.0;
        double cornerHz = 0.0;
    };

    NoiseCoefficients c_;
    double rateHz_ = 1.0;
    double dt_ = 1.0;
    SimulatorOptions options_;
    random::RandomSource white_;
    random::RandomSource flicker_;
    random::RandomSource walk_;
    random::RandomSource quantisation_;
    std::vector<MarkovPole> poles_;
    double walkState_ = 0.0;
    double previousAngleError_ = 0.0;
    std::uint64_t index_ = 0;
};

// samples rate samples of the given noise: the bulk form.
[[nodiscard]] std::vector<double> simulateImuNoise(const NoiseCoefficients& coefficients,
                                                   double rateHz, std::size_t samples,
                                                   std::uint64_t seed,
                                                   SimulatorOptions options = {});

} // namespace imutester::noise
