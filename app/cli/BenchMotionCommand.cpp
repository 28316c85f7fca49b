// imutester-cli bench-motion: issue 26's live motion search (ui/LiveMotion) on a long history.
// A simulated board handled for 2 s every 10 minutes (1 h at 1 kHz by default) is searched as
// the window searches a live session, every 3 s of its rows with analysis::MotionTracker (the
// last minute, or back to the last search's end), and once whole as a file is: the CPU time
// of a call of each, the spans' length, and the ends found against the true ones. A benchmark,
// not a test: the figures go to docs/benchmarks.md; tst_motion asserts the same on 300 s.
#include "CliSupport.h"
#include "Command.h"

#include "analysis/Motion.h"
#include "analysis/MotionTracker.h"
#include "io/InputError.h"
#include "io/JsonWriter.h"
#include "protocol/ScaleFactors.h"
#include "sim/Board.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <ostream>

namespace imutester::cli {
namespace {

const char* const kSynopsis =
    "bench-motion [--hours H] [--rate HZ] [--interval S] [--span S] [--format json]";

// CPU seconds of this thread (the search runs on one worker).
double threadCpuSeconds() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// The board's six accelerometer and gyroscope axes over hours, handled from 60 s on every
// 600 s for 2 s (to and fro, as imutester-sim --handle does).
analysis::DataSet handledBoard(double hours, double rateHz,
                               std::vector<analysis::TimeSegment>& truth) {
    sim::BoardConfig config;
    config.pollHz = rateHz;
    config.seed = 26;
    const double seconds = hours * 3600.0;
    for (double t = 60.0; t + 2.0 < seconds; t += 600.0) {
        const double pitch = config.handling.size() % 2 == 0 ? 35.0 : -20.0;
        config.handling.push_back({t, 2.0, sim::Pose{10.0, pitch, 30.0}});
        truth.push_back({t, t + 2.0});
    }
    sim::Board board(config);
    std::array<std::vector<double>, 6> axes;
    const protocol::ScaleFactors scale;
    std::string wire;
    std::vector<sim::SentSample> log;
    for (double t = 0.0; t < seconds; t += 10.0) {
        const double end = std::min(seconds, t + 10.0) - 0.5 / rateHz;
        board.advanceTo(static_cast<std::uint64_t>(std::llround(end * 1e6)), wire, &log);
        for (const sim::SentSample& s : log) {
            for (int a = 0; a < 3; ++a) {
                axes[a].push_back(s.data.counts[a] * scale.accelGPerLsb);
                axes[3 + a].push_back(s.data.counts[3 + a] * scale.gyroDpsPerLsb);
            }
        }
        wire.clear();
        log.clear();
    }
    analysis::DataSet data;
    data.source = "simulated";
    data.sampleRateHz = rateHz;
    data.rows = axes[0].size();
    const char* names[6] = {"ax", "ay", "az", "gx", "gy", "gz"};
    for (int a = 0; a < 6; ++a) {
        analysis::Channel c;
        c.name = names[a];
        c.sensor = a < 3 ? analysis::Sensor::Accelerometer : analysis::Sensor::Gyroscope;
        c.values = std::make_shared<const std::vector<double>>(std::move(axes[a]));
        data.channels.push_back(std::move(c));
    }
    return data;
}

// The largest distance of a found end from the true one (-1 when the counts differ).
double worstEnd(const std::vector<analysis::TimeSegment>& found,
                const std::vector<analysis::TimeSegment>& truth) {
    if (found.size() != truth.size()) {
        return -1.0;
    }
    double worst = 0.0;
    for (std::size_t i = 0; i < truth.size(); ++i) {
        worst = std::max({worst, std::fabs(found[i].startS - truth[i].startS),
                          std::fabs(found[i].endS - truth[i].endS)});
    }
    return worst;
}

int run(CommandContext& context) {
    ArgParser args("bench-motion",
                   {{"hours", true, "H", "simulated hours (default 1)"},
                    {"rate", true, "HZ", "polling rate (default 1000)"},
                    {"interval", true, "S", "device seconds between searches (default 3)"},
                    {"span", true, "S", "the tracker's span (default 60)"},
                    {"format", true, "json", "output format (json)"},
                    {"help", false, "", "show this help"}});
    args.parse(context.args);
    if (printHelpIfAsked(args, kSynopsis, context.out)) {
        return kExitOk;
    }
    const double hours = args.positiveNumberOr("hours", 1.0);
    const double rateHz = args.positiveNumberOr("rate", 1000.0);
    const double interval = args.positiveNumberOr("interval", 3.0);
    const double spanS = args.positiveNumberOr("span", 60.0);
    if (hours > 8.0 || rateHz > 1000.0 || interval < 0.1 || spanS < 5.0) {
        throw io::InputError("bench-motion: --hours <= 8, --rate <= 1000, --interval >= 0.1, "
                             "--span >= 5");
    }
    std::vector<analysis::TimeSegment> truth;
    const analysis::DataSet data = handledBoard(hours, rateHz, truth);
    // The live searches, as the window makes them; the CPU of the first and last ten.
    analysis::MotionTracker tracker(spanS);
    const auto step = static_cast<std::size_t>(std::llround(interval * rateHz));
    std::vector<double> cpu;
    std::size_t longest = 0;
    for (std::size_t rows = step; rows <= data.rows; rows += step) {
        const analysis::RowSpan span = tracker.nextSpan(rows, rateHz);
        longest = std::max(longest, span.end - span.first);
        const double before = threadCpuSeconds();
        const analysis::MotionReport found = analysis::findMotion(data, span);
        cpu.push_back(threadCpuSeconds() - before);
        tracker.merge(found, span, rows, rateHz);
    }
    const auto meanOf = [&](std::size_t from, std::size_t to) {
        double sum = 0.0;
        for (std::size_t i = from; i < to; ++i) {
            sum += cpu[i];
        }
        return to > from ? sum / static_cast<double>(to - from) : 0.0;
    };
    const std::size_t n = cpu.size();
    const double before = threadCpuSeconds();
    const analysis::MotionReport whole = analysis::findMotion(data);
    const double wholeCpu = threadCpuSeconds() - before;
    io::JsonWriter json;
    json.beginObject()
        .field("hours", hours)
        .field("rate_hz", rateHz)
        .field("rows", static_cast<std::int64_t>(data.rows))
        .field("handlings", static_cast<std::int64_t>(truth.size()))
        .field("searches", static_cast<std::int64_t>(n))
        .field("longest_span_s", static_cast<double>(longest) / rateHz)
        .field("search_cpu_ms_first_10", 1e3 * meanOf(0, std::min<std::size_t>(10, n)))
        .field("search_cpu_ms_last_10", 1e3 * meanOf(n > 10 ? n - 10 : 0, n))
        .field("search_cpu_ms_max", 1e3 * *std::max_element(cpu.begin(), cpu.end()))
        .field("live_segments", static_cast<std::int64_t>(tracker.report().moving.size()))
        .field("live_worst_end_s", worstEnd(tracker.report().moving, truth))
        .field("whole_cpu_ms", 1e3 * wholeCpu)
        .field("whole_segments", static_cast<std::int64_t>(whole.moving.size()))
        .field("whole_worst_end_s", worstEnd(whole.moving, truth))
        .endObject();
    context.out << json.str() << '\n';
    return kExitOk;
}

const bool registered = registerCommand(
    {"bench-motion", kSynopsis, "benchmark: the live motion search on a long history", &run});

} // namespace
} // namespace imutester::cli
