#pragma once

#include "noise/NoiseCoefficients.h"

#include <optional>
#include <string>
#include <string_view>

namespace imutester::noise {

// Which sensor a channel belongs to: the one sensor type of the whole code base (the analysis,
// the views and the noise terms' units). Other: a channel of no known sensor.
enum class Sensor { Accelerometer, Gyroscope, Magnetometer, Other };

// The unit of the rate samples that were fitted.
enum class RateUnit { DegPerSecond, RadPerSecond, G, MetrePerSecond2, Gauss, MicroTesla };

// One term in a user-facing unit: value_in_unit = coefficient (NoiseCoefficients, in the rate
// unit) * factor.
struct UnitForm {
    std::string unit;
    double factor = 1.0;
};

// The two forms every term is reported in (docs/noise-terms.md derives each factor):
// primary, the datasheet form (gyroscope N in deg/sqrt(h), B in deg/h, K in deg/h^(3/2);
// accelerometer N in m/s/sqrt(h), B in ug; magnetometer in gauss), and secondary, the density /
// SI form estimators read (gyroscope N in (u)/sqrt(Hz), B in u; accelerometer N in ug/sqrt(Hz),
// K in (m/s^3)/sqrt(Hz); magnetometer in tesla).
struct TermUnits {
    UnitForm primary;
    UnitForm secondary;
};

[[nodiscard]] TermUnits termUnits(Sensor sensor, RateUnit unit, NoiseTerm term);

// Standard gravity (CGPM 1901, exact): 1 g = 9.80665 m/s^2.
inline constexpr double kStandardGravity = 9.80665;

// Factor that turns a rate in `unit` into SI (rad/s, m/s^2, T).
[[nodiscard]] double toSi(RateUnit unit) noexcept;
[[nodiscard]] Sensor sensorOf(RateUnit unit) noexcept;
[[nodiscard]] std::string_view rateUnitName(RateUnit unit) noexcept; // "deg/s", "rad/s", ...
[[nodiscard]] std::optional<RateUnit> parseRateUnit(std::string_view name) noexcept;
[[nodiscard]] std::string_view sensorName(Sensor sensor) noexcept; // "gyro", "accel", "mag"
// The sensor as a sentence names it: "Accelerometer", "Gyroscope", "Magnetometer", "Sensor".
[[nodiscard]] std::string_view sensorTitle(Sensor sensor) noexcept;
[[nodiscard]] std::optional<Sensor> parseSensor(std::string_view name) noexcept;
// The unit the board's recordings give after scaling: deg/s, g, gauss (deg/s for Other).
[[nodiscard]] RateUnit defaultUnit(Sensor sensor) noexcept;

// Per-sample standard deviation of white noise of density n (u/sqrt(Hz)) sampled at rateHz:
// sigma = n sqrt(rateHz) (IEEE 952 eq. C.4 with the one-sided bandwidth rate/2 of a sampled
// signal, two-sided density).
[[nodiscard]] double perSampleSigma(double density, double rateHz) noexcept;

} // namespace imutester::noise
