// imutester-cli simulate imu: rate-sensor noise with given IEEE Std 952 coefficients (the
// simulator that checks `fit`), reproducible by seed.
#include "CliSupport.h"
#include "Simulations.h"

#include "io/InputError.h"
#include "io/JsonWriter.h"
#include "noise/ImuNoiseSimulator.h"
#include "noise/NoiseUnits.h"

#include <cmath>
#include <ostream>

namespace imutester::cli {
namespace {

constexpr const char* kSynopsis =
    "simulate imu --samples N --rate HZ [--N x] [--B x] [--K x] [--Q x] [--R x] [--bias x] "
    "[--sensor gyro|accel|mag] [--seed K] [--output F]";

// Memory guard: the series is built in memory before it is written.
constexpr std::int64_t kMaxSamples = 100'000'000;

double coefficient(const ArgParser& args, const char* name) {
    const double v = args.numberOr(name, 0.0);
    if (v < 0.0) {
        throw io::InputError(std::string("--") + name + " must be >= 0");
    }
    return v;
}

int runSimulateImu(CommandContext& context, const std::vector<std::string>& argv) {
    ArgParser args(
        "simulate imu",
        {{"samples", true, "N", "number of samples (required)"},
         {"rate", true, "HZ", "sample rate (required)"},
         {"N", true, "x", "white rate noise density, u/sqrt(Hz) (angle/velocity random walk)"},
         {"B", true, "x", "bias instability, u (flicker floor 0.664 B)"},
         {"K", true, "x", "rate random walk, u/sqrt(s)"},
         {"Q", true, "x", "quantisation noise, u*s"},
         {"R", true, "x", "rate ramp, u/s"},
         {"bias", true, "x", "constant offset, u (default 0)"},
         {"sensor", true, "gyro|accel|mag",
          "names the column gx, ax or mx (default gyro); u is "
          "then deg/s, g or gauss"},
         {"seed", true, "K", "random seed (default 1)"},
         {"output", true, "F", "write to F instead of standard output"},
         {"help", false, "", "show this help"}});
    args.parse(argv);
    if (printHelpIfAsked(args, kSynopsis, context.out)) {
        return kExitOk;
    }
    if (!args.positional().empty()) {
        throw io::InputError("simulate imu takes no positional argument, got '" +
                             args.positional().front() + "'");
    }
    if (!args.has("samples") || !args.has("rate")) {
        throw io::InputError("simulate imu needs --samples N and --rate HZ");
    }
    const std::int64_t samples = args.integerOr("samples", 0);
    if (samples < 1 || samples > kMaxSamples) {
        throw io::InputError("--samples must be between 1 and " + std::to_string(kMaxSamples));
    }
    const double rate = args.positiveNumberOr("rate", 1.0);
    noise::NoiseCoefficients c;
    c.N = coefficient(args, "N");
    c.B = coefficient(args, "B");
    c.K = coefficient(args, "K");
    c.Q = coefficient(args, "Q");
    c.R = coefficient(args, "R");
    noise::SimulatorOptions options;
    options.bias = args.numberOr("bias", 0.0);
    const std::int64_t seed = args.integerOr("seed", 1);
    if (seed < 0) {
        throw io::InputError("--seed must be >= 0");
    }
    const noise::Sensor sensor =
        *noise::parseSensor(args.choiceOr("sensor", {"gyro", "accel", "mag"}, "gyro"));
    const char* column = sensor == noise::Sensor::Gyroscope       ? "gx"
                         : sensor == noise::Sensor::Accelerometer ? "ax"
                                                                  : "mx";
    std::vector<std::vector<double>> y;
    y.push_back(noise::simulateImuNoise(c, rate, static_cast<std::size_t>(samples),
                                        static_cast<std::uint64_t>(seed), options));

    const auto n = [](double v) { return io::JsonWriter::number(v); };
    std::string text = "# simulate imu: N " + n(c.N) + ", B " + n(c.B) + ", K " + n(c.K) + ", Q " +
                       n(c.Q) + ", R " + n(c.R) + ", bias " + n(options.bias) + ", seed " +
                       std::to_string(seed) + "\n";
    text += "# units: ";
    text += noise::rateUnitName(noise::defaultUnit(sensor));
    text += '\n';
    emit(args, context.out, simulatedTable(std::move(text), {column}, y, rate));
    return kExitOk;
}

const bool registered = registerSimulation(
    {"imu", kSynopsis, "rate-sensor noise with IEEE 952 coefficients N, B, K, Q, R",
     &runSimulateImu});

} // namespace
} // namespace imutester::cli
