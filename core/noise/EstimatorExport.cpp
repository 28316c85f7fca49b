#include "noise/EstimatorExport.h"

#include "io/JsonWriter.h"

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace imutester::noise {
namespace {

// The first line OpenCV's FileStorage (OpenVINS, VINS, ORB-SLAM3) reads a YAML file by.
const std::string kOpenCvYaml = "%YAML:1.0\n";

std::string n(double v) {
    return io::JsonWriter::number(v);
}

// The comment every format starts with (YAML and OpenCV's FileStorage both take '#').
std::string header(std::string_view format, const KalibrParameters& p, const ExportSource& s) {
    std::string t = "# IMU noise for ";
    t += format;
    t += " from imutester-cli fit (IEEE Std 952 model), continuous-time densities in SI\n";
    t += "# source: " + s.file + "\n# date: " + s.date + "\n# axes: ";
    t += axisReductionName(s.axes);
    t += "\n# inflation: " + n(s.inflate) +
         (s.inflate == 1.0 ? " (values as fitted)\n" : " (every value multiplied by it)\n");
    for (const std::string& note : p.notes) {
        t += "# " + note + "\n";
    }
    return t;
}

std::string identity(const char* key) {
    std::string t = "  ";
    t += key;
    t += ":\n";
    for (int r = 0; r < 3; ++r) {
        t += "    - [";
        for (int c = 0; c < 3; ++c) {
            t += (r == c ? "1.0" : "0.0");
            t += c < 2 ? ", " : "]\n";
        }
    }
    return t;
}

// OpenVINS' ov_msckf config (kalibr_imu_chain.yaml of its euroc_mav example): Kalibr's keys under
// imu0, the IMU-to-body transform and the intrinsics of its "kalibr" model as identities.
std::string openVins(const KalibrParameters& p) {
    std::string t = "\nimu0:\n  T_i_b:\n";
    for (int r = 0; r < 4; ++r) {
        t += "    - [";
        for (int c = 0; c < 4; ++c) {
            t += (r == c ? "1.0" : "0.0");
            t += c < 3 ? ", " : "]\n";
        }
    }
    t += "  accelerometer_noise_density: " + n(p.accelerometerNoiseDensity) +
         "  # [ m / s^2 / sqrt(Hz) ]\n";
    t += "  accelerometer_random_walk: " + n(p.accelerometerRandomWalk) +
         "  # [ m / s^3 / sqrt(Hz) ]\n";
    t +=
        "  gyroscope_noise_density: " + n(p.gyroscopeNoiseDensity) + "  # [ rad / s / sqrt(Hz) ]\n";
    t += "  gyroscope_random_walk: " + n(p.gyroscopeRandomWalk) + "  # [ rad / s^2 / sqrt(Hz) ]\n";
    t += "  rostopic: " + p.rostopic + "\n  time_offset: 0.0\n  update_rate: " + n(p.updateRateHz) +
         "\n  model: \"kalibr\"\n";
    t += identity("Tw") + identity("R_IMUtoGYRO") + identity("Ta") + identity("R_IMUtoACC") +
         identity("Tg");
    return t;
}

std::string vins(const KalibrParameters& p) {
    std::string t;
    t += "acc_n: " + n(p.accelerometerNoiseDensity) + "   # accelerometer noise, m/s^2/sqrt(Hz)\n";
    t += "gyr_n: " + n(p.gyroscopeNoiseDensity) + "   # gyroscope noise, rad/s/sqrt(Hz)\n";
    t += "acc_w: " + n(p.accelerometerRandomWalk) +
         "   # accelerometer bias random walk, m/s^3/sqrt(Hz)\n";
    t += "gyr_w: " + n(p.gyroscopeRandomWalk) +
         "   # gyroscope bias random walk, rad/s^2/sqrt(Hz)\n";
    return t;
}

std::string orbSlam3(const KalibrParameters& p) {
    std::string t;
    t += "IMU.NoiseGyro: " + n(p.gyroscopeNoiseDensity) + "   # rad/s/sqrt(Hz)\n";
    t += "IMU.NoiseAcc: " + n(p.accelerometerNoiseDensity) + "   # m/s^2/sqrt(Hz)\n";
    t += "IMU.GyroWalk: " + n(p.gyroscopeRandomWalk) + "   # rad/s^2/sqrt(Hz)\n";
    t += "IMU.AccWalk: " + n(p.accelerometerRandomWalk) + "   # m/s^3/sqrt(Hz)\n";
    t += "IMU.Frequency: " + n(p.updateRateHz) + "   # Hz\n";
    return t;
}

} // namespace

std::optional<ExportFormat> parseExportFormat(std::string_view name) noexcept {
    if (name == "kalibr") {
        return ExportFormat::Kalibr;
    }
    if (name == "openvins") {
        return ExportFormat::OpenVins;
    }
    if (name == "vins") {
        return ExportFormat::Vins;
    }
    if (name == "orbslam3") {
        return ExportFormat::OrbSlam3;
    }
    return std::nullopt;
}

std::string_view axisReductionName(AxisReduction r) noexcept {
    constexpr std::string_view names[] = {"worst", "mean", "x", "y", "z"};
    return names[static_cast<int>(r)];
}

std::optional<AxisReduction> parseAxisReduction(std::string_view name) noexcept {
    for (AxisReduction r : {AxisReduction::Worst, AxisReduction::Mean, AxisReduction::X,
                            AxisReduction::Y, AxisReduction::Z}) {
        if (axisReductionName(r) == name) {
            return r;
        }
    }
    return std::nullopt;
}

KalibrParameters reduceAxes(const std::vector<AxisFit>& gyro, const std::vector<AxisFit>& accel,
                            AxisReduction reduction, double updateRateHz) {
    if (gyro.empty() || accel.empty()) {
        throw std::invalid_argument("reduceAxes: a gyroscope and an accelerometer axis at least");
    }
    const auto pick = [reduction](const std::vector<AxisFit>& axes) -> std::vector<const AxisFit*> {
        std::vector<const AxisFit*> chosen;
        for (const AxisFit& a : axes) {
            const char last =
                a.channel.empty()
                    ? '\0'
                    : static_cast<char>(std::tolower(static_cast<unsigned char>(a.channel.back())));
            const bool one = reduction == AxisReduction::X || reduction == AxisReduction::Y ||
                             reduction == AxisReduction::Z;
            if (!one || axisReductionName(reduction).front() == last) {
                chosen.push_back(&a);
            }
        }
        if (chosen.empty()) {
            throw std::invalid_argument("no " + std::string(axisReductionName(reduction)) +
                                        " axis among the channels");
        }
        return chosen;
    };
    const std::vector<const AxisFit*> g = pick(gyro);
    const std::vector<const AxisFit*> a = pick(accel);
    KalibrParameters out;
    out.updateRateHz = updateRateHz;
    const std::size_t count = std::max(g.size(), a.size());
    for (std::size_t i = 0; i < count; ++i) {
        const AxisFit& gi = *g[std::min(i, g.size() - 1)];
        const AxisFit& ai = *a[std::min(i, a.size() - 1)];
        KalibrParameters p = kalibrParameters(gi.fit, gi.unit, ai.fit, ai.unit, updateRateHz);
        const auto fold = [&](double& into, double v) {
            into = reduction == AxisReduction::Mean ? into + v / static_cast<double>(count)
                                                    : std::max(into, v);
        };
        fold(out.gyroscopeNoiseDensity, p.gyroscopeNoiseDensity);
        fold(out.gyroscopeRandomWalk, p.gyroscopeRandomWalk);
        fold(out.accelerometerNoiseDensity, p.accelerometerNoiseDensity);
        fold(out.accelerometerRandomWalk, p.accelerometerRandomWalk);
        for (const std::string& note : p.notes) {
            const std::string line =
                note + " (" + (note.rfind("gyro", 0) == 0 ? gi.channel : ai.channel) + ")";
            out.notes.push_back(line);
        }
    }
    return out;
}

std::string formatExport(ExportFormat format, KalibrParameters p, const ExportSource& source) {
    if (!(source.inflate > 0.0)) {
        throw std::invalid_argument("formatExport: the inflation must be positive");
    }
    p.gyroscopeNoiseDensity *= source.inflate;
    p.gyroscopeRandomWalk *= source.inflate;
    p.accelerometerNoiseDensity *= source.inflate;
    p.accelerometerRandomWalk *= source.inflate;
    switch (format) {
    case ExportFormat::Kalibr: {
        KalibrParameters noNotes = p;
        noNotes.notes.clear(); // written once, in the header
        return header("Kalibr imu.yaml", p, source) + formatKalibrYaml(noNotes);
    }
    // The three read their configuration with OpenCV's FileStorage, which wants "%YAML:1.0" as
    // the file's first line.
    case ExportFormat::OpenVins:
        return kOpenCvYaml + header("OpenVINS kalibr_imu_chain.yaml", p, source) + openVins(p);
    case ExportFormat::Vins:
        return kOpenCvYaml + header("VINS-Mono / VINS-Fusion", p, source) + vins(p);
    case ExportFormat::OrbSlam3:
        break;
    }
    return kOpenCvYaml + header("ORB-SLAM3", p, source) + orbSlam3(p);
}

} // namespace imutester::noise
