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
    return fromRate(rate, tau0, threads, LargeVector());
}

PhaseSeries PhaseSeries::fromRate(std::span<const double> rate, double tau0, unsigned threads,
                                  LargeVector&& storage) {
    checkTau0(tau0);
    PhaseSeries series;
    series.kind_ = DataKind::Rate;
    series.tau0_ = tau0;
    series.x_ = std::move(storage);
    series.x_.resize(rate.size() + 1); // within its capacity: no new pages
    series.integrate(rate, threads, false);
    return series;
}

PhaseSeries PhaseSeries::fromRateInPlace(LargeVector&& samples, double tau0, unsigned threads) {
    checkTau0(tau0);
    PhaseSeries series;
    series.kind_ = DataKind::Rate;
    series.tau0_ = tau0;
    const std::size_t n = samples.size();
    series.x_ = std::move(samples);
    series.x_.resize(n + 1); // within its capacity when the caller reserved n + 1
    series.integrate(std::span<const double>(series.x_.data(), n), threads, true);
    return series;
}

namespace {

// Two chains of the running sum done in place, side by side: the buffer holds rate samples and
// receives the phase one index further on, x[p + 1] = x[p] + y[p] - c, so each step reads the
// next sample before it writes over it. A chain covers rate indices [at, end) and starts from
// acc and its first sample cur, read before any chain wrote (the chain before it ends by writing
// the phase at its first index). The state lives in locals: through a struct in memory, every
// store to the buffer (a double*) would force it to be reloaded.
void integratePair(double* x, std::size_t atA, std::size_t endA, double accA, double curA,
                   std::size_t atB, std::size_t endB, double accB, double curB,
                   double offset) noexcept {
    // Both chains have a next sample within them for the first `common` steps.
    const std::size_t common = std::min(endA - atA, endB - atB);
    for (std::size_t k = 0; k + 1 < common; ++k) {
        accA += curA - offset;
        curA = x[atA + 1];
        x[++atA] = accA;
        accB += curB - offset;
        curB = x[atB + 1];
        x[++atB] = accB;
    }
    const auto finish = [x, offset](std::size_t at, std::size_t end, double acc, double cur) {
        for (; at < end; ++at) {
            acc += cur - offset;
            if (at + 1 < end) {
                cur = x[at + 1];
            }
            x[at + 1] = acc;
        }
    };
    finish(atA, endA, accA, curA);
    finish(atB, endB, accB, curB);
}

} // namespace

void PhaseSeries::integrate(std::span<const double> rate, unsigned threads, bool inPlace) {
    if (rate.empty()) {
        x_[0] = 0.0;
        return;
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
    offset_ = offset;
    // The running sum is one chain of dependent adds; four quarters integrated side by side
    // hide the adds' latency. Each quarter starts from the sum of the ones before it, which is
    // exact for integer counts and within a few roundings of the serial sum otherwise. The split
    // depends on the length only, so results are reproducible.
    double* x = x_.data();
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
        two, [&] { quarterSum(0); },
        [&] {
            quarterSum(1);
            quarterSum(2);
        });
    double start[4] = {0.0, 0.0, 0.0, 0.0};
    for (std::size_t q = 1; q < 4; ++q) {
        start[q] = start[q - 1] + sums[q - 1];
    }
    if (inPlace) {
        // Quarter q is the chain over [q Q, (q + 1) Q), the last one running to n; their first
        // samples are read before any is written.
        double heads[4];
        for (std::size_t q = 0; q < 4; ++q) {
            heads[q] = x[q * quarter];
        }
        x[0] = 0.0;
        const auto integrate = [&](std::size_t q) {
            integratePair(x, q * quarter, (q + 1) * quarter, start[q], heads[q], (q + 1) * quarter,
                          q + 1 == 3 ? n : (q + 2) * quarter, start[q + 1], heads[q + 1], offset);
        };
        inTwo(
            two, [&] { integrate(0); }, [&] { integrate(2); });
        return;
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
