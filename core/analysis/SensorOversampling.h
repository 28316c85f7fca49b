#pragma once

#include "analysis/AllanSettings.h"
#include "analysis/DataSet.h"

#include "allan/Deviation.h"

#include <span>
#include <string>
#include <vector>

namespace imutester::analysis {

// What the repeat statistics say about one sensor, ready to be shown: the verdict, the words of
// the banner, and the two overlays (the repaired curve and the held-white-noise model) for each
// of the sensor's channels. Computed on a worker thread.
struct SensorOversampling {
    Sensor sensor = Sensor::Other;
    std::string label; // what the banner calls it when not a known sensor: the channel's name
    bool determined = false;
    bool oversampled = false;
    double repeatFraction = 0.0; // readings equal to their predecessor on every axis
    double pollingRateHz = 0.0;
    double refreshRateHz = 0.0;
    double refreshRatio = 1.0;
    std::string note; // why no verdict, when !determined
    struct Overlay {
        std::string channel;
        std::string unit;
        allan::DeviationResult repaired; // repeats removed, at the longer sample period
        std::vector<double> modelTau;    // the analytic model at the curve's factors
        std::vector<double> modelDev;
    };
    std::vector<Overlay> overlays;

    // "Magnetometer: 80 % of readings repeat the previous one; it refreshes at about 15 Hz while
    // polled at 75 Hz. Its Allan plot is not applicable." ("x: ..." for a channel named x.)
    [[nodiscard]] std::string message() const;
};

// Analyses the three axes of one sensor (names and units given per axis). tau0 is the polling
// period; times (may be empty) the device time of each sample in seconds.
[[nodiscard]] SensorOversampling
analyseSensor(Sensor sensor, std::span<const std::span<const double>> axes,
              std::span<const std::string> names, std::span<const std::string> units, double tau0,
              std::span<const double> times, const AllanSettings& settings);

} // namespace imutester::analysis
