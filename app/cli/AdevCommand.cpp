// imutester-cli adev: a stability statistic of one or several columns of a text file.
#include "CliSupport.h"
#include "Command.h"
#include "LogImport.h"

#include "allan/Deviation.h"
#include "io/InputError.h"
#include "io/JsonWriter.h"
#include "io/ParallelFor.h"

#include <algorithm>
#include <exception>
#include <ostream>
#include <thread>

namespace imutester::cli {
namespace {

constexpr const char* kSynopsis =
    "adev FILE [--column NAME|INDEX[,...]] [--rate HZ | --tau0 S] [--data rate|phase] "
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

void writeResult(io::JsonWriter& json, const allan::DeviationResult& r) {
    json.field("stat", allan::statisticName(r.statistic))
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
    json.endArray();
}

std::string formatJson(const allan::DeviationResult& r) {
    io::JsonWriter json;
    json.beginObject();
    writeResult(json, r);
    json.endObject();
    return json.str() + '\n';
}

// Several columns: one CSV with the column's name first on every row; one JSON object with
// "columns", each the one-column object with its "column" name first.
std::string formatCsv(const std::vector<std::string>& names,
                      const std::vector<allan::DeviationResult>& results) {
    std::string text = "column,tau,m,n,dev,dev_low,dev_high,edf,alpha\n";
    for (std::size_t c = 0; c < results.size(); ++c) {
        const std::string one = formatCsv(results[c]);
        std::size_t at = one.find('\n') + 1; // past the one-column header
        while (at < one.size()) {
            const std::size_t end = one.find('\n', at);
            text += names[c] + ',' + one.substr(at, end + 1 - at);
            at = end + 1;
        }
    }
    return text;
}

std::string formatJson(const std::vector<std::string>& names,
                       const std::vector<allan::DeviationResult>& results) {
    io::JsonWriter json;
    json.beginObject().key("columns").beginArray();
    for (std::size_t c = 0; c < results.size(); ++c) {
        json.beginObject().field("column", names[c]);
        writeResult(json, results[c]);
        json.endObject();
    }
    json.endArray().endObject();
    return json.str() + '\n';
}

// The columns --column names: one selector, or a comma-separated list of them (a name of the
// file that itself holds a comma stays one selector). Default: the first measurement.
std::vector<std::size_t> selectColumns(const ArgParser& args, const io::TextTable& table) {
    std::vector<std::size_t> selected;
    const auto column = args.value("column");
    if (!column) {
        std::size_t k = 0;
        while (k < table.fileColumns.size() && io::isCounterOrClock(table.fileColumns[k])) {
            ++k;
        }
        selected.push_back(k < table.fileColumns.size() ? k : 0);
        return selected;
    }
    const bool whole = std::find(table.fileColumns.begin(), table.fileColumns.end(), *column) !=
                       table.fileColumns.end();
    std::size_t start = 0;
    while (true) {
        const std::size_t comma = whole ? std::string::npos : column->find(',', start);
        selected.push_back(store::resolveColumn(table, column->substr(start, comma - start)));
        if (comma == std::string::npos) {
            break;
        }
        start = comma + 1;
    }
    return selected;
}

int run(CommandContext& context) {
    ArgParser args(
        "adev", {{"column", true, "NAME|INDEX[,...]",
                  "column(s) to analyse, comma-separated (default: the first after seq, t_us)"},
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
                 logOptions()[0],
                 logOptions()[1],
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

    const store::ImportedTable imported = importFile(args.positional()[0], &args);
    const io::TextTable& table = imported.table;
    const std::vector<std::size_t> columns = selectColumns(args, table);
    reportWarnings(table, context.err);
    const double tau0 = samplePeriod(args, &table);
    const allan::DataKind kind = data == "rate" ? allan::DataKind::Rate : allan::DataKind::Phase;
    const allan::GridRange gridRange =
        range == "full" ? allan::GridRange::Full : allan::GridRange::Stable32;
    const auto compute = [&](std::size_t c, const allan::DeviationOptions& o) {
        const allan::LargeVector samples = readColumn(imported, columns[c]);
        try {
            return allan::computeDeviation(samples, kind, tau0, grid, o, gridRange);
        } catch (const io::InputError& e) {
            throw io::InputError(table.source, 0, 0,
                                 columns.size() == 1
                                     ? std::string(e.what())
                                     : "column " + table.fileColumns[columns[c]] + ": " + e.what());
        }
    };
    if (columns.size() == 1) {
        const allan::DeviationResult result = compute(0, options);
        emit(args, context.out, format == "json" ? formatJson(result) : formatCsv(result));
        return kExitOk;
    }
    // Several columns: one per worker at a time (each on one thread: the columns are the
    // parallel work), so memory holds as many columns as there are workers.
    std::vector<allan::DeviationResult> results(columns.size());
    std::vector<std::exception_ptr> failures(columns.size());
    const unsigned workers = static_cast<unsigned>(std::min<std::size_t>(
        columns.size(),
        options.threads > 0 ? options.threads : std::max(1u, std::thread::hardware_concurrency())));
    allan::DeviationOptions one = options;
    one.threads = 1;
    io::parallelFor(columns.size(), workers, [&](std::size_t c) {
        try {
            results[c] = compute(c, one);
        } catch (...) {
            failures[c] = std::current_exception();
        }
    });
    for (const std::exception_ptr& failure : failures) {
        if (failure) {
            std::rethrow_exception(failure);
        }
    }
    std::vector<std::string> names;
    for (const std::size_t k : columns) {
        names.push_back(table.fileColumns[k]);
    }
    emit(args, context.out,
         format == "json" ? formatJson(names, results) : formatCsv(names, results));
    return kExitOk;
}

const bool registered = registerCommand(
    {"adev", kSynopsis, "stability statistic of a column (ADEV, OADEV, MDEV, ...)", &run});

} // namespace
} // namespace imutester::cli
