// imutester-cli simulate white: white Gaussian noise, optionally held for several polls (a
// sensor polled faster than it refreshes) and quantised: the seed paper's Fig. 3 series.
#include "CliSupport.h"
#include "Simulations.h"

#include "io/InputError.h"
#include "io/JsonWriter.h"
#include "oversampling/HeldNoiseSimulator.h"

#include <cmath>
#include <ostream>
#include <stdexcept>

namespace imutester::cli {
namespace {

constexpr const char* kSynopsis =
    "simulate white --samples N [--sigma S | --power-db P] [--repeat R | --ratio X] "
    "[--phase P] [--quantum Q] [--offset O] [--axes A] [--seed K] [--rate HZ] [--output F]";

// Memory guard: the series and its text (about 20 bytes a value) are built in memory before
// they are written.
constexpr std::int64_t kMaxValues = 50'000'000;

std::vector<std::string> axisNames(std::size_t axes) {
    if (axes == 1) {
        return {"x"};
    }
    if (axes == 3) {
        return {"x", "y", "z"};
    }
    std::vector<std::string> names;
    for (std::size_t a = 0; a < axes; ++a) {
        std::string name = "a";
        name += std::to_string(a + 1);
        names.push_back(name);
    }
    return names;
}

int runSimulateWhite(CommandContext& context, const std::vector<std::string>& argv) {
    ArgParser args("simulate white",
                   {{"samples", true, "N", "polled samples per axis (required)"},
                    {"sigma", true, "S", "standard deviation of a fresh reading (default 1)"},
                    {"power-db", true, "P", "noise power in dB instead: variance 10^(P/10)"},
                    {"repeat", true, "R", "each fresh reading polled R times (integer)"},
                    {"ratio", true, "X", "polls per refresh, any real X >= 1 (default 1)"},
                    {"phase", true, "P", "polls already spent in the first hold (default 0)"},
                    {"quantum", true, "Q", "round readings to multiples of Q (default: none)"},
                    {"offset", true, "O", "constant level added before rounding (default 0)"},
                    {"axes", true, "A", "axes refreshed together (default 1)"},
                    {"seed", true, "K", "random seed (default 1)"},
                    {"rate", true, "HZ", "polling rate: adds seq and t_us columns and rate_hz"},
                    {"output", true, "F", "write to F instead of standard output"},
                    {"help", false, "", "show this help"}});
    args.parse(argv);
    if (printHelpIfAsked(args, kSynopsis, context.out)) {
        return kExitOk;
    }
    if (!args.positional().empty()) {
        throw io::InputError("simulate white takes no positional argument, got '" +
                             args.positional().front() + "'");
    }
    if (!args.has("samples")) {
        throw io::InputError("simulate white needs --samples N");
    }
    if (args.has("sigma") && args.has("power-db")) {
        throw io::InputError("give either --sigma or --power-db, not both");
    }
    if (args.has("repeat") && args.has("ratio")) {
        throw io::InputError("give either --repeat or --ratio, not both");
    }
    oversampling::HeldNoiseSettings s;
    const std::int64_t samples = args.integerOr("samples", 0);
    const std::int64_t axes = args.integerOr("axes", 1);
    if (axes < 1 || axes > 64) {
        throw io::InputError("--axes must be between 1 and 64");
    }
    if (samples < 1 || samples > kMaxValues / axes) {
        throw io::InputError("--samples must be between 1 and " +
                             std::to_string(kMaxValues / axes) + " for " + std::to_string(axes) +
                             " axes");
    }
    s.samples = static_cast<std::size_t>(samples);
    s.axes = static_cast<std::size_t>(axes);
    if (args.has("power-db")) {
        const double db = args.numberOr("power-db", 0.0);
        if (db < -300.0 || db > 300.0) {
            throw io::InputError("--power-db must be between -300 and 300");
        }
        s.sigma = std::sqrt(std::pow(10.0, db / 10.0));
    } else {
        s.sigma = args.numberOr("sigma", 1.0);
        if (s.sigma < 0.0) {
            throw io::InputError("--sigma must be >= 0");
        }
    }
    if (args.has("repeat")) {
        const std::int64_t r = args.integerOr("repeat", 1);
        if (r < 1) {
            throw io::InputError("--repeat must be a whole number >= 1");
        }
        s.ratio = static_cast<double>(r);
    } else {
        s.ratio = args.numberOr("ratio", 1.0);
        if (s.ratio < 1.0 || s.ratio > 1e9) {
            throw io::InputError("--ratio must be between 1 and 1e9");
        }
    }
    s.phase = args.numberOr("phase", 0.0);
    if (s.phase < 0.0 || s.phase >= s.ratio) {
        throw io::InputError("--phase must lie in [0, ratio)");
    }
    s.quantum = args.numberOr("quantum", 0.0);
    if (s.quantum < 0.0) {
        throw io::InputError("--quantum must be >= 0 (0: no rounding)");
    }
    s.offset = args.numberOr("offset", 0.0);
    const std::int64_t seed = args.integerOr("seed", 1);
    if (seed < 0) {
        throw io::InputError("--seed must be >= 0");
    }
    s.seed = static_cast<std::uint64_t>(seed);
    const bool timed = args.has("rate");
    const double rate = timed ? args.positiveNumberOr("rate", 1.0) : 0.0;

    const auto data = oversampling::simulateHeldWhiteNoise(s);
    const auto names = axisNames(s.axes);
    std::string text =
        "# simulate white: samples " + std::to_string(s.samples) + ", sigma " +
        io::JsonWriter::number(s.sigma) + ", ratio " + io::JsonWriter::number(s.ratio) +
        ", phase " + io::JsonWriter::number(s.phase) + ", quantum " +
        io::JsonWriter::number(s.quantum) + ", offset " + io::JsonWriter::number(s.offset) +
        ", axes " + std::to_string(s.axes) + ", seed " + std::to_string(s.seed) + "\n";
    emit(args, context.out, simulatedTable(std::move(text), names, data, rate));
    return kExitOk;
}

const bool registered = registerSimulation(
    {"white", kSynopsis, "white noise, held for --repeat/--ratio polls, quantised",
     &runSimulateWhite});

} // namespace
} // namespace imutester::cli
