#pragma once

#include "analysis/DataSet.h"

#include <optional>
#include <span>
#include <string>
#include <vector>

// Whether a data set's units can be right (issue 23 item 5): a still accelerometer reads 1 g, a
// magnetometer the local field (25-65 uT), a gyroscope at rest its bias. Where the magnitude of
// a sensor's three axes is off by a known factor (1000, 9.81, 57.3, 100), the unit the values
// look like is suggested (docs/formats.md, "Units that cannot be right").
namespace imutester::analysis {

// How many leading rows of a channel the checks read (a static IMU's start is its rest).
inline constexpr std::size_t kPlausibilityRows = 4096;

// The magnitude of three axes over the same rows.
struct TripleStatistics {
    double medianMagnitude = 0.0; // median over the rows of |(x, y, z)|
    double meanMagnitude = 0.0;   // |mean of (x, y, z)|: a gyroscope's bias at rest
    double spread = 0.0;          // standard deviation of |(x, y, z)| over its median
};
[[nodiscard]] TripleStatistics
tripleStatistics(std::span<const double> x, std::span<const double> y, std::span<const double> z);

// Whether magnitude is what sensor reads in unit: an accelerometer 1 g within -20 %/+25 % (in
// g, m/s2 or mg), a magnetometer 25-65 uT within the same margins (in gauss, uT, mG or nT).
// Nullopt when unit is none of those (a gyroscope, counts, a unit of no sensor).
[[nodiscard]] std::optional<bool> plausibleMagnitude(Sensor sensor, const std::string& unit,
                                                     double magnitude);
// The unit among those above in which magnitude is plausible for sensor; nullopt for none.
[[nodiscard]] std::optional<std::string> unitForMagnitude(Sensor sensor, double magnitude);

// A sensor's channels whose values look like another unit than theirs.
struct UnitSuggestion {
    Sensor sensor = Sensor::Other;
    std::vector<std::string> channels; // the three axes' names
    std::string unit;                  // their unit now ("m/s2")
    double magnitude = 0.0;            // what was measured, in unit (median |a|, |mean w|)
    std::string looksLike;             // the unit the values look like ("mg")
    std::string suggestedUnit;         // the unit to show them in ("g")
    double factor = 1.0;               // values in suggestedUnit = values now * factor
    std::string message;               // one line naming the source, the axes and the figures
};

// The checks on the first three channels of each sensor of set (kPlausibilityRows rows): the
// accelerometer's and magnetometer's median magnitude (plausibleMagnitude); a gyroscope's only
// when the accelerometer's magnitude varies by less than 5 % (at rest): in rad/s a mean over
// 1 rad/s is no gyroscope's bias, the values look like deg/s; in deg/s a mean over 57.3 deg/s
// looks like deg/s converted as if rad/s (factor 1/57.3). A gyroscope whose values are rad/s
// labelled deg/s reads a plausible small bias: not decidable, not checked.
[[nodiscard]] std::vector<UnitSuggestion> checkUnits(const DataSet& set);
// The data set with suggestion applied to its channels (unit, and the scale or the values).
[[nodiscard]] DataSet applySuggestion(const DataSet& set, const UnitSuggestion& suggestion);
// The first rows (at most n) of a channel in its unit.
[[nodiscard]] std::vector<double> leadingValues(const Channel& channel, std::size_t n);

} // namespace imutester::analysis
