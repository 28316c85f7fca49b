#include "noise/NoiseModelFit.h"

#include "allan/AveragingGrid.h"
#include "allan/Deviation.h"
#include "io/InputError.h"
#include "io/JsonWriter.h"
#include "noise/AllanCovariance.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace imutester::noise {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// Relative floor added to the covariance diagonal (1e-4 of each variance, as a standard error) so
// that a model without noise at some tau (a ramp alone) still gives a positive-definite matrix.
constexpr double kCovarianceFloor = 1e-8;

struct Whitened {
    MatrixXd a; // L^-1 Phi, columns: the enabled terms
    VectorXd b; // L^-1 y
};

// Exact non-negative least squares for at most five unknowns: the NNLS optimum is the
// unconstrained optimum on its own support, so the best feasible solution over all supports is
// it (Lawson & Hanson 1974, ch. 23, characterise the same point by the KKT conditions). Columns
// are scaled to unit norm first: the basis spans 1/tau^2 to tau^2, twelve decades and more.
VectorXd nonNegativeLeastSquares(const MatrixXd& a, const VectorXd& b) {
    const Index k = a.cols();
    VectorXd scale(k);
    for (Index j = 0; j < k; ++j) {
        const double norm = a.col(j).norm();
        scale[j] = norm > 0.0 ? norm : 1.0;
    }
    VectorXd best = VectorXd::Zero(k);
    double bestResidual = b.squaredNorm();
    for (unsigned mask = 1; mask < (1U << k); ++mask) {
        std::vector<Index> cols;
        for (Index j = 0; j < k; ++j) {
            if ((mask >> j) & 1U) {
                cols.push_back(j);
            }
        }
        const Index s = static_cast<Index>(cols.size());
        if (s > a.rows()) {
            continue;
        }
        MatrixXd sub(a.rows(), s);
        for (Index j = 0; j < s; ++j) {
            sub.col(j) =
                a.col(cols[static_cast<std::size_t>(j)]) / scale[cols[static_cast<std::size_t>(j)]];
        }
        const Eigen::ColPivHouseholderQR<MatrixXd> qr(sub);
        if (qr.rank() < s) {
            continue;
        }
        const VectorXd x = qr.solve(b);
        if ((x.array() <= 0.0).any()) {
            continue;
        }
        const double residual = (b - sub * x).squaredNorm();
        if (residual < bestResidual) {
            bestResidual = residual;
            best.setZero();
            for (Index j = 0; j < s; ++j) {
                best[cols[static_cast<std::size_t>(j)]] =
                    x[j] / scale[cols[static_cast<std::size_t>(j)]];
            }
        }
    }
    return best;
}

Whitened whiten(const MatrixXd& covariance, const MatrixXd& basis, const VectorXd& y) {
    MatrixXd v = covariance;
    v.diagonal().array() += kCovarianceFloor * y.array().square();
    Eigen::LLT<MatrixXd> llt(v);
    double jitter = 1e-6;
    while (llt.info() != Eigen::Success && jitter < 1.0) {
        // Rounding in the lag sums can leave a nearly singular matrix non-positive; more of the
        // diagonal floor restores it at the cost of weights slightly closer to independent ones.
        v.diagonal().array() += jitter * covariance.diagonal().array().abs();
        llt.compute(v);
        jitter *= 10.0;
    }
    if (llt.info() != Eigen::Success) {
        // Last resort, never seen on simulated data: independent points with the model variances.
        v = MatrixXd(covariance.diagonal().cwiseAbs().asDiagonal());
        v.diagonal().array() += kCovarianceFloor * y.array().square();
        llt.compute(v);
    }
    Whitened w;
    w.a = llt.matrixL().solve(basis);
    w.b = llt.matrixL().solve(y);
    return w;
}

NoiseCoefficients toCoefficients(const VectorXd& c, const std::vector<NoiseTerm>& terms) {
    NoiseCoefficients out;
    for (std::size_t j = 0; j < terms.size(); ++j) {
        out[terms[j]] = std::sqrt(std::max(0.0, c[static_cast<Index>(j)]));
    }
    return out;
}

// Variance of coefficient j when the free set is `free` plus j, from the whitened design.
double coefficientVariance(const MatrixXd& a, std::vector<Index> free, Index j) {
    if (std::find(free.begin(), free.end(), j) == free.end()) {
        free.push_back(j);
    }
    MatrixXd sub(a.rows(), static_cast<Index>(free.size()));
    VectorXd scale(static_cast<Index>(free.size()));
    Index position = 0;
    for (std::size_t i = 0; i < free.size(); ++i) {
        const Index col = static_cast<Index>(i);
        scale[col] = a.col(free[i]).norm();
        sub.col(col) = a.col(free[i]) / scale[col];
        if (free[i] == j) {
            position = col;
        }
    }
    const MatrixXd normal = sub.transpose() * sub;
    const Eigen::LDLT<MatrixXd> ldlt(normal);
    VectorXd e = VectorXd::Zero(normal.rows());
    e[position] = 1.0;
    const VectorXd column = ldlt.solve(e);
    const double v = column[position] / (scale[position] * scale[position]);
    return std::isfinite(v) && v > 0.0 ? v : std::numeric_limits<double>::infinity();
}

NoiseModelFit fitMeasured(std::span<const allan::VariancePoint> measured, std::size_t samples,
                          double tau0, const NoiseFitOptions& options);

// What to do about too few tau: a longer recording, or a wider tau range when the caller set
// one (the words of no front end: the window has no range, the command line its options).
std::string fewTausAdvice(const NoiseFitOptions& options) {
    return options.tauMin > 0.0 || options.tauMax > 0.0 ? ": record longer or widen the tau range"
                                                        : ": record longer";
}

} // namespace

void checkFitInput(std::span<const double> rate, double tau0) {
    if (!(tau0 > 0.0) || !std::isfinite(tau0)) {
        throw io::InputError("the sample period must be positive and finite");
    }
    if (rate.size() < 16) {
        throw io::InputError("at least 16 samples are needed for a noise fit, got " +
                             std::to_string(rate.size()));
    }
    // One branch-free pass (it vectorises): v - v is NaN exactly when v is not finite.
    double lo = rate[0];
    double hi = rate[0];
    bool finite = true;
    for (const double v : rate) {
        const double d = v - v;
        finite &= d == d;
        lo = v < lo ? v : lo;
        hi = v > hi ? v : hi;
    }
    if (!finite) {
        for (std::size_t i = 0; i < rate.size(); ++i) {
            if (!std::isfinite(rate[i])) {
                throw io::InputError("sample " + std::to_string(i + 1) + " is not a finite number");
            }
        }
    }
    if (lo == hi) {
        std::string reason = "the data are constant (every sample is ";
        reason += io::JsonWriter::number(lo);
        reason += "): the Allan variance is 0 and there is no noise to fit; check the column";
        throw io::InputError(reason);
    }
}

NoiseModelFit fitNoiseModel(std::span<const double> rate, double tau0,
                            const NoiseFitOptions& options) {
    checkFitInput(rate, tau0);
    return fitNoiseModel(allan::PhaseSeries::fromRate(rate, tau0), options);
}

NoiseModelFit fitNoiseModel(const allan::PhaseSeries& series, const NoiseFitOptions& options) {
    const double tau0 = series.tau0();
    const std::int64_t largest = allan::largestGridFactor(allan::Statistic::Oadev, series.size(),
                                                          allan::GridRange::Stable32);
    std::vector<std::int64_t> factors;
    for (std::int64_t m = 1; m <= largest; m *= 2) {
        const double tau = static_cast<double>(m) * tau0;
        if ((options.tauMin > 0.0 && tau < options.tauMin * (1.0 - 1e-9)) ||
            (options.tauMax > 0.0 && tau > options.tauMax * (1.0 + 1e-9))) {
            continue;
        }
        factors.push_back(m);
    }
    if (factors.size() < 3) {
        throw io::InputError("the fit needs at least three octave-spaced tau in its range, got " +
                             std::to_string(factors.size()) + fewTausAdvice(options));
    }
    const std::vector<allan::VariancePoint> measured =
        allan::computeVariances(series, allan::Statistic::Oadev, factors);
    return fitMeasured(measured, series.inputSamples(), tau0, options);
}

NoiseModelFit fitNoiseModel(std::span<const allan::VariancePoint> oadev, std::size_t samples,
                            double tau0, const NoiseFitOptions& options) {
    if (!(tau0 > 0.0) || !std::isfinite(tau0)) {
        throw io::InputError("the sample period must be positive and finite");
    }
    // The factors the batch fit takes: octaves up to Stable32's limit, within the tau range.
    const std::int64_t largest =
        allan::largestGridFactor(allan::Statistic::Oadev, samples + 1, allan::GridRange::Stable32);
    std::vector<allan::VariancePoint> measured;
    for (const allan::VariancePoint& v : oadev) {
        const double tau = static_cast<double>(v.m) * tau0;
        if (v.m < 1 || v.m > largest || (v.m & (v.m - 1)) != 0 ||
            (options.tauMin > 0.0 && tau < options.tauMin * (1.0 - 1e-9)) ||
            (options.tauMax > 0.0 && tau > options.tauMax * (1.0 + 1e-9))) {
            continue;
        }
        measured.push_back(v);
    }
    if (measured.size() < 3) {
        throw io::InputError("the fit needs at least three octave-spaced tau in its range, got " +
                             std::to_string(measured.size()) + fewTausAdvice(options));
    }
    return fitMeasured(measured, samples, tau0, options);
}

namespace {

// What the fit works on: the factors and the measured variances at them (y), the enabled terms
// and their basis (one row per factor, one column per term). Throws io::InputError for data or
// options the fit cannot take.
struct FitDesign {
    std::vector<std::int64_t> factors;
    VectorXd y;
    std::vector<NoiseTerm> terms;
    MatrixXd basis;
};

FitDesign fitDesign(std::span<const allan::VariancePoint> measured, double tau0,
                    const NoiseFitOptions& options) {
    FitDesign d;
    for (const allan::VariancePoint& v : measured) {
        d.factors.push_back(v.m);
    }
    const Index p = static_cast<Index>(d.factors.size());
    d.y.resize(p);
    for (Index i = 0; i < p; ++i) {
        d.y[i] = measured[static_cast<std::size_t>(i)].variance;
    }
    if ((d.y.array() <= 0.0).all()) {
        throw io::InputError("the Allan variance is 0 at every tau: the data are constant");
    }
    for (NoiseTerm term : kNoiseTerms) {
        if (options.enabled[termIndex(term)]) {
            d.terms.push_back(term);
        }
    }
    if (d.terms.empty()) {
        throw io::InputError("the fit needs at least one enabled term");
    }
    const Index k = static_cast<Index>(d.terms.size());
    if (p <= k) {
        throw io::InputError("the fit of " + std::to_string(k) + " terms needs more than " +
                             std::to_string(k) + " octave-spaced tau, got " + std::to_string(p) +
                             fewTausAdvice(options));
    }
    d.basis.resize(p, k);
    for (Index i = 0; i < p; ++i) {
        const double tau = static_cast<double>(d.factors[static_cast<std::size_t>(i)]) * tau0;
        for (Index j = 0; j < k; ++j) {
            d.basis(i, j) = termBasis(d.terms[static_cast<std::size_t>(j)], tau);
        }
    }
    return d;
}

// The coefficients (c) of the iteratively reweighted fit, its iterations, and the system
// whitened by the converged model's covariance.
struct IteratedFit {
    VectorXd c;
    int iterations = 0;
    Whitened w;
};

IteratedFit iterateFit(const FitDesign& d, std::span<const allan::VariancePoint> measured,
                       const AllanCovariance& model, const NoiseFitOptions& options) {
    const Index p = d.y.size();
    const Index k = static_cast<Index>(d.terms.size());
    // Start: independent points with the white-noise EDF n/m, which only sets the order of
    // magnitude of the weights; the iterations replace it by the model covariance.
    MatrixXd start = MatrixXd::Zero(p, p);
    const double yMax = d.y.maxCoeff();
    for (Index i = 0; i < p; ++i) {
        const double v = std::max(d.y[i], 1e-12 * yMax);
        const auto& pt = measured[static_cast<std::size_t>(i)];
        start(i, i) = 2.0 * v * v * static_cast<double>(pt.m) / static_cast<double>(pt.n);
    }
    IteratedFit r;
    r.w = whiten(start, d.basis, d.y);
    r.c = nonNegativeLeastSquares(r.w.a, r.w.b);
    for (int it = 0; it < options.maxIterations; ++it) {
        ++r.iterations;
        r.w = whiten(model.covariance(toCoefficients(r.c, d.terms)), d.basis, d.y);
        const VectorXd next = nonNegativeLeastSquares(r.w.a, r.w.b);
        const double change = (next - r.c).cwiseAbs().maxCoeff();
        const double size = std::max(next.cwiseAbs().maxCoeff(), r.c.cwiseAbs().maxCoeff());
        bool converged = true;
        for (Index j = 0; j < k; ++j) {
            if (std::abs(next[j] - r.c[j]) > 1e-6 * std::max(next[j], r.c[j])) {
                converged = false;
            }
        }
        r.c = next;
        if (converged || change <= 1e-12 * size) {
            break;
        }
    }
    // The final weights come from the converged model.
    r.w = whiten(model.covariance(toCoefficients(r.c, d.terms)), d.basis, d.y);
    return r;
}

// Uncertainties. The covariance of the points under the fitted model would call a term that
// sits at zero absent and so make the points it would disturb look too precise: a ramp next to
// a random walk fitted as 0 came out with a third of its true uncertainty. The noise model for
// the uncertainties therefore gives every term at least its own 1-sigma level (two rounds
// settle it), and each term's variance is marginal over every enabled term, not only the
// non-zero ones. Fills the enabled terms of fit.terms (fit.uncertaintyScale set).
void estimateTerms(NoiseModelFit& fit, const FitDesign& d, const IteratedFit& r,
                   const AllanCovariance& model, const NoiseFitOptions& options) {
    const Index k = static_cast<Index>(d.terms.size());
    std::vector<Index> all;
    for (Index j = 0; j < k; ++j) {
        all.push_back(j);
    }
    const auto coefficientSigmas = [&](const Whitened& wu) {
        VectorXd sigma(k);
        for (Index j = 0; j < k; ++j) {
            sigma[j] = std::sqrt(coefficientVariance(wu.a, all, j)) * fit.uncertaintyScale;
            if (!std::isfinite(sigma[j])) {
                // Not identifiable on this range (more terms than points): no information.
                sigma[j] = std::numeric_limits<double>::max();
            }
        }
        return sigma;
    };
    VectorXd sigmas = coefficientSigmas(r.w);
    for (int round = 0; round < 2; ++round) {
        const VectorXd floored =
            r.c.cwiseMax(sigmas.cwiseMin(1e3 * d.y.maxCoeff() / d.basis.maxCoeff()));
        sigmas = coefficientSigmas(
            whiten(model.covariance(toCoefficients(floored, d.terms)), d.basis, d.y));
    }
    for (Index j = 0; j < k; ++j) {
        TermEstimate& e = fit.terms[termIndex(d.terms[static_cast<std::size_t>(j)])];
        const double cj = r.c[j];
        const double sigmaC = sigmas[j];
        e.coefficient = cj;
        e.coefficientSigma = sigmaC;
        e.value = std::sqrt(cj);
        e.resolved = cj > 0.0 && cj >= options.resolvedSigmas * sigmaC;
        e.upperLimit =
            std::sqrt(cj + std::min(2.0 * sigmaC, std::numeric_limits<double>::max() / 4));
        if (e.resolved) {
            // Delta method on value = sqrt(c); c >= 2 sigma_c keeps it within 10 % of the exact
            // interval half-width.
            e.sigma = sigmaC / (2.0 * e.value);
        } else {
            e.sigma = 0.5 * (std::sqrt(cj + sigmaC) - std::sqrt(std::max(0.0, cj - sigmaC)));
        }
    }
}

NoiseModelFit fitMeasured(std::span<const allan::VariancePoint> measured, std::size_t samples,
                          double tau0, const NoiseFitOptions& options) {
    const FitDesign d = fitDesign(measured, tau0, options);
    const Index p = d.y.size();
    const Index k = static_cast<Index>(d.terms.size());
    const AllanCovariance model(samples, tau0, d.factors);
    const IteratedFit r = iterateFit(d, measured, model, options);

    NoiseModelFit fit;
    fit.tau0 = tau0;
    fit.samples = samples;
    fit.iterations = r.iterations;
    fit.coefficients = toCoefficients(r.c, d.terms);
    fit.tauMin = static_cast<double>(d.factors.front()) * tau0;
    fit.tauMax = static_cast<double>(d.factors.back()) * tau0;

    int free = 0;
    for (Index j = 0; j < k; ++j) {
        if (r.c[j] > 0.0) {
            ++free;
        }
    }
    fit.chiSquare = (r.w.b - r.w.a * r.c).squaredNorm();
    fit.degreesOfFreedom = static_cast<int>(p) - free;
    if (fit.degreesOfFreedom > 0) {
        // Birge ratio: a misfit beyond what the covariance allows (a term outside the model, a
        // filtered sensor) widens every uncertainty rather than being ignored.
        fit.uncertaintyScale =
            std::max(1.0, std::sqrt(fit.chiSquare / static_cast<double>(fit.degreesOfFreedom)));
    }

    for (NoiseTerm term : kNoiseTerms) {
        TermEstimate& e = fit.terms[termIndex(term)];
        e.term = term;
    }
    estimateTerms(fit, d, r, model, options);

    const Eigen::MatrixXd cov = model.covariance(fit.coefficients);
    for (Index i = 0; i < p; ++i) {
        FitPoint pt;
        pt.m = d.factors[static_cast<std::size_t>(i)];
        pt.tau = static_cast<double>(pt.m) * tau0;
        pt.variance = d.y[i];
        pt.model = modelAllanVariance(fit.coefficients, pt.tau);
        pt.sigma = std::sqrt(std::max(0.0, cov(i, i)));
        pt.edf = pt.sigma > 0.0 ? 2.0 * pt.model * pt.model / (pt.sigma * pt.sigma) : 0.0;
        fit.points.push_back(pt);
    }
    return fit;
}

} // namespace

} // namespace imutester::noise
