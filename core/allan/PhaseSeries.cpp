#include "allan/PhaseSeries.h"

#include "io/InputError.h"

#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

namespace imutester::allan {
namespace {

void checkTau0(double tau0) {
    if (!(tau0 > 0.0) || !std::isfinite(tau0)) {
        throw io::InputError("the sample period must be a positive finite number of seconds");
    }
}

// Runs first() here and second() on a helper thread when `two`, else both here in turn.
template <class A, class B> void inTwo(bool two, const A& first, const B& second) {
    if (!two) {
        first();
        second();
        return;
    }
    std::thread helper(second);
    first();
    helper.join();
}

constexpr std::size_t kMeanBlock = 4096;

// Sum of v[start, end) with four running sums, and whether all of them are integers.
double blockSum(std::span<const double> v, std::size_t start, std::size_t end, bool& integers) {
    double s[4] = {0.0, 0.0, 0.0, 0.0};
    std::size_t i = start;
    for (; i + 4 <= end; i += 4) {
        s[0] += v[i];
        s[1] += v[i + 1];
        s[2] += v[i + 2];
        s[3] += v[i + 3];
    }
    for (; i < end; ++i) {
        s[0] += v[i];
    }
    if (integers) {
        for (std::size_t k = start; k < end; ++k) {
            if (!(std::fabs(v[k]) < 4.0e15) || v[k] != std::trunc(v[k])) {
                integers = false;
                break;
            }
        }
    }
    return (s[0] + s[1]) + (s[2] + s[3]);
}

// Mean by blocks of 4096 with four running sums each: the error stays near one rounding of the
// result for any length, and the loop still pipelines. The block sums are added in order, so
// the halves may run side by side.
double blockMean(std::span<const double> v, bool& allIntegers, bool two) {
    const std::size_t blocks = (v.size() + kMeanBlock - 1) / kMeanBlock;
    std::vector<double> sums(blocks);
    bool integers[2] = {true, true};
    const auto run = [&](std::size_t first, std::size_t last, bool& ints) {
        for (std::size_t b = first; b < last; ++b) {
            sums[b] = blockSum(v, b * kMeanBlock, std::min(v.size(), (b + 1) * kMeanBlock), ints);
        }
    };
    inTwo(
        two, [&] { run(0, blocks / 2, integers[0]); },
        [&] { run(blocks / 2, blocks, integers[1]); });
    double total = 0.0;
    for (const double s : sums) {
        total += s;
    }
    allIntegers = integers[0] && integers[1];
    return total / static_cast<double>(v.size());
}

} // namespace

PhaseSeries PhaseSeries::fromRate(std::span<const double> rate, double tau0, unsigned threads) {
    checkTau0(tau0);
    PhaseSeries series;
    series.kind_ = DataKind::Rate;
    series.tau0_ = tau0;
    series.x_.resize(rate.size() + 1);
    if (rate.empty()) {
        return series;
    }
    // Two cores halve the time of a long series (and its first-touch page faults); every sum
    // below has a fixed order, so the result does not depend on it.
    const bool two = threads != 1 && rate.size() >= (std::size_t(1) << 20) &&
                     std::thread::hardware_concurrency() > 1;
    bool integers = false;
    double offset = blockMean(rate, integers, two);
    if (integers) {
        // Integer counts less an integer offset sum exactly (well below 2^53).
        offset = std::round(offset);
    }
    series.offset_ = offset;
    // The running sum is one chain of dependent adds; four quarters integrated side by side
    // hide the adds' latency. Each quarter starts from the sum of the ones before it, which is
    // exact for integer counts and within a few roundings of the serial sum otherwise. The split
    // depends on the length only, so results are reproducible.
    double* x = series.x_.data();
    const std::size_t n = rate.size();
    const std::size_t quarter = n / 4;
    double sums[3] = {0.0, 0.0, 0.0}; // of quarters 0..2
    const auto quarterSum = [&](std::size_t q) {
        double s0 = 0.0, s1 = 0.0;
        const std::size_t begin = q * quarter;
        std::size_t i = begin;
        for (; i + 2 <= begin + quarter; i += 2) {
            s0 += rate[i] - offset;
            s1 += rate[i + 1] - offset;
        }
        for (; i < begin + quarter; ++i) {
            s0 += rate[i] - offset;
        }
        sums[q] = s0 + s1;
    };
    inTwo(
        two, [&] { quarterSum(0); }, [&] {
            quarterSum(1);
            quarterSum(2);
        });
    double start[4] = {0.0, 0.0, 0.0, 0.0};
    for (std::size_t q = 1; q < 4; ++q) {
        start[q] = start[q - 1] + sums[q - 1];
    }
    x[0] = 0.0;
    // Quarters 0 and 1 on one core, 2 and 3 (with the remainder) on the other.
    const auto integrate = [&](std::size_t q) {
        double a = start[q], b = start[q + 1];
        const double* ra = rate.data() + q * quarter;
        const double* rb = rate.data() + (q + 1) * quarter;
        double* xa = x + q * quarter + 1;
        double* xb = x + (q + 1) * quarter + 1;
        for (std::size_t i = 0; i < quarter; ++i) {
            a += ra[i] - offset;
            xa[i] = a;
            b += rb[i] - offset;
            xb[i] = b;
        }
        if (q == 2) {
            for (std::size_t i = 4 * quarter; i < n; ++i) {
                b += rate[i] - offset;
                x[i + 1] = b;
            }
        }
    };
    inTwo(
        two, [&] { integrate(0); }, [&] { integrate(2); });
    return series;
}

PhaseSeries PhaseSeries::fromPhase(std::span<const double> phase, double tau0) {
    checkTau0(tau0);
    PhaseSeries series;
    series.kind_ = DataKind::Phase;
    series.tau0_ = tau0;
    series.x_.resize(phase.size());
    if (phase.empty()) {
        return series;
    }
    const double first = phase[0];
    for (std::size_t i = 0; i < phase.size(); ++i) {
        series.x_[i] = phase[i] - first;
    }
    return series;
}

} // namespace imutester::allan
