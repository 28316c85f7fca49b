#pragma once

#include "judge/Spec.h"

#include "noise/NoiseModelFit.h"
#include "noise/NoiseUnits.h"

#include <string>
#include <string_view>
#include <vector>

namespace imutester::judge {

// A unit's standing against a limit: its bound is under it (pass), its lower bound is over it
// (fail), or the interval holds the limit (undecided).
enum class Verdict { Pass, Fail, Undecided };

[[nodiscard]] std::string_view verdictName(Verdict verdict) noexcept; // "pass", ...
// The worse of two: fail over undecided over pass.
[[nodiscard]] Verdict worse(Verdict a, Verdict b) noexcept;

// One term of one axis held against its limit, every number in the limit's unit.
struct TermVerdict {
    std::string key; // the limit's key in the spec ("N", "sigma_z")
    SpecTerm term = SpecTerm::N;
    std::string unit;
    double limit = 0.0;
    double value = 0.0;
    double sigma = 0.0; // 68 % standard uncertainty
    double lower = 0.0; // the interval at the confidence asked for (unresolved: 0 .. upper limit)
    double upper = 0.0;
    bool resolved = false;
    Verdict verdict = Verdict::Undecided;
    // Undecided: the recording length (s) at which the interval would leave the limit, if the
    // estimate stays where it is; infinity when it is on the limit (no length decides). 0 when
    // decided.
    double neededSeconds = 0.0;
};

// One axis (a channel) of a unit against a spec.
struct AxisVerdict {
    std::string channel;  // "gx"
    std::string axis;     // "x", "y", "z" or ""
    double seconds = 0.0; // the recording's length
    std::vector<TermVerdict> terms;
    Verdict verdict = Verdict::Pass;
    double neededSeconds = 0.0; // the longest of its undecided terms'
};

// The two-sided normal quantile of a confidence: 1.0 for 0.6827, 1.96 for 0.95.
[[nodiscard]] double coverageFactor(double confidence) noexcept;

// Holds one term's estimate against a limit. toLimit: the factor from the fit's coefficient
// (in the channel's rate unit) to the limit's unit; rateHz scales N to a per-sample sigma at
// the limit's output data rate. seconds: the recording's length.
[[nodiscard]] TermVerdict judgeTerm(const noise::NoiseModelFit& fit, const SpecLimit& limit,
                                    double toLimit, double confidence, double seconds);

// Every limit of spec that applies to a channel (its axis from the last letter of its name)
// fitted in unit. Throws io::InputError when the channel's unit is not one of the spec's sensor.
[[nodiscard]] AxisVerdict judgeAxis(const Spec& spec, const std::string& channel,
                                    const noise::NoiseModelFit& fit, noise::RateUnit unit,
                                    double confidence);

// A limit as the coefficient of its term in a channel's rate unit (for sigma: the density
// sigma / sqrt(odr) of the white noise that has it), for drawing it on an Allan plot.
[[nodiscard]] double limitCoefficient(const Spec& spec, const SpecLimit& limit,
                                      noise::RateUnit unit) noexcept;
// The Allan deviation at tau of a unit exactly at the limit (IEEE Std 952 Annex C: N / sqrt(tau),
// 0.664 B, K sqrt(tau / 3), sqrt(3) Q / tau, R tau / sqrt(2); sigma as its density N).
[[nodiscard]] double limitDeviation(SpecTerm term, double coefficient, double tau) noexcept;

// "x", "y", "z" from a channel's name (gx, accel_y, ...), else "".
[[nodiscard]] std::string axisOf(std::string_view channel);

} // namespace imutester::judge
