#pragma once

#include "noise/KalibrWriter.h"
#include "noise/NoiseModelFit.h"
#include "noise/NoiseUnits.h"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace imutester::noise {

// The estimators' configuration files an IMU's noise goes to (docs/noise-terms.md, "Exports").
enum class ExportFormat { Kalibr, OpenVins, Vins, OrbSlam3 };
// How the three axes of a sensor become the one figure a format takes.
enum class AxisReduction { Worst, Mean, X, Y, Z };

[[nodiscard]] std::optional<ExportFormat> parseExportFormat(std::string_view name) noexcept;
[[nodiscard]] std::optional<AxisReduction> parseAxisReduction(std::string_view name) noexcept;
[[nodiscard]] std::string_view axisReductionName(AxisReduction r) noexcept;

// One axis' fit and the rate unit it was fitted in.
struct AxisFit {
    std::string channel; // "gx"
    NoiseModelFit fit;
    RateUnit unit = RateUnit::DegPerSecond;
};

// The continuous-time figures of the gyroscope and accelerometer axes reduced to one each, in
// SI (KalibrParameters' units): worst, the largest of the axes' values; mean, their mean; x, y,
// z, the axis whose channel ends in that letter. An unresolved term counts as its 97.7 % upper
// limit (kalibrParameters). Throws std::invalid_argument for no axes or no such axis.
[[nodiscard]] KalibrParameters reduceAxes(const std::vector<AxisFit>& gyro,
                                          const std::vector<AxisFit>& accel,
                                          AxisReduction reduction, double updateRateHz);

// Where the figures came from, for the file's comment.
struct ExportSource {
    std::string file;
    std::string date; // ISO 8601
    AxisReduction axes = AxisReduction::Worst;
    double inflate = 1.0; // every noise figure multiplied by it
};

// The file of format with parameters multiplied by source.inflate, each key in the units that
// project documents: Kalibr imu.yaml, OpenVINS kalibr_imu_chain.yaml, the VINS-Mono/Fusion keys
// (acc_n, gyr_n, acc_w, gyr_w) and the ORB-SLAM3 keys (IMU.NoiseGyro, IMU.NoiseAcc,
// IMU.GyroWalk, IMU.AccWalk, IMU.Frequency); the comment names the source, date, axes and
// inflation, and every value that is a bound.
[[nodiscard]] std::string formatExport(ExportFormat format, KalibrParameters parameters,
                                       const ExportSource& source);

} // namespace imutester::noise
