// imutester-cli bench-pyramid: the memory of the time-series pyramids of one board (issue 24),
// nine axes and |B| at a given rate for a given number of simulated hours, bounded (base blocks
// derived again from the rows) or not. A benchmark, not a test: the figures go to
// docs/benchmarks.md. The rows are kept in memory here (the window keeps them in the store):
// only the pyramids' bytes are reported, with the cost of drawing the whole history.
#include "CliSupport.h"
#include "Command.h"

#include "cli/ArgParser.h"
#include "display/BlockPyramid.h"
#include "io/InputError.h"
#include "io/JsonWriter.h"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <ostream>
#include <random>
#include <string>
#include <vector>

namespace imutester::cli {
namespace {

const char* const kSynopsis =
    "bench-pyramid [--hours H] [--rate HZ] [--columns N] [--unbounded] [--format json]";

constexpr std::size_t kPixels = 2000; // buckets of a full-history drawing

// The extremes of kPixels equal buckets over rows [0, rows) of every column, as a plot of the
// whole history asks for them; returns the seconds it took.
double drawWholeHistory(const std::vector<display::BlockPyramid>& pyramids,
                        const std::vector<std::vector<float>>& rows, std::size_t count) {
    const auto start = std::chrono::steady_clock::now();
    double sink = 0.0;
    for (std::size_t c = 0; c < pyramids.size(); ++c) {
        const auto rowAt = [&](std::size_t i) { return static_cast<double>(rows[c][i]); };
        for (std::size_t b = 0; b < kPixels; ++b) {
            const std::size_t i = count * b / kPixels;
            const std::size_t j = count * (b + 1) / kPixels;
            const auto [lo, hi] = pyramids[c].range(i, j, rowAt);
            sink += hi - lo;
        }
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return std::isfinite(sink) ? seconds : -seconds;
}

int run(CommandContext& context) {
    ArgParser args("bench-pyramid",
                   {{"hours", true, "H", "simulated hours (default 2)"},
                    {"rate", true, "HZ", "rows per second (default 1000)"},
                    {"columns", true, "N", "channels (default 10: nine axes and |B|)"},
                    {"unbounded", false, "", "keep every base block (as before issue 24)"},
                    {"format", true, "json", "output format (json only)"},
                    {"help", false, "", "show this help"}});
    args.parse(context.args);
    if (printHelpIfAsked(args, kSynopsis, context.out)) {
        return kExitOk;
    }
    (void)args.choiceOr("format", {"json"}, "json");
    const double hours = args.positiveNumberOr("hours", 2.0);
    const double rate = args.positiveNumberOr("rate", 1000.0);
    const std::int64_t columns = args.integerOr("columns", 10);
    if (columns < 1 || columns > 64 || hours * rate * 3600.0 * static_cast<double>(columns) > 4e9) {
        throw io::InputError("--columns 1..64, and at most 4e9 values in all (they are in memory)");
    }
    const bool bounded = !args.has("unbounded");
    std::vector<display::BlockPyramid> pyramids(static_cast<std::size_t>(columns));
    std::vector<std::vector<float>> rows(pyramids.size());
    for (auto& p : pyramids) {
        p.setBounded(bounded);
    }
    std::mt19937_64 rng(1);
    std::normal_distribution<double> noise(0.0, 3.0);
    const auto perHour = static_cast<std::size_t>(std::llround(rate * 3600.0));
    const auto total = static_cast<std::size_t>(std::llround(hours * rate * 3600.0));
    std::vector<double> piece(1000); // a display tick's rows
    std::size_t done = 0;
    std::size_t lastBytes = 0;
    while (done < total) {
        const std::size_t n = std::min(piece.size(), total - done);
        for (std::size_t c = 0; c < pyramids.size(); ++c) {
            for (std::size_t i = 0; i < n; ++i) {
                piece[i] = std::round(noise(rng)) + static_cast<double>(c);
                rows[c].push_back(static_cast<float>(piece[i]));
            }
            pyramids[c].append(piece.data(), n);
        }
        done += n;
        if (done % perHour == 0 || done == total) {
            std::size_t bytes = 0;
            for (const auto& p : pyramids) {
                bytes += p.memoryBytes();
            }
            io::JsonWriter json;
            json.beginObject();
            json.field("hours", static_cast<double>(done) / (rate * 3600.0));
            json.field("bounded", bounded);
            json.field("pyramid_mib", static_cast<double>(bytes) / 1048576.0);
            json.field("growth_mib_last_hour", static_cast<double>(bytes - lastBytes) / 1048576.0);
            json.field("draw_whole_history_s", drawWholeHistory(pyramids, rows, done));
            json.field("draw_again_s", drawWholeHistory(pyramids, rows, done));
            json.endObject();
            context.out << json.str() << '\n' << std::flush;
            lastBytes = bytes;
        }
    }
    return kExitOk;
}

const bool registered = registerCommand(
    {"bench-pyramid", kSynopsis, "measure the time-series pyramids' memory per hour", &run});

} // namespace
} // namespace imutester::cli
