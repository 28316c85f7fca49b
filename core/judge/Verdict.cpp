#include "judge/Verdict.h"

#include "io/InputError.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

namespace imutester::judge {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// The uncertainty of a term read at a fixed tau scales as 1 / sqrt(EDF), and the EDF of an
// overlapping Allan variance at fixed tau grows with the number of terms, in proportion to the
// recording's length (the OADEV EDF approximations of SP 1065 Table 11 grow as N for N >> m, for
// every power-law noise): sigma(T') = sigma(T) sqrt(T / T'). So the length at which z sigma
// shrinks to the distance d between the estimate and the limit is T (z sigma / d)^2.
double lengthToDecide(double seconds, double zSigma, double distance) {
    if (!(distance > 0.0)) {
        return kInfinity;
    }
    const double ratio = zSigma / distance;
    return seconds * std::max(1.0, ratio * ratio);
}

} // namespace

std::string_view verdictName(Verdict verdict) noexcept {
    constexpr std::string_view names[] = {"pass", "fail", "undecided"};
    return names[static_cast<int>(verdict)];
}

Verdict worse(Verdict a, Verdict b) noexcept {
    if (a == Verdict::Fail || b == Verdict::Fail) {
        return Verdict::Fail;
    }
    if (a == Verdict::Undecided || b == Verdict::Undecided) {
        return Verdict::Undecided;
    }
    return Verdict::Pass;
}

double coverageFactor(double confidence) noexcept {
    // Bisection on erf(z / sqrt 2) = confidence: monotonic, 60 steps reach double precision.
    double lo = 0.0;
    double hi = 10.0;
    for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (std::erf(mid / std::sqrt(2.0)) < confidence ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

TermVerdict judgeTerm(const noise::NoiseModelFit& fit, const SpecLimit& limit, double toLimit,
                      double confidence, double seconds) {
    TermVerdict v;
    v.key = limit.key;
    v.term = limit.term;
    v.unit = limit.unit;
    v.limit = limit.max;
    const noise::NoiseTerm source = noiseTerm(limit.term).value_or(noise::NoiseTerm::N);
    const noise::TermEstimate& e = fit[source];
    // The per-sample noise of white noise of density N at the datasheet's data rate:
    // sigma = N sqrt(odr) (noise::perSampleSigma).
    const double scale =
        limit.term == SpecTerm::Sigma ? toLimit * noise::perSampleSigma(1.0, limit.odrHz) : toLimit;
    v.value = e.value * scale;
    v.sigma = e.sigma * scale;
    v.resolved = e.resolved;
    const double z = coverageFactor(confidence);
    if (e.resolved) {
        v.lower = std::max(0.0, v.value - z * v.sigma);
        v.upper = v.value + z * v.sigma;
        v.verdict = v.upper < v.limit   ? Verdict::Pass
                    : v.lower > v.limit ? Verdict::Fail
                                        : Verdict::Undecided;
        if (v.verdict == Verdict::Undecided) {
            v.neededSeconds = lengthToDecide(seconds, z * v.sigma, std::abs(v.value - v.limit));
        }
        return v;
    }
    // Not resolved: the 97.7 % upper limit sqrt(c + 2 sigma_c) decides a pass, nothing a fail.
    v.lower = 0.0;
    v.upper = e.upperLimit * scale;
    v.verdict = v.upper < v.limit ? Verdict::Pass : Verdict::Undecided;
    if (v.verdict == Verdict::Undecided) {
        // The bound falls under the limit once 2 sigma_c < L^2 - c (c where it is now).
        const double limitCoefficient = (v.limit / scale) * (v.limit / scale);
        const double room = limitCoefficient - std::max(0.0, e.coefficient);
        const double twoSigma = 2.0 * e.coefficientSigma;
        v.neededSeconds = room > 0.0 ? lengthToDecide(seconds, twoSigma, room) : kInfinity;
    }
    return v;
}

double limitCoefficient(const Spec& spec, const SpecLimit& limit, noise::RateUnit unit) noexcept {
    const double toDefault = noise::toSi(unit) / noise::toSi(noise::defaultUnit(spec.sensor));
    const double coefficient = limit.max / (toDefault * limit.unitFactor);
    return limit.term == SpecTerm::Sigma ? coefficient / noise::perSampleSigma(1.0, limit.odrHz)
                                         : coefficient;
}

double limitDeviation(SpecTerm term, double coefficient, double tau) noexcept {
    switch (term) {
    case SpecTerm::Sigma:
    case SpecTerm::N:
        return coefficient / std::sqrt(tau);
    case SpecTerm::B:
        return noise::kBiasInstabilityFactor * coefficient;
    case SpecTerm::K:
        return coefficient * std::sqrt(tau / 3.0);
    case SpecTerm::Q:
        return std::sqrt(3.0) * coefficient / tau;
    case SpecTerm::R:
        break;
    }
    return coefficient * tau / std::sqrt(2.0);
}

std::string axisOf(std::string_view channel) {
    if (channel.empty()) {
        return "";
    }
    const char last = static_cast<char>(std::tolower(static_cast<unsigned char>(channel.back())));
    return last == 'x' || last == 'y' || last == 'z' ? std::string(1, last) : std::string();
}

AxisVerdict judgeAxis(const Spec& spec, const std::string& channel, const noise::NoiseModelFit& fit,
                      noise::RateUnit unit, double confidence) {
    if (noise::sensorOf(unit) != spec.sensor) {
        throw io::InputError(channel + " is in " + std::string(noise::rateUnitName(unit)) +
                             ", not a unit of a " + std::string(noise::sensorName(spec.sensor)) +
                             " (the spec " + spec.name + ")");
    }
    AxisVerdict a;
    a.channel = channel;
    a.axis = axisOf(channel);
    a.seconds = static_cast<double>(fit.samples) * fit.tau0;
    // From the channel's rate unit to the sensor's default one, whose coefficients the spec's
    // unit factors take.
    const double toDefault = noise::toSi(unit) / noise::toSi(noise::defaultUnit(spec.sensor));
    for (SpecTerm term :
         {SpecTerm::N, SpecTerm::Sigma, SpecTerm::B, SpecTerm::K, SpecTerm::Q, SpecTerm::R}) {
        const SpecLimit* limit = spec.limit(term, a.axis);
        if (limit == nullptr) {
            continue;
        }
        TermVerdict t =
            judgeTerm(fit, *limit, toDefault * limit->unitFactor, confidence, a.seconds);
        a.verdict = worse(a.verdict, t.verdict);
        if (t.verdict == Verdict::Undecided) {
            a.neededSeconds = std::max(a.neededSeconds, t.neededSeconds);
        }
        a.terms.push_back(std::move(t));
    }
    return a;
}

} // namespace imutester::judge
