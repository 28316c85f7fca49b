#include "analysis/Thermal.h"

#include "analysis/AllanJob.h"
#include "analysis/WalkRegression.h"
#include "io/InputError.h"
#include "io/ShortestNumber.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

namespace imutester::analysis {
namespace {

// Block means of a series: the smoothed bias (and temperature) the fits run on.
struct Blocks {
    std::vector<double> t; // block centre (s)
    std::vector<double> y;
    std::vector<double> temp; // empty without a temperature
    std::size_t length = 0;   // samples per block
};

Blocks blockMeans(std::span<const double> values, std::span<const double> temp, double rateHz,
                  double blockS) {
    Blocks b;
    b.length = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(blockS * rateHz)));
    const std::size_t n = values.size() / b.length;
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t begin = k * b.length;
        const std::size_t end = begin + b.length;
        b.t.push_back((static_cast<double>(begin) + 0.5 * static_cast<double>(b.length)) / rateHz);
        b.y.push_back(std::accumulate(values.begin() + static_cast<std::ptrdiff_t>(begin),
                                      values.begin() + static_cast<std::ptrdiff_t>(end), 0.0) /
                      static_cast<double>(b.length));
        if (!temp.empty()) {
            b.temp.push_back(std::accumulate(temp.begin() + static_cast<std::ptrdiff_t>(begin),
                                             temp.begin() + static_cast<std::ptrdiff_t>(end), 0.0) /
                             static_cast<double>(b.length));
        }
    }
    return b;
}

// One sigma of a block mean's noise from the second differences of the block means from `from`
// on: Var(y[k+1] - 2 y[k] + y[k-1]) = 6 sigma^2 for white block means, and a smooth drift (the
// ambient cycle, a trend) leaves them nearly untouched (a Hadamard-type estimate, SP 1065 5.2.8).
double blockNoise(const std::vector<double>& y, std::size_t from) {
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t k = std::max<std::size_t>(from, 1); k + 1 < y.size(); ++k) {
        const double d = y[k + 1] - 2.0 * y[k] + y[k - 1];
        sum += d * d;
        ++n;
    }
    return n == 0 ? 0.0 : std::sqrt(sum / (6.0 * static_cast<double>(n)));
}

// The regression of the coefficient on the blocks from `from` on:
// y = c (T - ref) [+ h heating] [+ A exp(-t / tau)] + a bias random walk + white noise, heating
// +-1/2 (empty: no hysteresis term), tau 0: no transient term. By generalised least squares on
// the first differences (regressWithWalk), the walk's and the white noise's variances at their
// greatest likelihood: the walk's start (the constant) drops out, and a walk that wanders more
// than the temperature moves the bias widens the interval instead of biasing it unseen.
WalkRegression coefficientRegression(const Blocks& b, std::size_t from, double ref,
                                     const std::vector<double>& heating, double tau) {
    const std::size_t n = b.y.size() - from;
    const Eigen::Index hCol = heating.empty() ? -1 : 1;
    const Eigen::Index tauCol = tau > 0.0 ? (heating.empty() ? 1 : 2) : -1;
    Eigen::MatrixXd x(static_cast<Eigen::Index>(n), 1 + (hCol > 0 ? 1 : 0) + (tauCol > 0 ? 1 : 0));
    Eigen::VectorXd y(static_cast<Eigen::Index>(n));
    for (std::size_t k = 0; k < n; ++k) {
        const auto r = static_cast<Eigen::Index>(k);
        x(r, 0) = b.temp[from + k] - ref;
        if (hCol > 0) {
            x(r, hCol) = heating[k];
        }
        if (tauCol > 0) {
            x(r, tauCol) = std::exp(-b.t[from + k] / tau);
        }
        y(r) = b.y[from + k];
    }
    return regressWithWalk(x, y);
}

// One model of the coefficient's fit: its log-likelihood, the coefficient and its sigma under
// it.
struct Candidate {
    double logLikelihood = 0.0;
    double value = 0.0;
    double sigma = 0.0;
};

struct ModelAverage {
    double value = 0.0;
    double sigma = 0.0;
};

// The coefficient averaged over the transient's time constants by their likelihoods (Bayesian
// model averaging, a flat prior on log tau): the weighted mean of their coefficients, and a
// variance that is the weighted mean of theirs plus their coefficients' spread. Where the
// transient and the temperature's rise are nearly collinear, the likelihood hardly tells time
// constants apart while the coefficients they give differ: the best one alone, even with tau's
// Gauss-Newton share in its sigma, covered the truth within 2 sigma on 83 % of 120 axes of a
// slow unflagged transient beside the board's walk (docs/benchmarks.md).
std::optional<ModelAverage> modelAverage(const std::vector<Candidate>& candidates) {
    if (candidates.empty()) {
        return std::nullopt;
    }
    double top = -std::numeric_limits<double>::infinity();
    for (const Candidate& m : candidates) {
        top = std::max(top, m.logLikelihood);
    }
    double total = 0.0;
    double mean = 0.0;
    for (const Candidate& m : candidates) {
        const double w = std::exp(m.logLikelihood - top);
        total += w;
        mean += w * m.value;
    }
    mean /= total;
    double variance = 0.0;
    for (const Candidate& m : candidates) {
        const double w = std::exp(m.logLikelihood - top) / total;
        variance += w * (m.sigma * m.sigma + (m.value - mean) * (m.value - mean));
    }
    return ModelAverage{mean, std::sqrt(variance)};
}

// The coefficient (and, where the temperature both rises and falls, the hysteresis) fitted on
// the blocks from `from` on: y = a + c (T - Tref) [+ h/2 sign(dT/dt)], with a transient
// A exp(-t / tau) beside it when asked.
void fitCoefficient(const Blocks& b, std::size_t from, bool transient, double blockS,
                    ThermalAxis& axis) {
    ThermalCoefficient& c = axis.coefficient;
    c.unit = axis.unit.empty() ? "per degC" : axis.unit + " per degC";
    const std::size_t n = b.y.size() > from ? b.y.size() - from : 0;
    if (n < 10) {
        c.why = "fewer than 10 blocks after the warm-up";
        return;
    }
    const auto first = b.temp.begin() + static_cast<std::ptrdiff_t>(from);
    const auto [low, high] = std::minmax_element(first, b.temp.end());
    c.spanC = *high - *low;
    c.referenceC = std::accumulate(first, b.temp.end(), 0.0) / static_cast<double>(n);
    c.blocks = n;
    if (c.spanC < 0.2) {
        c.why = "the temperature spans less than 0.2 degC";
        return;
    }
    // The direction of the temperature's change, from its neighbours (0 where it hardly moves).
    std::vector<double> heating(n, 0.0);
    std::size_t up = 0;
    std::size_t down = 0;
    const double still = 0.02 * c.spanC;
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t i = from + k;
        const double d =
            b.temp[std::min(i + 1, b.temp.size() - 1)] - b.temp[std::max(i, from + 1) - 1];
        if (std::fabs(d) > still) {
            heating[k] = d > 0.0 ? 0.5 : -0.5;
            (d > 0.0 ? up : down)++;
        }
    }
    const bool both = up >= n / 10 && down >= n / 10;
    WalkRegression fit =
        coefficientRegression(b, from, c.referenceC, both ? heating : std::vector<double>{}, 0.0);
    std::optional<ModelAverage> averaged;
    if (transient) {
        // A warm-up transient too faint to be found still leans on the coefficient where the
        // temperature rises with it: fitted beside it, its time constant on a grid (the one of
        // greatest likelihood for the fit reported, its hysteresis and walk), the coefficient
        // and its sigma averaged over the grid by the likelihoods (modelAverage).
        std::vector<Candidate> candidates;
        double bestLl = -std::numeric_limits<double>::infinity();
        const double tauLow = std::max(30.0, 2.0 * blockS);
        const double tauHigh = std::min(b.t.back() / 4.0, 3.0 * 3600.0);
        constexpr int kTauSteps = 40;
        for (int step = 0; step <= kTauSteps && tauHigh > tauLow; ++step) {
            const double tau = tauLow * std::pow(tauHigh / tauLow, step / double(kTauSteps));
            WalkRegression candidate = coefficientRegression(
                b, from, c.referenceC, both ? heating : std::vector<double>{}, tau);
            if (!candidate.ok) {
                continue;
            }
            candidates.push_back({candidate.logLikelihood, candidate.beta(0), candidate.sigma(0)});
            if (candidate.logLikelihood > bestLl) {
                bestLl = candidate.logLikelihood;
                fit = std::move(candidate);
            }
        }
        averaged = modelAverage(candidates);
    }
    if (!fit.ok) {
        c.why = "the fit is singular";
        return;
    }
    c.valid = true;
    // From the start with the transient beside the coefficient: the joint model over the
    // warm-up (found or not) and the stationary part.
    c.fit = transient && from == 0 ? "joint" : "stationary";
    c.value = averaged ? averaged->value : fit.beta(0);
    c.sigma = averaged ? averaged->sigma : fit.sigma(0);
    axis.biasWalk = std::sqrt(fit.noise.walk / blockS);
    if (both) {
        axis.hysteresis.valid = true;
        axis.hysteresis.value = fit.beta(1);
        axis.hysteresis.sigma = fit.sigma(1);
    }
}

// Where a warm-up was found, the temperature often spans more over it than over the stationary
// part. The joint fit takes every block, the warm-up's own bias transient A exp(-t / tau) a
// nuisance regressor beside the coefficient (the simulated model's family, tau of greatest
// likelihood on a grid): it replaces the stationary part's fit where its sigma is the smaller.
// Where the transient has the temperature's own time constant the two are collinear, the
// transient takes the warm-up's information, and the joint sigma is the larger: the stationary
// fit stays.
void keepJointFitIfBetter(const Blocks& b, double blockS, ThermalAxis& axis) {
    ThermalAxis joint;
    joint.unit = axis.unit;
    fitCoefficient(b, 0, true, blockS, joint);
    if (!joint.coefficient.valid ||
        (axis.coefficient.valid && !(joint.coefficient.sigma < axis.coefficient.sigma))) {
        return;
    }
    axis.coefficient = joint.coefficient;
    axis.hysteresis = joint.hysteresis;
    axis.biasWalk = joint.biasWalk;
}

// The drift of the leading window: A1 exp(-t / tau1) [+ A2 exp(-t / tau2)] beside the bias's
// random walk and white noise (the stationary part's, WalkNoise), the time constants on a
// logarithmic grid, the amplitudes by generalised least squares on the differences. Their
// covariance is the larger of Newey-West's (on the whitened residuals) and the one the noise
// model alone gives: a drift carried by the first few blocks has a leverage that Newey-West
// underrates, and a random walk that wanders like a drift widens it as much as it wanders.
struct DriftFit {
    bool ok = false;
    std::vector<double> tau;
    Eigen::VectorXd amplitude;
    Eigen::MatrixXd cov;

    [[nodiscard]] Eigen::VectorXd basis(double t) const {
        Eigen::VectorXd g(static_cast<Eigen::Index>(tau.size()));
        for (std::size_t j = 0; j < tau.size(); ++j) {
            g(static_cast<Eigen::Index>(j)) = std::exp(-t / tau[j]);
        }
        return g;
    }
    [[nodiscard]] double at(double t) const { return basis(t).dot(amplitude); }
    [[nodiscard]] double sigmaAt(double t) const {
        const Eigen::VectorXd g = basis(t);
        return std::sqrt(std::max(0.0, g.dot(cov * g)));
    }
};

DriftFit fitDriftWith(const std::vector<double>& t, const Eigen::VectorXd& y,
                      const std::vector<double>& tau, bool trend, const WalkNoise& noise,
                      double& sse) {
    const auto n = y.size();
    const auto terms = static_cast<Eigen::Index>(tau.size());
    // No constant: the differences drop it (regressWithWalk).
    Eigen::MatrixXd x(n, terms + (trend ? 1 : 0));
    for (Eigen::Index i = 0; i < n; ++i) {
        const double ti = t[static_cast<std::size_t>(i)];
        for (Eigen::Index j = 0; j < terms; ++j) {
            x(i, j) = std::exp(-ti / tau[static_cast<std::size_t>(j)]);
        }
        if (trend) {
            x(i, terms) = ti / t[static_cast<std::size_t>(n - 1)];
        }
    }
    DriftFit fit;
    const WalkRegression linear = regressWithWalk(x, y, noise);
    if (!linear.ok) {
        return fit;
    }
    fit.ok = true;
    fit.tau = tau;
    fit.amplitude = linear.beta.segment(0, terms);
    fit.cov = linear.cov.block(0, 0, terms, terms);
    if (linear.covWhite.block(0, 0, terms, terms).trace() > fit.cov.trace()) {
        fit.cov = linear.covWhite.block(0, 0, terms, terms);
    }
    sse = linear.sse;
    return fit;
}

// The best drift of one or two exponential terms over the blocks [0, count) of r.
DriftFit fitDrift(const std::vector<double>& t, const std::vector<double>& r, std::size_t count,
                  bool trend, int terms, double blockS, const WalkNoise& noise) {
    DriftFit best;
    const double tauLow = std::max(30.0, 2.0 * blockS);
    const double tauHigh = t[count - 1] / 2.0;
    if (!(tauHigh > tauLow)) {
        return best;
    }
    const int steps = terms == 1 ? 60 : 24;
    std::vector<double> grid;
    for (int s = 0; s <= steps; ++s) {
        grid.push_back(tauLow * std::pow(tauHigh / tauLow, static_cast<double>(s) / steps));
    }
    const Eigen::VectorXd y =
        Eigen::Map<const Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(count));
    double bestSse = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < grid.size(); ++i) {
        // Two terms: the second at least twice the first's time constant (else they are one).
        for (std::size_t j = terms == 1 ? i : i + 1; j < grid.size(); ++j) {
            if (terms == 2 && grid[j] < 2.0 * grid[i]) {
                continue;
            }
            std::vector<double> tau{grid[i]};
            if (terms == 2) {
                tau.push_back(grid[j]);
            }
            double sse = 0.0;
            DriftFit fit = fitDriftWith(t, y, tau, trend, noise, sse);
            if (fit.ok && sse < bestSse) {
                bestSse = sse;
                best = std::move(fit);
            }
            if (terms == 1) {
                break;
            }
        }
    }
    return best;
}

// How far the block means from `from` on move between adjacent averages of m blocks: the Allan
// deviation of the residual at m blocks (non-overlapping; m lowered until there are 4 averages).
double wanderAt(const std::vector<double>& r, std::size_t from, double blocks) {
    const std::size_t n = r.size() - from;
    auto m = static_cast<std::size_t>(std::max(1.0, std::round(blocks)));
    m = std::min(m, std::max<std::size_t>(1, n / 4));
    std::vector<double> means;
    for (std::size_t k = from; k + m <= r.size(); k += m) {
        means.push_back(std::accumulate(r.begin() + static_cast<std::ptrdiff_t>(k),
                                        r.begin() + static_cast<std::ptrdiff_t>(k + m), 0.0) /
                        static_cast<double>(m));
    }
    double sum = 0.0;
    for (std::size_t j = 1; j < means.size(); ++j) {
        sum += (means[j] - means[j - 1]) * (means[j] - means[j - 1]);
    }
    return means.size() < 2 ? 0.0 : std::sqrt(sum / (2.0 * static_cast<double>(means.size() - 1)));
}

// The warm-up of an axis: the fitted drift of the leading window's residual (less the
// temperature's effect when there is one), where it falls under one sigma of the bias noise.
void findWarmup(const Blocks& b, const ThermalOptions& options, ThermalAxis& axis) {
    const bool withTemp = !b.temp.empty() && axis.coefficient.valid;
    Warmup& w = axis.warmup;
    w.method = withTemp ? "temperature" : "data";
    const double total = b.t.empty() ? 0.0 : b.t.back();
    const double windowS =
        options.warmupWindowS > 0.0 ? options.warmupWindowS : std::min(total / 2.0, 3.0 * 3600.0);
    std::size_t count = 0;
    while (count < b.t.size() && b.t[count] <= windowS) {
        ++count;
    }
    if (count < 10 || !(axis.biasNoise > 0.0)) {
        return;
    }
    if (!b.temp.empty() && !withTemp) {
        // A temperature that stands still over the window (under the coefficient's 0.2 degC): the
        // board is not warming, and a drift of its bias is no warm-up.
        const auto [low, high] = std::minmax_element(
            b.temp.begin(), b.temp.begin() + static_cast<std::ptrdiff_t>(count));
        if (*high - *low < 0.2) {
            w.method = "temperature";
            return;
        }
    }
    std::vector<double> r = b.y;
    if (withTemp) {
        for (std::size_t k = 0; k < r.size(); ++k) {
            r[k] -= axis.coefficient.value * (b.temp[k] - axis.coefficient.referenceC);
        }
    }
    // The noise the recording has at long averaging times: white block means and a bias random
    // walk, fitted on the second half (past any warm-up worth analysing).
    const Eigen::VectorXd stationary = Eigen::Map<const Eigen::VectorXd>(
        r.data() + r.size() / 2, static_cast<Eigen::Index>(r.size() - r.size() / 2));
    WalkNoise noise = fitWalkNoise(stationary);
    if (!(noise.white > 0.0)) {
        noise.white = axis.biasNoise * axis.biasNoise;
    }
    // With the temperature the residual is the transient alone: one term. From the data alone
    // the temperature's rise and the transient are two, and a slow trend stands for the ambient
    // drift the data cannot explain.
    const DriftFit fit = fitDrift(b.t, r, count, false, withTemp ? 1 : 2, options.blockS, noise);
    if (!fit.ok) {
        return;
    }
    // Its largest excursion (two terms of opposite signs may cancel at the start), which must
    // stand out of its own uncertainty and of the noise.
    double peakT = 0.0;
    for (double t = 0.0; t <= windowS; t += options.blockS) {
        if (std::fabs(fit.at(t)) > std::fabs(fit.at(peakT))) {
            peakT = t;
        }
    }
    const double peak = fit.at(peakT);
    const double peakSigma = fit.sigmaAt(peakT);
    // A random walk of the bias (rate random walk) also wanders by more than the white noise:
    // the drift must exceed 3 of what the stationary half itself moves at the drift's scale.
    const double tauMax = *std::max_element(fit.tau.begin(), fit.tau.end());
    if (!(peakSigma > 0.0) || std::fabs(peak) < options.significance * peakSigma ||
        std::fabs(peak) < 3.0 * axis.biasNoise ||
        std::fabs(peak) < 3.0 * wanderAt(r, r.size() / 2, tauMax / options.blockS)) {
        return;
    }
    w.found = true;
    w.tauS = *std::max_element(fit.tau.begin(), fit.tau.end());
    // The last second at which the drift is at least one sigma of the noise.
    double end = 0.0;
    for (double t = std::floor(std::min(total, 10.0 * w.tauS)); t >= 0.0; t -= 1.0) {
        if (std::fabs(fit.at(t)) >= axis.biasNoise) {
            end = t + 1.0;
            break;
        }
    }
    w.endS = end;
    const double blockSeconds = b.t.size() > 1 ? b.t[1] - b.t[0] : 1.0;
    const std::size_t atEnd =
        std::min(b.t.size() - 1, static_cast<std::size_t>(end / blockSeconds));
    // With a temperature, a warm-up is the board warming: a bias that drifts while the
    // temperature stands still (under the coefficient's 0.2 degC) is not one.
    if (withTemp && std::fabs(b.temp[atEnd] - b.temp[0]) < 0.2) {
        w = Warmup{};
        w.method = "temperature";
        return;
    }
    // How much the bias moved from the start to the end: the drift's change, plus the
    // temperature's effect over the same time.
    const Eigen::VectorXd change = fit.basis(end) - fit.basis(0.0);
    w.biasDrift = change.dot(fit.amplitude);
    w.driftSigma = std::sqrt(std::max(0.0, change.dot(fit.cov * change)));
    if (withTemp) {
        const double rise = b.temp[atEnd] - b.temp[0];
        w.biasDrift += axis.coefficient.value * rise;
        w.driftSigma = std::hypot(w.driftSigma, axis.coefficient.sigma * std::fabs(rise));
    }
}

} // namespace

bool isTemperatureColumn(const std::string& name) noexcept {
    std::string lower = name;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return lower == "temp_c" || lower == "temperature";
}

ThermalAxis analyseThermalAxis(std::span<const double> values, std::span<const double> temperatureC,
                               double rateHz, const ThermalOptions& options) {
    ThermalAxis axis;
    const Blocks b =
        blockMeans(values, options.useTemperature ? temperatureC : std::span<const double>{},
                   rateHz, options.blockS);
    if (b.y.size() < 20) {
        axis.coefficient.why =
            "shorter than 20 blocks of " + io::shortestNumber(options.blockS) + " s";
        axis.warmup.method =
            temperatureC.empty() || !options.useTemperature ? "data" : "temperature";
        return axis;
    }
    // The noise from the second half: past any warm-up a recording is worth analysing for.
    axis.biasNoise = blockNoise(b.y, b.y.size() / 2);
    if (b.temp.empty()) {
        axis.coefficient.why = "no temperature column";
        findWarmup(b, options, axis);
        return axis;
    }
    // First the coefficient of the second half, then the warm-up with it, then the coefficient
    // again from the end of the warm-up on (more blocks, a wider span).
    fitCoefficient(b, b.y.size() / 2, false, options.blockS, axis);
    findWarmup(b, options, axis);
    const double blockSeconds = static_cast<double>(b.length) / rateHz;
    const std::size_t from =
        axis.warmup.found
            ? std::min(b.y.size(),
                       static_cast<std::size_t>(std::ceil(axis.warmup.endS / blockSeconds)))
            : 0;
    axis.hysteresis = {};
    axis.coefficient = {};
    // Where no warm-up was found, a transient under the noise may still be there.
    fitCoefficient(b, from, !axis.warmup.found, options.blockS, axis);
    if (axis.warmup.found && options.jointWarmupFit) {
        keepJointFitIfBetter(b, options.blockS, axis);
    }
    axis.warmup = {};
    findWarmup(b, options, axis);
    return axis;
}

namespace {

// A channel's samples in physical units (its vector, or its store column read now).
std::shared_ptr<const std::vector<double>> samplesOf(const Channel& c) {
    AllanChannelInput input;
    input.name = c.name;
    input.samples = c.values;
    input.store = c.store;
    input.column = c.column;
    input.scale = c.scale;
    return channelSamples(input);
}

// The temperature's samples, checked: a board's temperature lies within -60 to 150 degC.
std::shared_ptr<const std::vector<double>> temperatureOf(const DataSet& data) {
    if (data.temperature.name.empty()) {
        return nullptr;
    }
    std::shared_ptr<const std::vector<double>> temp = samplesOf(data.temperature);
    if (temp == nullptr) {
        return nullptr;
    }
    for (std::size_t i = 0; i < temp->size(); ++i) {
        const double v = (*temp)[i];
        if (!(v >= -60.0 && v <= 150.0)) {
            throw io::InputError(data.source + ": column '" + data.temperature.name + "', row " +
                                 std::to_string(i + 1) + ": " + std::to_string(v) +
                                 " degC is not a board's temperature (-60 to 150 degC)");
        }
    }
    return temp;
}

} // namespace

ThermalReport analyseThermal(const DataSet& data, const ThermalOptions& options) {
    ThermalReport report;
    const std::shared_ptr<const std::vector<double>> temp = temperatureOf(data);
    std::span<const double> tempSpan;
    if (temp != nullptr && !temp->empty()) {
        report.hasTemperature = true;
        report.temperatureColumn = data.temperature.name;
        const auto [low, high] = std::minmax_element(temp->begin(), temp->end());
        report.temperatureMinC = *low;
        report.temperatureMaxC = *high;
        tempSpan = *temp;
    } else {
        report.notes.push_back(data.source +
                               ": no temperature column (temp_c or temperature): the warm-up "
                               "from the data alone, no coefficient");
    }
    for (const Channel& c : data.channels) {
        const std::shared_ptr<const std::vector<double>> values = samplesOf(c);
        if (values == nullptr) {
            continue;
        }
        ThermalAxis axis = analyseThermalAxis(*values, tempSpan, data.sampleRateHz, options);
        axis.column = c.name;
        axis.unit = c.unit;
        axis.coefficient.unit = c.unit.empty() ? "per degC" : c.unit + " per degC";
        if (!axis.coefficient.valid && !axis.coefficient.why.empty() && report.hasTemperature) {
            report.notes.push_back(c.name + ": no coefficient: " + axis.coefficient.why);
        }
        report.axes.push_back(std::move(axis));
    }
    return report;
}

std::vector<double> compensatedSeries(std::span<const double> values,
                                      std::span<const double> temperatureC,
                                      const ThermalCoefficient& coefficient) {
    std::vector<double> out(values.begin(), values.end());
    if (!coefficient.valid || temperatureC.size() != values.size()) {
        return out;
    }
    for (std::size_t i = 0; i < out.size(); ++i) {
        out[i] -= coefficient.value * (temperatureC[i] - coefficient.referenceC);
    }
    return out;
}

DataSet correctedDataSet(const DataSet& data, const ThermalReport& report,
                         const ThermalCorrection& correction, std::vector<std::string>* notes) {
    DataSet out = data;
    const std::shared_ptr<const std::vector<double>> temp = temperatureOf(data);
    std::size_t trim = 0;
    if (correction.trimWarmup) {
        for (const ThermalAxis& axis : report.axes) {
            if (axis.warmup.found) {
                trim = std::max(trim, static_cast<std::size_t>(
                                          std::ceil(axis.warmup.endS * data.sampleRateHz)));
            }
        }
        if (notes != nullptr && trim == 0) {
            notes->push_back(data.source + ": no warm-up found: nothing trimmed");
        }
    }
    trim = std::min(trim, data.rows);
    out.rows = data.rows - trim;
    for (std::size_t k = 0; k < out.channels.size(); ++k) {
        Channel& c = out.channels[k];
        const std::shared_ptr<const std::vector<double>> values = samplesOf(data.channels[k]);
        if (values == nullptr) {
            continue;
        }
        std::vector<double> series = *values;
        const ThermalAxis* axis = k < report.axes.size() ? &report.axes[k] : nullptr;
        if (correction.compensateTemperature) {
            if (axis != nullptr && axis->coefficient.valid && temp != nullptr) {
                series = compensatedSeries(*values, *temp, axis->coefficient);
            } else if (notes != nullptr) {
                notes->push_back(c.name + ": not compensated: " +
                                 (temp == nullptr   ? std::string("no temperature column")
                                  : axis != nullptr ? axis->coefficient.why
                                                    : std::string("no coefficient")));
            }
        }
        series.erase(series.begin(),
                     series.begin() + static_cast<std::ptrdiff_t>(std::min(trim, series.size())));
        c.values = std::make_shared<const std::vector<double>>(std::move(series));
        c.store = nullptr;
        c.column = -1;
        c.scale = 1.0;
    }
    if (temp != nullptr) {
        out.temperature.values = std::make_shared<const std::vector<double>>(
            temp->begin() + static_cast<std::ptrdiff_t>(std::min(trim, temp->size())), temp->end());
        out.temperature.store = nullptr;
        out.temperature.column = -1;
        out.temperature.scale = 1.0;
    }
    return out;
}

} // namespace imutester::analysis
