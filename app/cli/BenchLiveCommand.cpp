// imutester-cli bench-live: the live engine's cost per sample (streaming::RunningDeviation on a
// store column, as the window's live analysis runs it), for several statistics on the same
// samples. A benchmark, not a test: the figures go to docs/benchmarks.md (issue #14: MDEV and
// TDEV live at OADEV's cost per sample).
#include "CliSupport.h"
#include "Command.h"

#include "allan/AveragingGrid.h"
#include "allan/Statistic.h"
#include "cli/ArgParser.h"
#include "io/InputError.h"
#include "io/JsonWriter.h"
#include "store/SampleStore.h"
#include "streaming/RunningDeviation.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <ostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace imutester::cli {
namespace {

const char* const kSynopsis =
    "bench-live --samples N [--stats oadev,mdev,tdev] [--taus GRID] [--refresh ROWS] "
    "[--format json]";

int run(CommandContext& context) {
    ArgParser args(
        "bench-live",
        {{"samples", true, "N", "int32 counts written to the store (required)"},
         {"stats", true, "LIST", "statistics, comma-separated (default oadev,mdev,tdev)"},
         {"taus", true, "GRID", "averaging grid (default octave)"},
         {"refresh", true, "ROWS", "rows per refresh, with a result each (default 1000)"},
         {"format", true, "json", "output format (json only)"},
         {"help", false, "", "show this help"}});
    args.parse(context.args);
    if (printHelpIfAsked(args, kSynopsis, context.out)) {
        return kExitOk;
    }
    (void)args.choiceOr("format", {"json"}, "json");
    const std::int64_t samples = args.integer("samples").value_or(0);
    if (samples < 1000 || samples > 2'000'000'000) {
        throw io::InputError("--samples must be between 1000 and 2e9");
    }
    const std::int64_t refresh = args.integerOr("refresh", 1000);
    if (refresh < 1 || refresh > samples) {
        throw io::InputError("--refresh must be between 1 and --samples");
    }
    std::vector<allan::Statistic> stats;
    std::stringstream list(args.valueOr("stats", "oadev,mdev,tdev"));
    for (std::string name; std::getline(list, name, ',');) {
        const auto s = allan::parseStatistic(name);
        if (!s) {
            throw io::InputError("--stats: unknown statistic '" + name + "'");
        }
        stats.push_back(*s);
    }
    const allan::AveragingGrid grid = allan::parseAveragingGrid(args.valueOr("taus", "octave"));

    // A gyroscope's counts at 1 kHz: white noise about a bias, with a slow walk.
    const std::string folder = (std::filesystem::temp_directory_path() /
                                ("imutester-bench-live-" + std::to_string(::getpid())))
                                   .string();
    std::filesystem::remove_all(folder);
    struct Cleanup {
        std::string folder;
        ~Cleanup() {
            std::error_code ec;
            std::filesystem::remove_all(folder, ec);
        }
    } cleanup{folder};
    std::shared_ptr<const store::SampleStore> store;
    {
        store::StoreWriter writer(folder, {{"gx", store::ValueType::Int32}}, 1 << 16);
        std::mt19937_64 rng(1);
        std::normal_distribution<double> normal(0.0, 1.0);
        double walk = 0.0;
        for (std::int64_t i = 0; i < samples; ++i) {
            walk += 0.01 * normal(rng);
            writer.put(0,
                       static_cast<std::int64_t>(std::lround(812.0 + 20.0 * normal(rng) + walk)));
            writer.endRow();
        }
        writer.finish();
        store = writer.store();
    }

    io::JsonWriter json;
    json.beginObject()
        .field("samples", samples)
        .field("grid", allan::averagingGridName(grid))
        .field("refresh_rows", refresh);
    json.key("stats").beginArray();
    double firstPerSample = 0.0;
    for (const allan::Statistic s : stats) {
        streaming::RunningDeviation running(s, grid, 0.001, store, 0);
        std::size_t taus = 0;
        const auto start = std::chrono::steady_clock::now();
        for (std::int64_t at = 0; at < samples;) {
            at = std::min(samples, at + refresh);
            running.advanceTo(static_cast<std::size_t>(at));
            taus = running.result().points.size();
        }
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const double perSample = seconds / static_cast<double>(samples);
        if (firstPerSample == 0.0) {
            firstPerSample = perSample;
        }
        json.beginObject()
            .field("stat", allan::statisticName(s))
            .field("taus", taus)
            .field("seconds", seconds)
            .field("ns_per_sample", 1e9 * perSample)
            .field("relative_to_first", perSample / firstPerSample)
            .field("memory_bytes", running.memoryBytes())
            .endObject();
    }
    json.endArray().endObject();
    context.out << json.str() << '\n';
    return kExitOk;
}

const bool registered = registerCommand(
    {"bench-live", kSynopsis, "time the live engine per sample on a store column", &run});

} // namespace
} // namespace imutester::cli
