#include "allan/Confidence.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace imutester::allan {
namespace {

// ---- Greenhall & Riley (2003), "Uncertainty of stability variances based on finite differences"

// sw(t), eq. (7): the generalised autocovariance of the phase for S_y ~ f^alpha.
double sw(double t, int alpha) {
    const double a = std::fabs(t);
    switch (alpha) {
    case 2:
        return -a;
    case 1:
        return t == 0.0 ? 0.0 : t * t * std::log(a);
    case 0:
        return a * a * a;
    case -1:
        return t == 0.0 ? 0.0 : std::pow(t, 4) * std::log(a);
    case -2:
        return std::pow(a, 5);
    case -3:
        return t == 0.0 ? 0.0 : std::pow(t, 6) * std::log(a);
    case -4:
        return std::pow(a, 7);
    case -5:
        return t == 0.0 ? 0.0 : std::pow(t, 8) * std::log(a);
    case -6:
        return std::pow(a, 9);
    default:
        throw std::invalid_argument("noise exponent outside -6..2");
    }
}

constexpr double kInfiniteFilter = std::numeric_limits<double>::infinity();

// sx(t), eq. (8): after the pre-averaging filter of width F (infinite: the limit F -> inf).
double sx(double t, double f, int alpha) {
    if (std::isinf(f)) {
        return sw(t, alpha + 2);
    }
    return f * f * (2.0 * sw(t, alpha) - sw(t - 1.0 / f, alpha) - sw(t + 1.0 / f, alpha));
}

double binomial(int n, int k) {
    double r = 1.0;
    for (int i = 1; i <= k; ++i) {
        r = r * (n - k + i) / i;
    }
    return r;
}

// sz(t), eq. (9): after the d-th difference, sum_k (-1)^k C(2d, d+k) sx(t + k).
double sz(double t, double f, int alpha, int d) {
    double s = 0.0;
    for (int k = -d; k <= d; ++k) {
        const double sign = (k % 2 == 0) ? 1.0 : -1.0;
        s += sign * binomial(2 * d, d + k) * sx(t + k, f, alpha);
    }
    return s;
}

// BasicSum, eq. (10).
double basicSum(double j, double mCount, double s, double f, int alpha, int d) {
    double sum = std::pow(sz(0.0, f, alpha, d), 2);
    sum += (1.0 - j / mCount) * std::pow(sz(j / s, f, alpha, d), 2);
    for (int k = 1; k < static_cast<int>(j); ++k) {
        sum += 2.0 * (1.0 - k / mCount) * std::pow(sz(k / s, f, alpha, d), 2);
    }
    return sum;
}

struct Pair {
    double a0;
    double a1;
};

// Table 1 (modified variances, F = 1): rows alpha = 2..-4, columns d = 1..3.
Pair table1(int alpha, int d) {
    static constexpr Pair t[7][3] = {
        {{2.0 / 3.0, 1.0 / 3.0}, {7.0 / 9.0, 1.0 / 2.0}, {22.0 / 25.0, 2.0 / 3.0}},
        {{0.840, 0.345}, {0.997, 0.616}, {1.141, 0.843}},
        {{1.079, 0.368}, {1.033, 0.607}, {1.184, 0.848}},
        {{0.0, 0.0}, {1.048, 0.534}, {1.180, 0.816}},
        {{0.0, 0.0}, {1.302, 0.535}, {1.175, 0.777}},
        {{0.0, 0.0}, {0.0, 0.0}, {1.194, 0.703}},
        {{0.0, 0.0}, {0.0, 0.0}, {1.489, 0.702}},
    };
    return t[2 - alpha][d - 1];
}

// Table 2 (unmodified variances, F = m, alpha <= 0, and the a0, a1 of alpha = 1).
Pair table2(int alpha, int d) {
    static constexpr Pair t[7][3] = {
        {{3.0 / 2.0, 1.0 / 2.0}, {35.0 / 18.0, 1.0}, {231.0 / 100.0, 3.0 / 2.0}},
        {{78.6, 25.2}, {790.0, 410.0}, {9950.0, 6520.0}},
        {{2.0 / 3.0, 1.0 / 6.0}, {2.0 / 3.0, 1.0 / 3.0}, {7.0 / 9.0, 1.0 / 2.0}},
        {{0.0, 0.0}, {0.852, 0.375}, {0.997, 0.617}},
        {{0.0, 0.0}, {1.079, 0.368}, {1.033, 0.607}},
        {{0.0, 0.0}, {0.0, 0.0}, {1.053, 0.553}},
        {{0.0, 0.0}, {0.0, 0.0}, {1.302, 0.535}},
    };
    return t[2 - alpha][d - 1];
}

// Table 3 (alpha = 1, unmodified): sz(0) ~ b0 + b1 ln m.
Pair table3(int d) {
    static constexpr Pair t[3] = {{6.0, 4.0}, {15.23, 12.0}, {47.8, 40.0}};
    return t[d - 1];
}

// The EDF algorithm of section 4 for one estimator: d differences, averaging factor m, filter
// factor F (1: modified, m: unmodified), stride S (1: non-overlapping, m: overlapping), N phase
// points.
double greenhallEdf(int alpha, int d, double m, bool modified, bool overlapping, double n) {
    const double f = modified ? 1.0 : m;
    const double s = overlapping ? m : 1.0;
    const double l = m / f + m * d; // filter length
    const double mCount = 1.0 + std::floor(s * (n - l) / m);
    const double j = std::min(mCount, (d + 1) * s);
    constexpr double kJmax = 100.0;
    const double r = mCount / s;
    if (mCount < 1.0) {
        throw std::invalid_argument("no terms for the EDF");
    }
    if (modified) { // case 1: all alpha
        if (j <= kJmax) {
            return std::pow(sz(0.0, 1.0, alpha, d), 2) * mCount /
                   basicSum(j, mCount, s, 1.0, alpha, d);
        }
        if (r > d + 1) {
            const Pair a = table1(alpha, d);
            return r / (a.a0 - a.a1 / r);
        }
        const double mPrime = kJmax / r;
        return std::pow(sz(0.0, 1.0, alpha, d), 2) * kJmax /
               basicSum(kJmax, kJmax, mPrime, 1.0, alpha, d);
    }
    if (alpha <= 0) { // case 2
        if (j <= kJmax) {
            const double fPrime = (m * (d + 1) <= kJmax) ? m : kInfiniteFilter;
            return std::pow(sz(0.0, fPrime, alpha, d), 2) * mCount /
                   basicSum(j, mCount, s, fPrime, alpha, d);
        }
        if (r > d + 1) {
            const Pair a = table2(alpha, d);
            return r / (a.a0 - a.a1 / r);
        }
        const double mPrime = kJmax / r;
        return std::pow(sz(0.0, kInfiniteFilter, alpha, d), 2) * kJmax /
               basicSum(kJmax, kJmax, mPrime, kInfiniteFilter, alpha, d);
    }
    if (alpha == 1) { // case 3
        if (j <= kJmax) {
            return std::pow(sz(0.0, m, 1, d), 2) * mCount / basicSum(j, mCount, s, m, 1, d);
        }
        const Pair b = table3(d);
        const double z0 = b.a0 + b.a1 * std::log(m);
        if (r > d + 1) {
            const Pair a = table2(1, d);
            return z0 * z0 * r / (a.a0 - a.a1 / r);
        }
        const double mPrime = kJmax / r;
        return z0 * z0 * kJmax / basicSum(kJmax, kJmax, mPrime, mPrime, 1, d);
    }
    // case 4: alpha = 2, unmodified
    const double k = std::ceil(r);
    if (k > d) {
        const double a0 = binomial(4 * d, 2 * d) / std::pow(binomial(2 * d, d), 2);
        const double a1 = d / 2.0;
        return mCount / (a0 - a1 / r);
    }
    // Too few terms for the asymptotic form: the exact sum (eq. 10) with F = m.
    return std::pow(sz(0.0, m, 2, d), 2) * mCount / basicSum(j, mCount, s, m, 2, d);
}

// ---- the chi-square distribution

// Regularised lower incomplete gamma function P(a, x); logGammaA = lgamma(a).
double regularizedGammaP(double a, double x, double logGammaA) {
    if (x <= 0.0) {
        return 0.0;
    }
    const double logPrefix = -x + a * std::log(x) - logGammaA;
    if (x < a + 1.0) {
        // Series: P = e^-x x^a / Gamma(a) * sum x^n / (a (a+1) ... (a+n)).
        double term = 1.0 / a;
        double sum = term;
        for (int n = 1; n < 100000; ++n) {
            term *= x / (a + n);
            sum += term;
            if (std::fabs(term) < std::fabs(sum) * 1e-17) {
                break;
            }
        }
        return sum * std::exp(logPrefix);
    }
    // Continued fraction for Q (modified Lentz), P = 1 - Q.
    constexpr double kTiny = 1e-300;
    double b = x + 1.0 - a;
    double c = 1.0 / kTiny;
    double d = 1.0 / b;
    double h = d;
    for (int i = 1; i < 100000; ++i) {
        const double an = -i * (i - a);
        b += 2.0;
        d = an * d + b;
        if (std::fabs(d) < kTiny) {
            d = kTiny;
        }
        c = b + an / c;
        if (std::fabs(c) < kTiny) {
            c = kTiny;
        }
        d = 1.0 / d;
        const double delta = d * c;
        h *= delta;
        if (std::fabs(delta - 1.0) < 1e-17) {
            break;
        }
    }
    return 1.0 - std::exp(logPrefix) * h;
}

// Standard normal quantile: Acklam's rational approximation, then one Halley step.
double normalQuantile(double p) {
    static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                   -2.759285104469687e+02, 1.383577518672690e+02,
                                   -3.066479806614716e+01, 2.506628277459239e+00};
    static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                   -1.556989798598866e+02, 6.680131188771972e+01,
                                   -1.328068155288572e+01};
    static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                   -2.400758277161838e+00, -2.549732539343734e+00,
                                   4.374664141464968e+00,  2.938163982698783e+00};
    static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                                   2.445134137142996e+00, 3.754408661907416e+00};
    constexpr double low = 0.02425;
    double z = 0.0;
    if (p < low) {
        const double q = std::sqrt(-2.0 * std::log(p));
        z = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
            ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
    } else if (p <= 1.0 - low) {
        const double q = p - 0.5;
        const double r = q * q;
        z = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
            (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
    } else {
        const double q = std::sqrt(-2.0 * std::log(1.0 - p));
        z = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
            ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
    }
    const double e = 0.5 * std::erfc(-z / std::sqrt(2.0)) - p;
    const double u = e * std::sqrt(2.0 * M_PI) * std::exp(z * z / 2.0);
    return z - u / (1.0 + z * u / 2.0);
}

} // namespace

double equivalentDegreesOfFreedom(Statistic statistic, int alpha, std::int64_t m,
                                  std::size_t phasePoints) {
    const double n = static_cast<double>(phasePoints);
    const double mm = static_cast<double>(m);
    switch (statistic) {
    case Statistic::Totdev: {
        // SP 1065 Table 11: edf = b (T / tau) - c with T = (N - 1) tau0 the record length.
        // PM noise is outside TOTDEV's table; white FM's coefficients stand in for it.
        Pair bc{1.50, 0.0};
        if (alpha == -1) {
            bc = {1.17, 0.22};
        } else if (alpha <= -2) {
            bc = {0.93, 0.36};
        }
        return bc.a0 * ((n - 1.0) / mm) - bc.a1;
    }
    case Statistic::Adev:
        return greenhallEdf(std::max(alpha, -2), 2, mm, false, false, n);
    case Statistic::Oadev:
        return greenhallEdf(std::max(alpha, -2), 2, mm, false, true, n);
    case Statistic::Mdev:
    case Statistic::Tdev:
        return greenhallEdf(std::max(alpha, -2), 2, mm, true, true, n);
    case Statistic::Hdev:
        return greenhallEdf(std::max(alpha, -4), 3, mm, false, false, n);
    case Statistic::Ohdev:
        return greenhallEdf(std::max(alpha, -4), 3, mm, false, true, n);
    }
    return 1.0;
}

double chiSquareQuantile(double probability, double nu) {
    if (!(probability > 0.0 && probability < 1.0) || !(nu > 0.0)) {
        throw std::invalid_argument("chi-square quantile needs 0 < p < 1 and nu > 0");
    }
    const double a = nu / 2.0;
    // Wilson-Hilferty start, then safeguarded Newton on P(nu/2, x/2) = p.
    const double z = normalQuantile(probability);
    const double h = 2.0 / (9.0 * nu);
    double x = nu * std::pow(std::max(1.0 - h + z * std::sqrt(h), 1e-3), 3);
    double lo = 0.0;
    double hi = std::numeric_limits<double>::infinity();
    const double logGammaA = std::lgamma(a); // the same value each step: computed once
    const double ln2 = std::log(2.0);
    for (int i = 0; i < 200; ++i) {
        const double f = regularizedGammaP(a, x / 2.0, logGammaA) - probability;
        if (f < 0.0) {
            lo = x;
        } else {
            hi = x;
        }
        const double logPdf = (a - 1.0) * std::log(x / 2.0) - x / 2.0 - logGammaA - ln2;
        double next = x - f / std::exp(logPdf);
        if (!(next > lo && next < hi)) {
            next = std::isinf(hi) ? 2.0 * x + 1.0 : 0.5 * (lo + hi);
        }
        if (std::fabs(next - x) <= 1e-15 * x) {
            return next;
        }
        x = next;
    }
    return x;
}

ConfidenceInterval deviationInterval(double deviation, double edf, double confidence) {
    if (!(confidence > 0.0 && confidence < 1.0)) {
        throw std::invalid_argument("confidence must lie between 0 and 1");
    }
    const double tail = (1.0 - confidence) / 2.0;
    const double chiLow = chiSquareQuantile(tail, edf);
    const double chiHigh = chiSquareQuantile(1.0 - tail, edf);
    const double variance = deviation * deviation;
    return {std::sqrt(edf * variance / chiHigh), std::sqrt(edf * variance / chiLow)};
}

} // namespace imutester::allan
