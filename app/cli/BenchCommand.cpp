// imutester-cli bench: times the engine function that `adev` calls, on white-noise rate samples
// generated in memory beforehand.
#include "CliSupport.h"
#include "Command.h"

#include "allan/Deviation.h"
#include "io/InputError.h"
#include "io/JsonWriter.h"

#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <ostream>
#include <random>

namespace imutester::cli {
namespace {

constexpr const char* kSynopsis =
    "bench --samples N [--stat S] [--taus GRID] [--confidence P|0] [--threads K] [--repeat R] "
    "[--offset X] [--sigma S] [--format json]";

// Gaussian samples from a 64-bit generator and Box-Muller: reproducible on every platform.
std::vector<double> generateWhite(std::size_t n, double sigma, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::vector<double> v(n);
    constexpr double kScale = 1.0 / 9007199254740992.0; // 2^-53
    for (std::size_t i = 0; i < n; i += 2) {
        const double u1 = (static_cast<double>(rng() >> 11) + 0.5) * kScale;
        const double u2 = static_cast<double>(rng() >> 11) * kScale;
        const double r = sigma * std::sqrt(-2.0 * std::log(u1));
        v[i] = r * std::cos(2.0 * M_PI * u2);
        if (i + 1 < n) {
            v[i + 1] = r * std::sin(2.0 * M_PI * u2);
        }
    }
    return v;
}

double seconds(std::chrono::steady_clock::duration d) {
    return std::chrono::duration<double>(d).count();
}

// The process's CPU time and involuntary context switches (getrusage): a run whose CPU time is
// well below threads x wall time, with many switches, waited for cores that others held.
struct CpuUse {
    double seconds = 0.0;
    long preempted = 0;
    CpuUse operator-(const CpuUse& o) const {
        return {seconds - o.seconds, preempted - o.preempted};
    }
};

CpuUse cpuUse() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    const auto time = [](const timeval& t) {
        return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
    };
    return {time(u.ru_utime) + time(u.ru_stime), u.ru_nivcsw};
}

// One streaming read of n + 1 doubles: the yardstick for one averaging factor's pass.
double streamReadSeconds(const allan::PhaseSeries& series, double& sink) {
    const auto start = std::chrono::steady_clock::now();
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    const std::span<const double> x = series.x();
    std::size_t i = 0;
    for (; i + 4 <= x.size(); i += 4) {
        s0 += x[i];
        s1 += x[i + 1];
        s2 += x[i + 2];
        s3 += x[i + 3];
    }
    sink = s0 + s1 + s2 + s3;
    return seconds(std::chrono::steady_clock::now() - start);
}

int run(CommandContext& context) {
    ArgParser args("bench",
                   {{"samples", true, "N", "number of rate samples (required)"},
                    {"stat", true, "NAME", "statistic (default oadev)"},
                    {"taus", true, "GRID", "averaging grid (default octave)"},
                    {"confidence", true, "P", "interval probability, 0 for none (default 0.683)"},
                    {"threads", true, "K", "worker threads (default: all cores)"},
                    {"repeat", true, "R", "timed runs; the fastest is reported (default 3)"},
                    {"sigma", true, "S", "noise deviation per sample (default 1)"},
                    {"offset", true, "X", "also check accuracy with this offset added"},
                    {"seed", true, "K", "generator seed (default 1)"},
                    {"format", true, "json", "output format (json only)"},
                    {"help", false, "", "show this help"}});
    args.parse(context.args);
    if (printHelpIfAsked(args, kSynopsis, context.out)) {
        return kExitOk;
    }
    (void)args.choiceOr("format", {"json"}, "json");
    const std::int64_t samples = args.integer("samples").value_or(0);
    if (samples < 3 || samples > 2'000'000'000) {
        throw io::InputError("--samples must be between 3 and 2e9");
    }
    const std::int64_t repeat = args.integerOr("repeat", 3);
    if (repeat < 1 || repeat > 1000) {
        throw io::InputError("--repeat must be between 1 and 1000");
    }
    allan::DeviationOptions options;
    options.statistic = *allan::parseStatistic(args.choiceOr(
        "stat", {"adev", "oadev", "mdev", "tdev", "hdev", "ohdev", "totdev"}, "oadev"));
    options.confidence = args.numberOr("confidence", 0.683);
    if (options.confidence < 0.0 || options.confidence >= 1.0) {
        throw io::InputError("--confidence must be 0 (none) or between 0 and 1");
    }
    const std::int64_t threads = args.integerOr("threads", 0);
    if (threads < 0 || threads > 64) {
        throw io::InputError("--threads must be between 0 (all cores) and 64");
    }
    options.threads = static_cast<unsigned>(threads);
    const allan::AveragingGrid grid = allan::parseAveragingGrid(args.valueOr("taus", "octave"));
    const double sigma = args.positiveNumberOr("sigma", 1.0);

    std::vector<double> y = generateWhite(static_cast<std::size_t>(samples), sigma,
                                          static_cast<std::uint64_t>(args.integerOr("seed", 1)));
    double best = 1e300;
    CpuUse bestCpu;
    allan::DeviationResult result;
    for (std::int64_t r = 0; r < repeat; ++r) {
        const CpuUse before = cpuUse();
        const auto start = std::chrono::steady_clock::now();
        result = allan::computeDeviation(y, allan::DataKind::Rate, 1.0, grid, options);
        const double wall = seconds(std::chrono::steady_clock::now() - start);
        if (wall < best) {
            best = wall;
            bestCpu = cpuUse() - before;
        }
    }
    double sink = 0.0;
    double readSeconds = 1e300;
    {
        const allan::PhaseSeries series = allan::PhaseSeries::fromRate(y, 1.0);
        for (int r = 0; r < 3; ++r) {
            readSeconds = std::min(readSeconds, streamReadSeconds(series, sink));
        }
    }

    double worstOffsetError = -1.0;
    const auto offset = args.number("offset");
    if (offset) {
        allan::DeviationOptions plain = options;
        plain.confidence = 0.0;
        const allan::DeviationResult reference =
            allan::computeDeviation(y, allan::DataKind::Rate, 1.0, grid, plain);
        for (double& v : y) {
            v += *offset;
        }
        const allan::DeviationResult shifted =
            allan::computeDeviation(y, allan::DataKind::Rate, 1.0, grid, plain);
        worstOffsetError = 0.0;
        for (std::size_t i = 0; i < reference.points.size(); ++i) {
            worstOffsetError = std::max(worstOffsetError,
                                        std::fabs(shifted.points[i].dev - reference.points[i].dev) /
                                            reference.points[i].dev);
        }
    }

    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const double peakBytes = static_cast<double>(usage.ru_maxrss) * 1024.0;
    const double taus = static_cast<double>(result.points.size());

    io::JsonWriter json;
    json.beginObject()
        .field("samples", samples)
        .field("stat", allan::statisticName(options.statistic))
        .field("grid", allan::averagingGridName(grid))
        .field("taus", result.points.size())
        .field("seconds", best)
        .field("cpu_seconds", bestCpu.seconds)
        .field("preemptions", static_cast<std::int64_t>(bestCpu.preempted))
        .field("samples_per_second", static_cast<double>(samples) / best)
        .field("seconds_per_factor", best / taus)
        .field("stream_read_seconds", readSeconds)
        .field("factor_over_read", best / taus / readSeconds)
        .field("peak_rss_bytes", peakBytes)
        .field("bytes_per_sample", peakBytes / static_cast<double>(samples));
    if (offset) {
        json.field("offset", *offset).field("offset_max_relative_difference", worstOffsetError);
    }
    json.endObject();
    context.out << json.str() << '\n';
    if (sink == 12345.678) { // keeps the timed read from being optimised away
        context.err << ' ';
    }
    return kExitOk;
}

const bool registered =
    registerCommand({"bench", kSynopsis, "time the Allan engine on generated data", &run});

} // namespace
} // namespace imutester::cli
