#pragma once

#include "noise/NoiseCoefficients.h"
#include "noise/NoiseUnits.h"

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace imutester::judge {

// What a limit is a limit on: one of the IEEE Std 952 terms, or the per-sample (RMS) noise a
// datasheet gives at an output data rate.
enum class SpecTerm { Q, N, B, K, R, Sigma };

// One limit of a specification, in the datasheet's unit and in the coefficient's unit of the
// sensor's default rate unit (deg/s, g, gauss: noise::defaultUnit), so that a fit in any rate
// unit can be held against it.
struct SpecLimit {
    std::string key; // as in the file: "N", "B", "sigma", "N_z" (z axis only)
    SpecTerm term = SpecTerm::N;
    std::string axis; // "x", "y", "z" or "" for every axis
    double max = 0.0; // in unit
    std::string unit; // as the file writes it
    // value_in_unit = coefficient in the default rate unit * unitFactor
    double unitFactor = 1.0;
    double odrHz = 0.0; // Sigma only: the output data rate the datasheet's RMS noise is at
    std::string note;
    std::size_t line = 0; // of the limit in the file
};

// A sensor model's specification (docs/specifications.md).
struct Spec {
    std::string name; // "L3G4200D"
    noise::Sensor sensor = noise::Sensor::Gyroscope;
    std::string datasheet; // the datasheet (revision) and table the values come from
    std::string file;      // where it was read from
    std::vector<SpecLimit> limits;

    // The limit that applies to term on axis ("x", "y", "z"): the axis' own, else the general.
    [[nodiscard]] const SpecLimit* limit(SpecTerm term, std::string_view axis) const noexcept;
};

[[nodiscard]] std::string_view specTermName(SpecTerm term) noexcept; // "N", ..., "sigma"
[[nodiscard]] std::optional<SpecTerm> parseSpecTerm(std::string_view name) noexcept;
[[nodiscard]] std::optional<noise::NoiseTerm> noiseTerm(SpecTerm term) noexcept;

// The factor from a term's coefficient in the sensor's default rate unit to unit (the units
// of docs/noise-terms.md: deg/sqrt(h), deg/h, ug/sqrt(Hz), m/s/sqrt(h), mg, uT, ...; spaces and
// parentheses are ignored, letters' case is not), or nullopt when unit is not one of that term
// for that sensor.
[[nodiscard]] std::optional<double> unitFactor(noise::Sensor sensor, SpecTerm term,
                                               std::string_view unit);
// The units unitFactor knows for the term, for messages ("deg/sqrt(h), deg/s/sqrt(Hz), ...").
[[nodiscard]] std::string knownUnits(noise::Sensor sensor, SpecTerm term);

// Reads a specification from JSON text (file names it in messages). Throws io::InputError
// "file:line:column: key limits.N.unit: ..." for malformed JSON, an unknown or missing key, an
// unknown term, a limit that is not a positive number, a unit that does not fit the sensor.
[[nodiscard]] Spec parseSpec(std::string_view text, const std::string& file);

// The spec nameOrPath names: a file when it names one (or ends in .json), else a shipped spec
// of that name (case-insensitive) in one of dirs. Throws io::InputError naming the shipped ones
// when there is none of that name.
[[nodiscard]] Spec loadSpec(const std::string& nameOrPath, const std::vector<std::string>& dirs);
// The names of the specs in dirs (the stems of their *.json files), sorted.
[[nodiscard]] std::vector<std::string> shippedSpecs(const std::vector<std::string>& dirs);

} // namespace imutester::judge
