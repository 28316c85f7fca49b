#include "allan/NoiseIdentification.h"

#include "allan/Deviation.h"
#include "allan/Lanes.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <numbers>
#include <vector>

namespace imutester::allan {
namespace {

// Fewest decimated points for which the lag-1 autocorrelation is used (SP 1065 section 5.6:
// "at least 30 analysis data points").
constexpr std::size_t kMinimumAcfPoints = 30;

// Eight running sums per quantity: one 8-wide vector (AVX-512) or two 4-wide ones (AVX2,
// baseline), the same sums in every build (Lanes.h).
constexpr std::size_t kSums = 8;

template <class V>
[[gnu::always_inline]] inline double lanesTotal(const V (&v)[kSums / lanes::kWidth<V>]) noexcept {
    constexpr std::size_t w = lanes::kWidth<V>;
    double l[kSums];
    for (std::size_t k = 0; k < kSums; ++k) {
        l[k] = v[k / w][k % w];
    }
    return ((l[0] + l[4]) + (l[1] + l[5])) + ((l[2] + l[6]) + (l[3] + l[7]));
}

// Lag-1 autocorrelations (Riley & Greenhall 2004, eq. 2) of the phase decimated by m,
// z_k = x[k m], and of its differences up to order dmax, all in one streaming pass without a
// copy of the series: the decimated values and their differences are formed chunk by chunk in a
// small buffer and summed eight lanes at a time. Each level's values are taken about its first one
// (the autocorrelation does not depend on a shift; differences of shifted values need no new
// shift), which keeps the one-pass mean correction free of cancellation. The chunking is fixed,
// so the result does not depend on threads.
template <class V>
[[gnu::always_inline]] inline void lag1Kernel(const double* x, std::size_t size, std::size_t m,
                                              int dmax, double* r1) noexcept {
    constexpr std::size_t w = lanes::kWidth<V>;
    constexpr std::size_t vectors = kSums / w;
    constexpr std::size_t kChunk = 2048;
    constexpr std::size_t kLevels = 4;
    const auto levels = static_cast<std::size_t>(dmax) + 1;
    const std::size_t points = (size + m - 1) / m;
    double v[kLevels][kChunk + kLevels];
    double shift[kLevels] = {};
    double first[kLevels] = {};
    double last[kLevels] = {};
    double crossings[kLevels] = {};
    double tailSum[kLevels] = {}, tailSquares[kLevels] = {}, tailProducts[kLevels] = {};
    V sum[kLevels][vectors] = {}, squares[kLevels][vectors] = {}, products[kLevels][vectors] = {};
    for (std::size_t start = 0; start < points; start += kChunk) {
        // Level d has points - d values; this chunk holds those from start on.
        const std::size_t available = std::min(kChunk + levels - 1, points - start);
        if (start == 0) {
            shift[0] = x[0];
        }
        if (m == 1) {
            // Contiguous: a vectorised copy instead of a strided one.
            const double* src = x + start;
            for (std::size_t j = 0; j < available; ++j) {
                v[0][j] = src[j] - shift[0];
            }
        } else {
            const double* src = x + start * m;
            for (std::size_t j = 0; j < available; ++j) {
                v[0][j] = src[j * m] - shift[0];
            }
        }
        for (std::size_t d = 1; d < levels; ++d) {
            for (std::size_t j = 0; j + d < available; ++j) {
                v[d][j] = v[d - 1][j + 1] - v[d - 1][j];
            }
            if (start == 0) {
                shift[d] = v[d][0];
            }
            for (std::size_t j = 0; j + d < available; ++j) {
                v[d][j] -= shift[d];
            }
        }
        for (std::size_t d = 0; d < levels; ++d) {
            if (start + d >= points) {
                continue;
            }
            const std::size_t n = std::min(kChunk, points - d - start);
            const double* u = v[d];
            if (start == 0) {
                first[d] = u[0];
            } else {
                crossings[d] += last[d] * u[0];
            }
            std::size_t j = 0;
            for (; j + kSums + 1 <= n; j += kSums) {
                for (std::size_t h = 0; h < vectors; ++h) {
                    V a, b;
                    lanes::load(a, u + j + h * w);
                    lanes::load(b, u + j + h * w + 1);
                    sum[d][h] += a;
                    squares[d][h] += a * a;
                    products[d][h] += a * b;
                }
            }
            for (; j < n; ++j) {
                tailSum[d] += u[j];
                tailSquares[d] += u[j] * u[j];
                if (j + 1 < n) {
                    tailProducts[d] += u[j] * u[j + 1];
                }
            }
            last[d] = u[n - 1];
        }
    }
    for (std::size_t d = 0; d < levels; ++d) {
        const double total = lanesTotal<V>(sum[d]) + tailSum[d];
        const double totalSquares = lanesTotal<V>(squares[d]) + tailSquares[d];
        const double totalProducts = lanesTotal<V>(products[d]) + tailProducts[d] + crossings[d];
        const double k = static_cast<double>(points - d);
        const double mean = total / k;
        const double num =
            totalProducts - mean * (2.0 * total - first[d] - last[d]) + (k - 1.0) * mean * mean;
        const double den = totalSquares - k * mean * mean;
        r1[d] = den > 0.0 ? num / den : 0.0;
    }
}

[[gnu::target("avx512f")]] void lag1Autocorrelations512(const double* x, std::size_t size,
                                                        std::size_t m, int dmax, double* r1) {
    lag1Kernel<lanes::Vec8>(x, size, m, dmax, r1);
}

[[gnu::target_clones("avx2", "default")]] void
lag1Autocorrelations256(const double* x, std::size_t size, std::size_t m, int dmax, double* r1) {
    lag1Kernel<lanes::Vec4>(x, size, m, dmax, r1);
}

void lag1Autocorrelations(const double* x, std::size_t size, std::size_t m, int dmax, double* r1) {
    if (lanes::hasAvx512()) {
        lag1Autocorrelations512(x, size, m, dmax, r1);
    } else {
        lag1Autocorrelations256(x, size, m, dmax, r1);
    }
}

// The lag-1 method: difference until delta = r1 / (1 + r1) < 0.25 or dmax differences are
// taken; alpha = round(-2 delta) - 2d + 2 (phase data).
int acfNoise(std::span<const double> x, std::size_t m, int dmax) {
    double r1[4] = {};
    lag1Autocorrelations(x.data(), x.size(), m, dmax, r1);
    for (int d = 0;; ++d) {
        const double delta = r1[d] / (1.0 + r1[d]);
        if (delta < 0.25 || d >= dmax) {
            return static_cast<int>(std::lround(-2.0 * delta)) - 2 * d + 2;
        }
    }
}

// Expected B1 ratio (standard variance over Allan variance) for n points and
// sigma^2(tau) ~ tau^mu (Barnes 1969; SP 1065 section 5.6).
double b1Theory(double n, int mu) {
    switch (mu) {
    case 2:
        return n * (n + 1.0) / 6.0;
    case 1:
        return n / 2.0;
    case 0:
        return n * std::log(n) / (2.0 * (n - 1.0) * std::numbers::ln2);
    case -1:
        return 1.0;
    default:
        return (n * n - 1.0) / (1.5 * n * (n - 1.0)); // mu = -2
    }
}

// Expected R(n) = MVAR / AVAR for white (alpha 2) and flicker (alpha 1) PM, f_h = 1 / (2 tau0).
double rnTheory(double m, int alpha) {
    if (alpha == 2) {
        return 1.0 / m;
    }
    const double pi2 = std::numbers::pi * std::numbers::pi;
    const double avar = (1.038 + 3.0 * std::log(std::numbers::pi * m)) / (4.0 * pi2);
    const double mvar = 3.0 * std::log(256.0 / 27.0) / (8.0 * pi2);
    return mvar / avar;
}

// Non-overlapping Allan variance of x at m in x's own units (tau0 cancels in the ratios).
double rawNonOverlappingAvar(std::span<const double> x, std::size_t m) {
    const std::size_t terms = (x.size() - 1) / m - 1;
    double s = 0.0;
    for (std::size_t j = 0; j < terms; ++j) {
        const double d = x[(j + 2) * m] - 2.0 * x[(j + 1) * m] + x[j * m];
        s += d * d;
    }
    return s / (2.0 * static_cast<double>(terms) * static_cast<double>(m) * static_cast<double>(m));
}

int b1Noise(const PhaseSeries& series, Statistic statistic, std::size_t m) {
    const std::span<const double> x = series.x();
    const std::size_t averages = (x.size() - 1) / m;
    if (averages < 3) {
        return 0;
    }
    double mean = 0.0;
    for (std::size_t k = 0; k < averages; ++k) {
        mean += (x[(k + 1) * m] - x[k * m]) / static_cast<double>(m);
    }
    mean /= static_cast<double>(averages);
    double var = 0.0;
    for (std::size_t k = 0; k < averages; ++k) {
        const double c = (x[(k + 1) * m] - x[k * m]) / static_cast<double>(m) - mean;
        var += c * c;
    }
    var /= static_cast<double>(averages - 1);
    const double avar = rawNonOverlappingAvar(x, m);
    if (!(avar > 0.0)) {
        return 0;
    }
    const double ratio = var / avar;
    // The N of the theory is the estimate's number of analysis points: the non-overlapping
    // Allan count for ADEV and HDEV, the statistic's own count for the others.
    const auto nPhase = static_cast<std::int64_t>(x.size());
    const auto mm = static_cast<std::int64_t>(m);
    std::int64_t points = 0;
    switch (statistic) {
    case Statistic::Adev:
    case Statistic::Hdev:
        points = (nPhase - 1) / mm - 1;
        break;
    case Statistic::Oadev:
        points = nPhase - 2 * mm;
        break;
    case Statistic::Mdev:
    case Statistic::Tdev:
        points = nPhase - 3 * mm + 1;
        break;
    case Statistic::Ohdev:
        points = nPhase - 3 * mm;
        break;
    case Statistic::Totdev:
        points = nPhase - 2;
        break;
    }
    const double n = static_cast<double>(std::max<std::int64_t>(points, 2));
    int mu = -2;
    for (int candidate = -2; candidate < 2; ++candidate) {
        if (ratio > std::sqrt(b1Theory(n, candidate) * b1Theory(n, candidate + 1))) {
            mu = candidate + 1;
        }
    }
    if (mu > -2) {
        return -mu - 1;
    }
    if (3 * m >= x.size()) {
        return 1;
    }
    const std::int64_t factor[] = {mm};
    const double mvar = computeVariances(series, Statistic::Mdev, factor, 1).front().variance;
    const double perTau = series.perTau(mm);
    const double rn = mvar / (perTau * perTau) / avar;
    const double md = static_cast<double>(m);
    return rn > std::sqrt(rnTheory(md, 2) * rnTheory(md, 1)) ? 1 : 2;
}

} // namespace

double stable32FactorLimit(Statistic statistic, std::size_t phasePoints) noexcept {
    double k = 4.0;
    if (statistic == Statistic::Adev || statistic == Statistic::Hdev) {
        k = 5.0;
    } else if (statistic == Statistic::Totdev) {
        k = 2.0;
    }
    return (static_cast<double>(phasePoints) - 1.0) / k;
}

NoiseIdentifier::NoiseIdentifier(const PhaseSeries& series, Statistic statistic, double carryLimit)
    : series_(series)
    , statistic_(statistic)
    , carryLimit_(carryLimit > 0.0 ? carryLimit : stable32FactorLimit(statistic, series.size())) {}

bool NoiseIdentifier::usesAutocorrelation(std::int64_t m) const noexcept {
    const auto mm = static_cast<std::size_t>(m);
    return (series_.size() + mm - 1) / mm >= kMinimumAcfPoints;
}

int NoiseIdentifier::dmax() const noexcept {
    return statistic_ == Statistic::Hdev || statistic_ == Statistic::Ohdev ? 3 : 2;
}

void NoiseIdentifier::plan(std::span<const std::int64_t> factors) {
    planned_.clear();
    plannedWork_ = 0;
    bool first = !previous_.has_value();
    for (const std::int64_t m : factors) {
        // The factors identify() carries need no work; the first one is never carried.
        const bool carried = !first && 2.0 * static_cast<double>(m) >= carryLimit_;
        first = false;
        if (usesAutocorrelation(m)) {
            plannedWork_ += series_.size() / static_cast<std::size_t>(m);
        } else if (!carried) {
            plannedWork_ += 2 * series_.size() / static_cast<std::size_t>(m) + series_.size();
        } else {
            continue;
        }
        planned_.push_back(m);
    }
    plannedAlpha_.assign(planned_.size(), 0);
    next_.store(0, std::memory_order_relaxed);
}

void NoiseIdentifier::work() {
    // Factors are taken as threads come free, in ascending order (the dearest first), so a thread
    // that the machine preempts does not hold the others up.
    // Runs on the sweep's threads: an error (out of memory) is kept for identify() to throw on
    // the caller's thread, never left to escape a worker.
    for (std::size_t i = next_.fetch_add(1, std::memory_order_relaxed); i < planned_.size();
         i = next_.fetch_add(1, std::memory_order_relaxed)) {
        const std::int64_t m = planned_[i];
        try {
            plannedAlpha_[i] = usesAutocorrelation(m)
                                   ? acfNoise(series_.x(), static_cast<std::size_t>(m), dmax())
                                   : b1Noise(series_, statistic_, static_cast<std::size_t>(m));
        } catch (...) {
            const std::lock_guard lock(failureMutex_);
            if (!failure_) {
                failure_ = std::current_exception();
            }
        }
    }
}

int NoiseIdentifier::identify(std::int64_t m) {
    if (failure_) {
        std::rethrow_exception(failure_);
    }
    const std::span<const double> x = series_.x();
    const auto mm = static_cast<std::size_t>(m);
    const bool hadamard = statistic_ == Statistic::Hdev || statistic_ == Statistic::Ohdev;
    const int lowest = hadamard ? -4 : -2;
    int alpha = 0;
    const auto known = std::lower_bound(planned_.begin(), planned_.end(), m);
    const bool planned = known != planned_.end() && *known == m;
    if (usesAutocorrelation(m)) {
        alpha = planned ? plannedAlpha_[known - planned_.begin()] : acfNoise(x, mm, dmax());
    } else if (previous_ && 2.0 * static_cast<double>(m) >= carryLimit_) {
        alpha = *previous_;
    } else {
        alpha =
            planned ? plannedAlpha_[known - planned_.begin()] : b1Noise(series_, statistic_, mm);
    }
    alpha = std::clamp(alpha, lowest, 2);
    previous_ = alpha;
    return alpha;
}

} // namespace imutester::allan
