// imutester-cli timing: how equidistant a file's timestamps are (rate, jitter, duplicates,
// out-of-order samples, gaps, bursts) and what the analysis commands do about each.
#include "CliSupport.h"
#include "Command.h"
#include "LogImport.h"

#include "io/InputError.h"
#include "io/JsonWriter.h"
#include "logs/LogReader.h"

#include <cstdio>
#include <ostream>

namespace imutester::cli {
namespace {

constexpr const char* kSynopsis = "timing FILE [--topic NAME] [--time-unit ns|us|ms|s] "
                                  "[--format text|json] [--output PATH]";

// Timestamps of a file that is not a log: an IMUTester recording's t_us.
logs::LogTable recordingTimes(const std::string& path) {
    io::TextTableOptions options;
    options.columns = {"t_us"};
    const io::TextTable table = io::loadTextTable(path, options);
    logs::LogTable t;
    t.source = path;
    t.topic = "t_us";
    t.timeSource = "column t_us (us)";
    for (const double us : table.columns[0]) {
        t.time.push_back((us - table.columns[0][0]) * 1e-6);
    }
    t.warnings = table.warnings;
    return t;
}

std::string formatJson(const logs::LogTable& t, const logs::TimingQuality& q) {
    io::JsonWriter json;
    json.beginObject()
        .field("file", t.source)
        .field("topic", t.topic)
        .field("time_source", t.timeSource)
        .field("samples", q.samples)
        .field("rate_hz", q.rateHz)
        .field("median_interval_s", q.medianIntervalS)
        .field("mean_interval_s", q.meanIntervalS)
        .field("jitter_rms_s", q.jitterRmsS)
        .field("jitter_max_s", q.jitterMaxS)
        .field("jitter_allan_change", q.jitterAllanChange)
        .field("duplicates", q.duplicates)
        .field("out_of_order", q.outOfOrder)
        .field("gaps", q.gaps)
        .field("longest_gap_s", q.longestGapS)
        .field("missing_samples", q.missingSamples)
        .field("bursts", q.bursts)
        .field("equidistant", q.equidistant());
    json.key("gap_list").beginArray();
    for (const logs::TimingGap& g : q.gapList) {
        json.beginObject()
            .field("at_s", g.atS)
            .field("duration_s", g.durationS)
            .field("missing", g.missing)
            .endObject();
    }
    for (const logs::LogGap& g : t.gaps) {
        json.beginObject()
            .field("at_s", g.atS)
            .field("duration_s", g.durationS)
            .field("reason", g.reason)
            .endObject();
    }
    json.endArray().key("interval_histogram").beginObject();
    json.key("bin_centres_nominal").beginArray();
    for (const double e : q.histogramCentres) {
        json.value(e);
    }
    json.endArray().key("counts").beginArray();
    for (const std::size_t n : q.histogram) {
        json.value(n);
    }
    json.endArray().endObject();
    json.key("actions").beginArray();
    for (const std::string& a : q.actions) {
        json.value(a);
    }
    json.endArray().key("warnings").beginArray();
    for (const std::string& w : t.warnings) {
        json.value(w);
    }
    json.endArray().endObject();
    return json.str() + '\n';
}

std::string formatText(const logs::LogTable& t, const logs::TimingQuality& q) {
    char text[1024];
    std::snprintf(text, sizeof text,
                  "%s, %s: %zu samples, %.6g Hz (median interval %.6g s), jitter %.3g s RMS "
                  "(%.3g %%), max %.3g s\n"
                  "duplicates %zu, out of order %zu, gaps %zu (longest %.6g s, ~%.0f samples "
                  "missing), bursts %zu: %s\n",
                  t.source.c_str(), t.topic.c_str(), q.samples, q.rateHz, q.medianIntervalS,
                  q.jitterRmsS,
                  q.medianIntervalS > 0 ? 100.0 * q.jitterRmsS / q.medianIntervalS : 0.0,
                  q.jitterMaxS, q.duplicates, q.outOfOrder, q.gaps, q.longestGapS, q.missingSamples,
                  q.bursts, q.equidistant() ? "equidistant" : "not equidistant");
    std::string out = text;
    for (const std::string& a : q.actions) {
        out += "  " + a + "\n";
    }
    return out;
}

int run(CommandContext& context) {
    std::vector<OptionSpec> options = {
        {"format", true, "text|json", "output format (default text)"},
        {"output", true, "PATH", "write to PATH instead of standard output"},
        {"help", false, "", "show this help"}};
    for (const OptionSpec& o : logOptions()) {
        options.push_back(o);
    }
    ArgParser args("timing", options);
    args.parse(context.args);
    if (printHelpIfAsked(args, kSynopsis, context.out)) {
        return kExitOk;
    }
    if (args.positional().size() != 1) {
        throw io::InputError("timing needs exactly one FILE (see --help)");
    }
    const std::string format = args.choiceOr("format", {"text", "json"}, "text");
    const std::string& path = args.positional()[0];
    logs::LogTable table;
    if (logs::isLogFile(path)) {
        logs::ReadOptions read;
        read.topic = args.valueOr("topic", "");
        if (const auto unit = args.value("time-unit")) {
            read.csvTimeUnit = logs::parseTimeUnit(*unit);
            if (!read.csvTimeUnit) {
                throw io::InputError("--time-unit must be ns, us, ms or s, got " + *unit);
            }
        }
        table = logs::readTopic(path, read);
    } else {
        table = recordingTimes(path);
    }
    const logs::TimingQuality q = logs::analyseTable(table);
    for (const std::string& w : table.warnings) {
        context.err << "warning: " << w << '\n';
    }
    emit(args, context.out, format == "json" ? formatJson(table, q) : formatText(table, q));
    return kExitOk;
}

const bool registered = registerCommand(
    {"timing", kSynopsis, "rate, jitter, duplicates, gaps of a file's timestamps", &run});

} // namespace
} // namespace imutester::cli
