// imutester-cli dedup: removes the stale readings of an oversampled sensor series.
#include "CliSupport.h"
#include "Command.h"
#include "LogImport.h"
#include "SensorTable.h"

#include "io/InputError.h"
#include "io/JsonWriter.h"
#include "oversampling/OversamplingAnalysis.h"
#include "oversampling/SeriesRepair.h"

#include <cstdio>
#include <ostream>
#include <stdexcept>

namespace imutester::cli {
namespace {

constexpr const char* kSynopsis =
    "dedup FILE [--columns a,b,c] [--rate HZ | --tau0 S] --output OUT";

// Header keys that state the polling rate: the output's rate is a new one.
bool isRateKey(const std::string& line) {
    const std::size_t sep = line.find_first_of(":=");
    if (sep == std::string::npos) {
        return false;
    }
    std::string key = line.substr(0, sep);
    key.erase(0, key.find_first_not_of(' '));
    key.erase(key.find_last_not_of(' ') + 1);
    return key == "rate_hz" || key == "poll_hz" || key == "poll_rate_hz" || key == "sample_rate_hz";
}

// A file without a header row gets column names "1", "2", ...: writing those back as a header
// row would turn them into a data row.
bool hasHeaderRow(const io::TextTable& t) {
    for (std::size_t k = 0; k < t.fileColumns.size(); ++k) {
        if (t.fileColumns[k] != std::to_string(k + 1)) {
            return true;
        }
    }
    return false;
}

std::string formatSeries(const SensorTable& s, const oversampling::DedupResult& r) {
    const io::TextTable& t = s.table;
    std::vector<std::size_t> columns;
    if (s.seq) {
        columns.push_back(*s.seq);
    }
    if (s.timeUs) {
        columns.push_back(*s.timeUs);
    }
    columns.insert(columns.end(), s.axes.begin(), s.axes.end());

    std::string text;
    for (const std::string& line : t.header) {
        if (!isRateKey(line)) {
            text += "# ";
            text += line;
            text += '\n';
        }
    }
    text += "# dedup of " + t.source + ": " + std::to_string(t.rows) + " samples -> " +
            std::to_string(r.kept.size()) + ", mean run length " +
            io::JsonWriter::number(r.meanRunLength) + "\n";
    text += "# rate_hz: " + io::JsonWriter::number(1.0 / r.samplePeriod) + "\n";
    if (s.seq) {
        text += "# seq renumbered; t_us is the device time of each kept reading\n";
    }
    if (hasHeaderRow(t)) {
        for (std::size_t k = 0; k < columns.size(); ++k) {
            text += (k > 0 ? "," : "");
            text += t.names[columns[k]];
        }
        text += '\n';
    }
    std::size_t note = 0; // next annotation (a gap marker) to place
    std::size_t row = 0;
    const double firstSeq = s.seq ? t.columns[*s.seq].front() : 0.0;
    for (const std::size_t i : r.kept) {
        while (note < t.annotations.size() && t.annotations[note].row <= i) {
            text += '#';
            text += t.annotations[note++].text;
            text += '\n';
        }
        for (std::size_t k = 0; k < columns.size(); ++k) {
            text += (k > 0 ? "," : "");
            // The counter is renumbered: the repaired series is complete, and a reader must not
            // take the removed repeats for dropped samples.
            const double value =
                s.seq && columns[k] == *s.seq ? firstSeq + double(row) : t.columns[columns[k]][i];
            text += io::JsonWriter::number(value);
        }
        text += '\n';
        ++row;
    }
    for (; note < t.annotations.size(); ++note) {
        text += '#';
        text += t.annotations[note].text;
        text += '\n';
    }
    return text;
}

int run(CommandContext& context) {
    ArgParser args(
        "dedup", {{"columns", true, "a,b,c", "the axes of one sensor (default: all but seq, t_us)"},
                  {"rate", true, "HZ", "polling rate (default: device timestamps, else header)"},
                  {"tau0", true, "S", "polling period, instead of --rate"},
                  {"output", true, "OUT", "where to write the repaired series (required)"},
                  {"by-values", false, "",
                   "merge equal readings even where the file has the board's fresh flags"},
                  logOptions()[0],
                  logOptions()[1],
                  {"help", false, "", "show this help"}});
    args.parse(context.args);
    if (printHelpIfAsked(args, kSynopsis, context.out)) {
        return kExitOk;
    }
    if (args.positional().size() != 1) {
        throw io::InputError("dedup needs exactly one FILE (see --help)");
    }
    if (!args.has("output")) {
        throw io::InputError("dedup needs --output OUT for the repaired series");
    }
    const SensorTable sensor = loadSensorTable(args.positional()[0], args);
    reportWarnings(sensor.table, context.err);
    if (!args.has("columns") && sensor.axes.size() > 3) {
        context.err << "note: treating " << sensor.axes.size()
                    << " columns as one sensor; pick one sensor's axes with --columns\n";
    }
    const auto spans = sensor.axisSpans();
    oversampling::DedupResult repaired;
    oversampling::OversamplingAnalysis analysis;
    const bool byFlags = sensor.fresh && !args.has("by-values");
    try {
        repaired = byFlags ? oversampling::dedupByFlags(spans, sensor.table.columns[*sensor.fresh],
                                                        sensor.pollingPeriod)
                           : oversampling::dedup(spans, sensor.pollingPeriod);
        analysis = oversampling::analyseOversampling(spans, {sensor.pollingPeriod, {}, {}});
    } catch (const std::invalid_argument& e) {
        throw io::InputError(sensor.table.source, 0, 0, e.what());
    }
    if (byFlags) {
        context.err << "note: the stale readings are those the board's "
                    << sensor.table.names[*sensor.fresh] << " marks (--by-values to compare "
                    << "values instead)\n";
    } else if (analysis.determined && !analysis.oversampled) {
        context.err << "warning: " << sensor.table.source
                    << " does not look oversampled (its repeats are what chance gives); dedup "
                       "merged chance repeats too\n";
    }
    emit(args, context.out, formatSeries(sensor, repaired));
    char line[256];
    std::snprintf(line, sizeof line,
                  "%zu samples -> %zu, mean run length %.6g: new sample period %.9g s "
                  "(%.6g Hz); about %.0f refreshes merged by chance\n",
                  sensor.table.rows, repaired.kept.size(), repaired.meanRunLength,
                  repaired.samplePeriod, 1.0 / repaired.samplePeriod,
                  repaired.expectedMergedRefreshes);
    context.out << sensor.table.source << " -> " << *args.value("output") << ": " << line;
    return kExitOk;
}

const bool registered =
    registerCommand({"dedup", kSynopsis, "remove stale readings of an oversampled series", &run});

} // namespace
} // namespace imutester::cli
