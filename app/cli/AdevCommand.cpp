// imutester-cli adev: a stability statistic of one column of a text file.
#include "CliSupport.h"
#include "Command.h"

#include "allan/Deviation.h"
#include "io/InputError.h"
#include "io/JsonWriter.h"

#include <ostream>

namespace imutester::cli {
namespace {

constexpr const char* kSynopsis =
    "adev FILE [--column NAME|INDEX] [--rate HZ | --tau0 S] [--data rate|phase] "
    "[--stat adev|oadev|mdev|tdev|hdev|ohdev|totdev] [--taus octave|decade|all|log:K|list:...] "
    "[--range stable32|full] [--confidence 0.683] [--format csv|json] [--output PATH]";

std::string formatCsv(const allan::DeviationResult& r) {
    std::string text = "tau,m,n,dev,dev_low,dev_high,edf,alpha\n";
    for (const allan::DeviationPoint& p : r.points) {
        text += io::JsonWriter::number(p.tau) + ',' + std::to_string(p.m) + ',' +
                std::to_string(p.n) + ',' + io::JsonWriter::number(p.dev) + ',' +
                io::JsonWriter::number(p.devLow) + ',' + io::JsonWriter::number(p.devHigh) + ',' +
                io::JsonWriter::number(p.edf) + ',' + std::to_string(p.alpha) + '\n';
    }
    return text;
}

std::string formatJson(const allan::DeviationResult& r) {
    io::JsonWriter json;
    json.beginObject()
        .field("stat", allan::statisticName(r.statistic))
        .field("data", allan::dataKindName(r.data))
        .field("tau0", r.tau0)
        .field("samples", r.samples)
        .key("points")
        .beginArray();
    for (const allan::DeviationPoint& p : r.points) {
        json.beginObject()
            .field("tau", p.tau)
            .field("m", p.m)
            .field("n", p.n)
            .field("dev", p.dev)
            .field("dev_low", p.devLow)
            .field("dev_high", p.devHigh)
            .field("edf", p.edf)
            .field("alpha", p.alpha)
            .endObject();
    }
    json.endArray().endObject();
    return json.str() + '\n';
}

int run(CommandContext& context) {
    ArgParser args(
        "adev",
        {{"column", true, "NAME|INDEX", "column to analyse (default: the first after seq, t_us)"},
         {"rate", true, "HZ", "sample rate (default: from the file's header, else 1 Hz)"},
         {"tau0", true, "S", "sample period, instead of --rate"},
         {"data", true, "rate|phase", "rate samples (default) or phase samples"},
         {"stat", true, "NAME", "adev, oadev (default), mdev, tdev, hdev, ohdev, totdev"},
         {"taus", true, "GRID", "octave (default), decade, all, log:K, list:M1,M2,..."},
         {"range", true, "stable32|full", "how far generated grids go (default stable32)"},
         {"confidence", true, "P", "two-sided confidence of the interval (default 0.683)"},
         {"format", true, "csv|json", "output format (default csv)"},
         {"output", true, "PATH", "write to PATH instead of standard output"},
         {"threads", true, "N", "worker threads (default: all cores)"},
         {"help", false, "", "show this help"}});
    args.parse(context.args);
    if (printHelpIfAsked(args, kSynopsis, context.out)) {
        return kExitOk;
    }
    if (args.positional().size() != 1) {
        throw io::InputError("adev needs exactly one FILE (see --help)");
    }
    const std::string stat = args.choiceOr(
        "stat", {"adev", "oadev", "mdev", "tdev", "hdev", "ohdev", "totdev"}, "oadev");
    const std::string data = args.choiceOr("data", {"rate", "phase"}, "rate");
    const std::string format = args.choiceOr("format", {"csv", "json"}, "csv");
    const std::string range = args.choiceOr("range", {"stable32", "full"}, "stable32");
    const allan::AveragingGrid grid = allan::parseAveragingGrid(args.valueOr("taus", "octave"));
    allan::DeviationOptions options;
    options.statistic = *allan::parseStatistic(stat);
    options.confidence = args.numberOr("confidence", 0.683);
    if (!(options.confidence > 0.0 && options.confidence < 1.0)) {
        throw io::InputError("--confidence must lie strictly between 0 and 1, got " +
                             args.valueOr("confidence", ""));
    }
    const std::int64_t threads = args.integerOr("threads", 0);
    if (threads < 0 || threads > 64) {
        throw io::InputError("--threads must be between 0 (all cores) and 64");
    }
    options.threads = static_cast<unsigned>(threads);

    io::TextTableOptions load;
    if (const auto column = args.value("column")) {
        load.columns = {*column};
    }
    load.firstMeasurementOnly = true; // a recording's seq and t_us are not what is measured
    const io::TextTable table = io::loadTextTable(args.positional()[0], load);
    reportWarnings(table, context.err);
    const double tau0 = samplePeriod(args, &table);
    const allan::DataKind kind = data == "rate" ? allan::DataKind::Rate : allan::DataKind::Phase;
    allan::DeviationResult result;
    try {
        result = allan::computeDeviation(table.columns[0], kind, tau0, grid, options,
                                         range == "full" ? allan::GridRange::Full
                                                         : allan::GridRange::Stable32);
    } catch (const io::InputError& e) {
        throw io::InputError(table.source, 0, 0, e.what());
    }
    emit(args, context.out, format == "json" ? formatJson(result) : formatCsv(result));
    return kExitOk;
}

const bool registered = registerCommand(
    {"adev", kSynopsis, "stability statistic of a column (ADEV, OADEV, MDEV, ...)", &run});

} // namespace
} // namespace imutester::cli
