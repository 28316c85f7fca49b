#pragma once

#include "allan/LargePageAllocator.h"
#include "allan/Statistic.h"

#include <cstddef>
#include <span>
#include <utility>
#include <vector>

namespace imutester::allan {

// Phase data prepared for the estimators, built once and shared by every statistic and factor.
//
// Rate samples y_i are integrated as x_{k+1} = x_k + (y_k - c), in units of one sample period
// (the true phase is tau0 * x). The offset c (the mean, rounded to an integer when every sample
// is an integer) only adds a linear phase term, which every difference estimator here cancels,
// and keeps x small: 1e8 magnetometer samples at 0.45 G with 1 mG noise lose no digits, and
// integer counts integrate exactly. Phase samples are kept as given, less the first value.
class PhaseSeries {
public:
    // threads: 0 uses two cores for long series, 1 keeps one; the result is the same.
    [[nodiscard]] static PhaseSeries fromRate(std::span<const double> rate, double tau0,
                                              unsigned threads = 0);
    // The same, built in `storage` (its contents are overwritten): a caller that analyses
    // column after column hands back what release() gave it, so the kernel does not zero fresh
    // pages for every column (on a virtual machine, a third of opening a big file once).
    [[nodiscard]] static PhaseSeries fromRate(std::span<const double> rate, double tau0,
                                              unsigned threads, LargeVector&& storage);
    // The same from rate samples given as the series' own storage: the phase is integrated in
    // place (reserve samples.size() + 1 so that it needs no new pages), with the same result.
    // A column read for the analysis then costs one buffer instead of two.
    [[nodiscard]] static PhaseSeries fromRateInPlace(LargeVector&& samples, double tau0,
                                                     unsigned threads = 0);
    // The phase buffer, for reuse; the series is empty afterwards.
    [[nodiscard]] LargeVector release() && noexcept { return std::move(x_); }
    [[nodiscard]] static PhaseSeries fromPhase(std::span<const double> phase, double tau0);

    [[nodiscard]] std::span<const double> x() const noexcept { return x_; }
    [[nodiscard]] std::size_t size() const noexcept { return x_.size(); } // phase points N
    [[nodiscard]] double tau0() const noexcept { return tau0_; }
    [[nodiscard]] DataKind kind() const noexcept { return kind_; }
    // Number of input samples (N - 1 for rate input, N for phase input).
    [[nodiscard]] std::size_t inputSamples() const noexcept {
        return kind_ == DataKind::Rate ? x_.size() - 1 : x_.size();
    }
    // Factor that turns a sum of phase differences at averaging factor m into rate units:
    // true phase / tau = x * scale(m).
    [[nodiscard]] double perTau(std::int64_t m) const noexcept {
        return kind_ == DataKind::Rate ? 1.0 / static_cast<double>(m)
                                       : 1.0 / (static_cast<double>(m) * tau0_);
    }
    // The offset removed from rate samples (0 for phase input).
    [[nodiscard]] double rateOffset() const noexcept { return offset_; }

private:
    // Fills x_ (already sized rate.size() + 1) from rate, which may be x_'s own first samples.
    void integrate(std::span<const double> rate, unsigned threads, bool inPlace);

    LargeVector x_;
    double tau0_ = 1.0;
    double offset_ = 0.0;
    DataKind kind_ = DataKind::Rate;
};

} // namespace imutester::allan
