#include "UnitPlausibility.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace imutester::analysis {
namespace {

// The units a sensor's magnitude is checked in, with the range it reads at rest in each
// (1 g = 9.80665 m/s2, CGPM 1901; the earth's field 25-65 uT, IGRF) and what to show it as.
struct MagnitudeUnit {
    Sensor sensor;
    std::string_view unit;
    double low;
    double high;
};
constexpr MagnitudeUnit kMagnitudeUnits[] = {
    {Sensor::Accelerometer, "g", 1.0, 1.0},
    {Sensor::Accelerometer, "m/s2", noise::kStandardGravity, noise::kStandardGravity},
    {Sensor::Accelerometer, "mg", 1000.0, 1000.0},
    {Sensor::Magnetometer, "gauss", 0.25, 0.65},
    {Sensor::Magnetometer, "uT", 25.0, 65.0},
    {Sensor::Magnetometer, "mG", 250.0, 650.0},
    {Sensor::Magnetometer, "nT", 25000.0, 65000.0},
};
// Tilt, calibration and local disturbances: what is still taken as the sensor at rest.
constexpr double kLowMargin = 0.8;
constexpr double kHighMargin = 1.25;
// An accelerometer whose magnitude varies less than this (relative) is at rest.
constexpr double kRestSpread = 0.05;
constexpr double kRadianInDegrees = 180.0 / std::numbers::pi;

std::string figure(double value) {
    std::ostringstream out;
    out.precision(4);
    out << value;
    return out.str();
}

std::string joined(const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& n : names) {
        out += (out.empty() ? "" : ", ") + n;
    }
    return out;
}

// The suggestion of looksLike for the axes of sensor in unit, magnitude measured.
UnitSuggestion suggestion(const DataSet& set, Sensor sensor, const std::vector<std::string>& axes,
                          const std::string& unit, double magnitude, const std::string& looksLike,
                          const std::string& why) {
    UnitSuggestion s;
    s.sensor = sensor;
    s.channels = axes;
    s.unit = unit;
    s.magnitude = magnitude;
    s.looksLike = looksLike;
    const UnitConversion known = knownUnit(looksLike);
    s.suggestedUnit = known.unit;
    s.factor = known.factor;
    s.message = set.source + ": " + joined(axes) + " " + why + ": the values look like " +
                looksLike + ", not " + unit;
    return s;
}

} // namespace

TripleStatistics tripleStatistics(std::span<const double> x, std::span<const double> y,
                                  std::span<const double> z) {
    const std::size_t n = std::min({x.size(), y.size(), z.size()});
    TripleStatistics out;
    if (n == 0) {
        return out;
    }
    std::vector<double> magnitudes(n);
    double mean[3] = {0.0, 0.0, 0.0};
    for (std::size_t i = 0; i < n; ++i) {
        magnitudes[i] = std::sqrt(x[i] * x[i] + y[i] * y[i] + z[i] * z[i]);
        mean[0] += x[i];
        mean[1] += y[i];
        mean[2] += z[i];
    }
    for (double& m : mean) {
        m /= static_cast<double>(n);
    }
    out.meanMagnitude = std::sqrt(mean[0] * mean[0] + mean[1] * mean[1] + mean[2] * mean[2]);
    double sum = 0.0;
    double sumSquares = 0.0;
    for (const double m : magnitudes) {
        sum += m;
        sumSquares += m * m;
    }
    const double average = sum / static_cast<double>(n);
    const double variance = std::max(0.0, sumSquares / static_cast<double>(n) - average * average);
    std::nth_element(magnitudes.begin(), magnitudes.begin() + static_cast<std::ptrdiff_t>(n / 2),
                     magnitudes.end());
    out.medianMagnitude = magnitudes[n / 2];
    out.spread = out.medianMagnitude > 0.0 ? std::sqrt(variance) / out.medianMagnitude : 0.0;
    return out;
}

std::optional<bool> plausibleMagnitude(Sensor sensor, const std::string& unit, double magnitude) {
    for (const MagnitudeUnit& m : kMagnitudeUnits) {
        if (m.sensor == sensor && m.unit == unit) {
            return magnitude >= kLowMargin * m.low && magnitude <= kHighMargin * m.high;
        }
    }
    return std::nullopt;
}

std::optional<std::string> unitForMagnitude(Sensor sensor, double magnitude) {
    for (const MagnitudeUnit& m : kMagnitudeUnits) {
        if (m.sensor == sensor && magnitude >= kLowMargin * m.low &&
            magnitude <= kHighMargin * m.high) {
            return std::string(m.unit);
        }
    }
    return std::nullopt;
}

std::vector<double> leadingValues(const Channel& channel, std::size_t n) {
    if (channel.values) {
        const std::size_t count = std::min(n, channel.values->size());
        return {channel.values->begin(),
                channel.values->begin() + static_cast<std::ptrdiff_t>(count)};
    }
    if (!channel.store || channel.column < 0) {
        return {};
    }
    std::vector<double> out(std::min<std::size_t>(n, channel.store->rows()));
    channel.store->read(static_cast<std::size_t>(channel.column), 0, std::span<double>(out));
    for (double& v : out) {
        v *= channel.scale;
    }
    return out;
}

std::vector<UnitSuggestion> checkUnits(const DataSet& set) {
    struct Triple {
        std::vector<std::string> axes;
        std::string unit;
        TripleStatistics stats;
    };
    // The first three channels of a sensor, when they share a unit.
    const auto triple = [&](Sensor sensor) -> std::optional<Triple> {
        std::vector<const Channel*> axes;
        for (const Channel& c : set.channels) {
            if (c.sensor == sensor && axes.size() < 3) {
                axes.push_back(&c);
            }
        }
        if (axes.size() < 3 || axes[0]->unit != axes[1]->unit || axes[0]->unit != axes[2]->unit) {
            return std::nullopt;
        }
        Triple t;
        std::vector<double> v[3];
        for (std::size_t k = 0; k < 3; ++k) {
            t.axes.push_back(axes[k]->name);
            v[k] = leadingValues(*axes[k], kPlausibilityRows);
        }
        t.unit = axes[0]->unit;
        t.stats = tripleStatistics(v[0], v[1], v[2]);
        return t;
    };
    std::vector<UnitSuggestion> out;
    const std::optional<Triple> accel = triple(Sensor::Accelerometer);
    if (accel && plausibleMagnitude(Sensor::Accelerometer, accel->unit,
                                    accel->stats.medianMagnitude) == false) {
        if (const auto u = unitForMagnitude(Sensor::Accelerometer, accel->stats.medianMagnitude)) {
            out.push_back(suggestion(set, Sensor::Accelerometer, accel->axes, accel->unit,
                                     accel->stats.medianMagnitude, *u,
                                     "read a median |a| of " +
                                         figure(accel->stats.medianMagnitude) + " " + accel->unit +
                                         " where 1 g is expected"));
        }
    }
    if (const std::optional<Triple> mag = triple(Sensor::Magnetometer);
        mag &&
        plausibleMagnitude(Sensor::Magnetometer, mag->unit, mag->stats.medianMagnitude) == false) {
        if (const auto u = unitForMagnitude(Sensor::Magnetometer, mag->stats.medianMagnitude)) {
            out.push_back(suggestion(set, Sensor::Magnetometer, mag->axes, mag->unit,
                                     mag->stats.medianMagnitude, *u,
                                     "read a median |B| of " + figure(mag->stats.medianMagnitude) +
                                         " " + mag->unit + " where the earth's field is 25-65 uT"));
        }
    }
    // A gyroscope's magnitude says nothing unless the board is known to be at rest.
    const bool atRest = accel && accel->stats.spread < kRestSpread;
    const std::optional<Triple> gyro = atRest ? triple(Sensor::Gyroscope) : std::nullopt;
    if (gyro) {
        const double bias = gyro->stats.meanMagnitude;
        const std::string why = "read a mean |w| of " + figure(bias) + " " + gyro->unit +
                                " with the accelerometer at rest, where a gyroscope reads its "
                                "bias";
        if (gyro->unit == "rad/s" && bias > 1.0) {
            out.push_back(
                suggestion(set, Sensor::Gyroscope, gyro->axes, gyro->unit, bias, "deg/s", why));
        } else if (gyro->unit == "deg/s" && bias > kRadianInDegrees) {
            UnitSuggestion s =
                suggestion(set, Sensor::Gyroscope, gyro->axes, gyro->unit, bias, "deg/s", why);
            s.looksLike = "deg/s converted as if rad/s";
            s.factor = 1.0 / kRadianInDegrees;
            s.message = set.source + ": " + joined(gyro->axes) + " " + why +
                        ": the values look 57.3 times too large (deg/s converted as if rad/s)";
            out.push_back(std::move(s));
        }
    }
    return out;
}

DataSet applySuggestion(const DataSet& set, const UnitSuggestion& suggestion) {
    DataSet out = set;
    for (Channel& c : out.channels) {
        if (std::find(suggestion.channels.begin(), suggestion.channels.end(), c.name) ==
            suggestion.channels.end()) {
            continue;
        }
        c.unit = suggestion.suggestedUnit;
        c.unitOrigin = "unit check: the values looked like " + suggestion.looksLike;
        if (suggestion.factor == 1.0) {
            continue;
        }
        if (c.store) {
            c.scale *= suggestion.factor;
        } else if (c.values) {
            auto values = std::make_shared<std::vector<double>>(*c.values);
            for (double& v : *values) {
                v *= suggestion.factor;
            }
            c.values = std::move(values);
        }
    }
    return out;
}

} // namespace imutester::analysis
