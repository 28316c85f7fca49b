#include "noise/NoiseUnits.h"

#include <cmath>
#include <numbers>

namespace imutester::noise {
namespace {

constexpr double kHour = 3600.0;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;

TermUnits gyroscope(RateUnit unit, NoiseTerm term) {
    // d: one rate unit in deg/s. Coefficients are in u*s (Q), u*sqrt(s) (N), u (B),
    // u/sqrt(s) (K), u/s (R); 1 s = 1/3600 h, so sqrt(s) = sqrt(h)/60 and s^(3/2) = h^(3/2)/216000.
    const bool deg = unit == RateUnit::DegPerSecond;
    const double d = deg ? 1.0 : kDegPerRad;
    const std::string u = deg ? "deg" : "rad";
    switch (term) {
    case NoiseTerm::Q:
        return {{"arcsec", d * kHour}, {u, 1.0}};
    case NoiseTerm::N:
        return {{"deg/sqrt(h)", d * 60.0}, {"(" + u + "/s)/sqrt(Hz)", 1.0}};
    case NoiseTerm::B:
        return {{"deg/h", d * kHour}, {u + "/s", 1.0}};
    case NoiseTerm::K:
        return {{"deg/h^(3/2)", d * kHour * 60.0}, {"(" + u + "/s^2)/sqrt(Hz)", 1.0}};
    case NoiseTerm::R:
        break;
    }
    return {{"deg/h^2", d * kHour * kHour}, {u + "/s^2", 1.0}};
}

TermUnits accelerometer(RateUnit unit, NoiseTerm term) {
    const double toMs2 = unit == RateUnit::G ? kStandardGravity : 1.0;
    const double toG = unit == RateUnit::G ? 1.0 : 1.0 / kStandardGravity;
    switch (term) {
    case NoiseTerm::Q:
        return {{"m/s", toMs2}, {"ug*s", toG * 1e6}};
    case NoiseTerm::N:
        return {{"m/s/sqrt(h)", toMs2 * 60.0}, {"ug/sqrt(Hz)", toG * 1e6}};
    case NoiseTerm::B:
        return {{"ug", toG * 1e6}, {"m/s^2", toMs2}};
    case NoiseTerm::K:
        return {{"m/s/h^(3/2)", toMs2 * kHour * 60.0}, {"(m/s^3)/sqrt(Hz)", toMs2}};
    case NoiseTerm::R:
        break;
    }
    return {{"m/s/h^2", toMs2 * kHour * kHour}, {"m/s^3", toMs2}};
}

TermUnits magnetometer(RateUnit unit, NoiseTerm term) {
    const double toGauss = unit == RateUnit::Gauss ? 1.0 : 1e-2; // 1 uT = 0.01 G
    const double toTesla = unit == RateUnit::Gauss ? 1e-4 : 1e-6;
    switch (term) {
    case NoiseTerm::Q:
        return {{"gauss*s", toGauss}, {"T*s", toTesla}};
    case NoiseTerm::N:
        return {{"gauss/sqrt(Hz)", toGauss}, {"T/sqrt(Hz)", toTesla}};
    case NoiseTerm::B:
        return {{"gauss", toGauss}, {"T", toTesla}};
    case NoiseTerm::K:
        return {{"gauss/sqrt(s)", toGauss}, {"(T/s)/sqrt(Hz)", toTesla}};
    case NoiseTerm::R:
        break;
    }
    return {{"gauss/s", toGauss}, {"T/s", toTesla}};
}

} // namespace

TermUnits termUnits(Sensor sensor, RateUnit unit, NoiseTerm term) {
    switch (sensor) {
    case Sensor::Gyroscope:
        return gyroscope(unit, term);
    case Sensor::Accelerometer:
        return accelerometer(unit, term);
    case Sensor::Magnetometer:
        return magnetometer(unit, term);
    case Sensor::Other:
        break;
    }
    return termUnits(sensorOf(unit), unit, term);
}

double toSi(RateUnit unit) noexcept {
    switch (unit) {
    case RateUnit::DegPerSecond:
        return std::numbers::pi / 180.0;
    case RateUnit::RadPerSecond:
        return 1.0;
    case RateUnit::G:
        return kStandardGravity;
    case RateUnit::MetrePerSecond2:
        return 1.0;
    case RateUnit::Gauss:
        return 1e-4;
    case RateUnit::MicroTesla:
        break;
    }
    return 1e-6;
}

Sensor sensorOf(RateUnit unit) noexcept {
    switch (unit) {
    case RateUnit::DegPerSecond:
    case RateUnit::RadPerSecond:
        return Sensor::Gyroscope;
    case RateUnit::G:
    case RateUnit::MetrePerSecond2:
        return Sensor::Accelerometer;
    case RateUnit::Gauss:
    case RateUnit::MicroTesla:
        break;
    }
    return Sensor::Magnetometer;
}

std::string_view rateUnitName(RateUnit unit) noexcept {
    constexpr std::string_view names[] = {"deg/s", "rad/s", "g", "m/s2", "gauss", "uT"};
    return names[static_cast<int>(unit)];
}

std::optional<RateUnit> parseRateUnit(std::string_view name) noexcept {
    for (RateUnit u : {RateUnit::DegPerSecond, RateUnit::RadPerSecond, RateUnit::G,
                       RateUnit::MetrePerSecond2, RateUnit::Gauss, RateUnit::MicroTesla}) {
        if (rateUnitName(u) == name) {
            return u;
        }
    }
    return std::nullopt;
}

std::string_view sensorName(Sensor sensor) noexcept {
    constexpr std::string_view names[] = {"accel", "gyro", "mag", "other"};
    return names[static_cast<int>(sensor)];
}

std::string_view sensorTitle(Sensor sensor) noexcept {
    constexpr std::string_view names[] = {"Accelerometer", "Gyroscope", "Magnetometer", "Sensor"};
    return names[static_cast<int>(sensor)];
}

std::optional<Sensor> parseSensor(std::string_view name) noexcept {
    for (Sensor s : {Sensor::Gyroscope, Sensor::Accelerometer, Sensor::Magnetometer}) {
        if (sensorName(s) == name) {
            return s;
        }
    }
    return std::nullopt;
}

RateUnit defaultUnit(Sensor sensor) noexcept {
    switch (sensor) {
    case Sensor::Accelerometer:
        return RateUnit::G;
    case Sensor::Magnetometer:
        return RateUnit::Gauss;
    case Sensor::Gyroscope:
    case Sensor::Other:
        break;
    }
    return RateUnit::DegPerSecond;
}

double perSampleSigma(double density, double rateHz) noexcept {
    return density * std::sqrt(rateHz);
}

} // namespace imutester::noise
