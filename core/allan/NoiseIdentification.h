#pragma once

#include "allan/PhaseSeries.h"
#include "allan/Statistic.h"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <mutex>
#include <optional>
#include <span>
#include <utility>
#include <vector>

namespace imutester::allan {

// Identifies the dominant power-law noise exponent alpha (S_y ~ f^alpha: 2 white PM, 1 flicker
// PM, 0 white FM, -1 flicker FM, -2 random-walk FM, down to -4 for the Hadamard family) at each
// averaging factor of a run, as Stable32 reports it in its "Alpha" column:
//  1. lag-1 autocorrelation (Riley & Greenhall 2004) of the phase decimated by m, when that
//     series has at least 30 points: difference until delta = r1 / (1 + r1) < 0.25 (at most
//     dmax = 2 times, 3 for the Hadamard family); alpha = round(-2 delta) - 2 d + 2;
//  2. beyond half the run's carry limit (2 m >= limit), the previous factor's alpha;
//  3. otherwise the B1 ratio (standard variance of the m-averages over the non-overlapping Allan
//     variance) against Barnes' B1(N, mu), boundaries at geometric means, and the R(n) ratio
//     MVAR / AVAR to tell white from flicker PM.
// Reproduces every Alpha of Stable32's PHASE.DAT tables (tests/allan/tst_stable32.cpp); the
// derivation is in docs/statistics.md. Factors must be presented in ascending order.
class NoiseIdentifier {
public:
    // carryLimit: Stable32 uses its largest averaging factor (N-1)/k of the statistic for runs
    // over every factor, and the run's last factor for octave runs. 0 selects (N-1)/k.
    NoiseIdentifier(const PhaseSeries& series, Statistic statistic, double carryLimit = 0.0);

    // Optional: computes the results of these factors ahead (the lag-1 ones, and the B1 ones
    // that are not carried) on the caller's threads: plan() lists the work, then any number of
    // threads call work() at once (each returns when nothing is left to start), and identify()
    // may be called once all of them have returned. identify() gives the same answers either
    // way (computeDeviation runs work() on its sweep's threads).
    void plan(std::span<const std::int64_t> factors);
    void work();
    // Series points the planned work reads (to decide whether threads are worth it).
    [[nodiscard]] std::size_t plannedWork() const noexcept { return plannedWork_; }

    [[nodiscard]] int identify(std::int64_t m);

private:
    [[nodiscard]] bool usesAutocorrelation(std::int64_t m) const noexcept;
    [[nodiscard]] int dmax() const noexcept;

    const PhaseSeries& series_;
    Statistic statistic_;
    double carryLimit_;
    std::optional<int> previous_;
    // Planned factors, ascending, and their alphas once work() has run.
    std::vector<std::int64_t> planned_;
    std::vector<int> plannedAlpha_;
    std::size_t plannedWork_ = 0;
    std::atomic<std::size_t> next_{0};
    std::mutex failureMutex_;
    std::exception_ptr failure_; // the first error of work(), thrown by identify()
};

// Stable32's largest averaging factor, (N-1)/k: k = 5 for ADEV/HDEV, 4 for the overlapping
// statistics, 2 for TOTDEV.
[[nodiscard]] double stable32FactorLimit(Statistic statistic, std::size_t phasePoints) noexcept;

} // namespace imutester::allan
