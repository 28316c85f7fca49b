// imutester-cli repeats: is a sensor's series oversampled (polled faster than it refreshes)?
#include "CliSupport.h"
#include "Command.h"
#include "LogImport.h"
#include "SensorTable.h"

#include "io/InputError.h"
#include "io/JsonWriter.h"
#include "oversampling/BoardFlags.h"
#include "oversampling/OversamplingAnalysis.h"

#include <cstdio>
#include <optional>
#include <ostream>
#include <stdexcept>

namespace imutester::cli {
namespace {

constexpr const char* kSynopsis = "repeats FILE [--columns a,b,c] [--rate HZ | --tau0 S] "
                                  "[--format text|json] [--output PATH]";

std::string fixed(double value, int decimals) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
    return buffer;
}

std::string percent(double fraction) {
    return fixed(100.0 * fraction, 1) + " %";
}

using Board = std::optional<oversampling::BoardRepeats>;

std::string formatJson(const SensorTable& s, const oversampling::OversamplingAnalysis& a,
                       const Board& board) {
    const auto names = s.axisNames();
    io::JsonWriter json;
    json.beginObject()
        .field("file", s.table.source)
        .field("samples", a.repeats.samples)
        .field("oversampled", a.oversampled)
        .field("determined", a.determined)
        .field("refresh_ratio", a.refreshRatio)
        .field("refresh_ratio_error", a.refreshRatioError)
        .field("refresh_rate_hz", a.refreshRateHz)
        .field("polling_rate_hz", a.pollingRateHz)
        .field("polling_rate_source", s.periodSource)
        .field("joint_repeat_fraction", a.repeats.jointRepeatFraction)
        .field("joint_chance_repeat_fraction", a.jointChance.fraction)
        .field("excess_sigma", a.excess)
        .field("fresh_samples", a.repeats.freshSamples.size())
        .field("mean_joint_run_length", a.repeats.jointRuns.meanRunLength);
    if (!a.note.empty()) {
        json.field("note", a.note);
    }
    if (board) {
        json.key("board_flags")
            .beginObject()
            .field("column", s.table.names[*s.fresh])
            .field("flagged", board->flagged)
            .field("fresh", board->fresh)
            .field("repeats", board->repeats)
            .field("refresh_ratio", board->refreshRatio)
            .field("oversampled", board->oversampled)
            .field("agrees", board->agrees)
            .endObject();
    }
    json.key("channels").beginArray();
    for (std::size_t k = 0; k < a.channels.size(); ++k) {
        const auto& c = a.channels[k];
        json.beginObject()
            .field("name", names[k])
            .field("repeat_fraction", c.repeats.repeatFraction)
            .field("mean_run_length", c.repeats.runs.meanRunLength)
            .field("chance_repeat_fraction", c.chance.fraction)
            .field("refresh_ratio", c.refreshRatio)
            .key("run_lengths")
            .beginObject();
        for (const auto& [length, count] : c.repeats.runs.histogram) {
            json.field(std::to_string(length), count);
        }
        json.endObject().endObject();
    }
    json.endArray().endObject();
    return json.str() + '\n';
}

// The board's own count beside the statistics, and whether they agree.
std::string boardText(const SensorTable& s, const oversampling::OversamplingAnalysis& a,
                      const oversampling::BoardRepeats& b) {
    std::string text = "board's fresh flags (" + s.table.names[*s.fresh] +
                       "): " + std::to_string(b.repeats) + " repeats of " +
                       std::to_string(b.flagged) + " flagged samples, ";
    if (b.fresh == 0) {
        return text + "no new reading at all: no refresh ratio\n";
    }
    text += "refresh ratio " + fixed(b.refreshRatio, 3) + " (statistics " +
            fixed(a.refreshRatio, 3) + "): ";
    return text + (b.agrees ? "they agree\n" : "they DISAGREE\n");
}

std::string formatText(const SensorTable& s, const oversampling::OversamplingAnalysis& a,
                       const Board& board) {
    const auto names = s.axisNames();
    std::string text = s.table.source + ": " + std::to_string(a.repeats.samples) + " samples of ";
    for (std::size_t k = 0; k < names.size(); ++k) {
        text += (k > 0 ? "," : "");
        text += names[k];
    }
    text += " (one sensor), polled at " + fixed(a.pollingRateHz, 3) + " Hz (" + s.periodSource +
            ")\n\n";
    text += "channel       repeats   chance    mean run  run lengths (length:count)\n";
    for (std::size_t k = 0; k < a.channels.size(); ++k) {
        const auto& c = a.channels[k];
        std::string line = names[k];
        line.resize(std::max<std::size_t>(line.size() + 1, 14), ' ');
        std::string rep = percent(c.repeats.repeatFraction);
        rep.resize(10, ' ');
        std::string chance = percent(c.chance.fraction);
        chance.resize(10, ' ');
        std::string run = fixed(c.repeats.runs.meanRunLength, 3);
        run.resize(10, ' ');
        line += rep;
        line += chance;
        line += run;
        std::size_t shown = 0;
        for (const auto& [length, count] : c.repeats.runs.histogram) {
            if (shown++ == 8) {
                line += " ...";
                break;
            }
            line += ' ';
            line += std::to_string(length);
            line += ':';
            line += std::to_string(count);
        }
        text += line + '\n';
    }
    text += "\njoint repeats (all channels at once): " + percent(a.repeats.jointRepeatFraction) +
            ", chance " + percent(a.jointChance.fraction) + ", " + fixed(a.excess, 1) +
            " standard errors above chance\n";
    text += "refresh ratio " + fixed(a.refreshRatio, 3);
    if (a.determined) {
        text += " +- " + fixed(a.refreshRatioError, 3);
    }
    text += " polls per refresh: refresh rate " + fixed(a.refreshRateHz, 3) + " Hz\n";
    if (!a.determined) {
        text += "verdict: undetermined: " + a.note + '\n';
    } else if (a.oversampled) {
        text += "verdict: OVERSAMPLED. Stale readings lower ADEV at short tau and raise a hump "
                "near tau = " +
                fixed(a.refreshRatio / a.pollingRateHz, 4) +
                " s; the Allan plot is not valid for noise estimation until the repeats are "
                "removed (imutester-cli dedup).\n";
    } else {
        text += "verdict: not oversampled: the repeats are what chance gives for this noise "
                "and quantisation.\n";
    }
    if (board) {
        text += boardText(s, a, *board);
    }
    return text;
}

int run(CommandContext& context) {
    ArgParser args(
        "repeats",
        {{"columns", true, "a,b,c", "the axes of one sensor (default: all but seq, t_us)"},
         {"rate", true, "HZ", "polling rate (default: device timestamps, else header)"},
         {"tau0", true, "S", "polling period, instead of --rate"},
         {"format", true, "text|json", "output format (default text)"},
         {"output", true, "PATH", "write to PATH instead of standard output"},
         logOptions()[0],
         logOptions()[1],
         {"help", false, "", "show this help"}});
    args.parse(context.args);
    if (printHelpIfAsked(args, kSynopsis, context.out)) {
        return kExitOk;
    }
    if (args.positional().size() != 1) {
        throw io::InputError("repeats needs exactly one FILE (see --help)");
    }
    const std::string format = args.choiceOr("format", {"text", "json"}, "text");
    const SensorTable sensor = loadSensorTable(args.positional()[0], args);
    reportWarnings(sensor.table, context.err);
    if (!args.has("columns") && sensor.axes.size() > 3) {
        // A recording's accelerometer, gyroscope and magnetometer refresh at their own rates.
        context.err << "note: treating " << sensor.axes.size()
                    << " columns as one sensor; pick one sensor's axes with --columns\n";
    }
    oversampling::SampleClock clock;
    clock.pollingPeriod = sensor.pollingPeriod;
    clock.times = sensor.timesS;
    if (sensor.seq) {
        clock.counter = sensor.table.columns[*sensor.seq];
    }
    const auto spans = sensor.axisSpans();
    oversampling::OversamplingAnalysis analysis;
    try {
        analysis = oversampling::analyseOversampling(spans, clock);
    } catch (const std::invalid_argument& e) {
        throw io::InputError(sensor.table.source, 0, 0, e.what());
    }
    Board board;
    if (sensor.fresh) {
        try {
            board = oversampling::compareBoardFlags(sensor.table.columns[*sensor.fresh], analysis);
        } catch (const std::invalid_argument& e) {
            throw io::InputError(sensor.table.source, 0, 0, e.what());
        }
    }
    emit(args, context.out,
         format == "json" ? formatJson(sensor, analysis, board)
                          : formatText(sensor, analysis, board));
    return kExitOk;
}

const bool registered = registerCommand(
    {"repeats", kSynopsis, "detect oversampling: repeated readings against chance", &run});

} // namespace
} // namespace imutester::cli
