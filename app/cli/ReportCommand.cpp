// imutester-cli report: a batch of recordings judged against a specification (issue 25), as a
// PDF to hand over and a JSON or CSV summary for a test rig; the exit status says the verdict.
#include "CliSupport.h"
#include "Command.h"
#include "LogImport.h"

#include "Version.h"
#include "analysis/AllanJob.h"
#include "analysis/DataSet.h"
#include "io/InputError.h"
#include "io/JsonWriter.h"
#include "judge/BatchReport.h"
#include "judge/ReportPdf.h"
#include "judge/Spec.h"
#include "judge/Verdict.h"
#include "noise/NoiseUnits.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <ostream>

namespace imutester::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kSynopsis =
    "report FILE|FOLDER... --spec NAME|FILE [--output batch.pdf] [--summary batch.json|csv] "
    "[--confidence 68|95] [--operator NAME] [--rate HZ]";

// Where shipped specs are looked for: $IMUTESTER_SPECS, the installed share folder beside the
// executable (../share/imutester/specs), then the source tree's specs/ (a build not installed).
std::vector<std::string> specFolders() {
    std::vector<std::string> dirs;
    if (const char* env = std::getenv("IMUTESTER_SPECS"); env != nullptr && *env != '\0') {
        dirs.emplace_back(env);
    }
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        dirs.push_back((exe.parent_path().parent_path() / "share/imutester/specs").string());
    }
    dirs.emplace_back(IMUTESTER_INSTALLED_SPECS);
    dirs.emplace_back(IMUTESTER_SOURCE_SPECS);
    return dirs;
}

// The files named: a folder stands for the regular files in it (not its sub-folders, such as a
// recording's .store), in name order, but for the report's own outputs (a report written into
// the folder it reports on is not an input the next time).
std::vector<std::string> expandInputs(const std::vector<std::string>& args,
                                      const std::vector<std::string>& outputs) {
    const auto isOutput = [&outputs](const fs::path& p) {
        std::error_code ec;
        return std::any_of(outputs.begin(), outputs.end(), [&](const std::string& o) {
            return !o.empty() && fs::equivalent(p, o, ec);
        });
    };
    std::vector<std::string> files;
    for (const std::string& a : args) {
        std::error_code ec;
        if (!fs::is_directory(a, ec)) {
            files.push_back(a);
            continue;
        }
        std::vector<std::string> inFolder;
        for (const auto& entry : fs::directory_iterator(a, ec)) {
            const std::string name = entry.path().filename().string();
            if (entry.is_regular_file(ec) && !name.empty() && name.front() != '.' &&
                !isOutput(entry.path())) {
                inFolder.push_back(entry.path().string());
            }
        }
        std::sort(inFolder.begin(), inFolder.end());
        files.insert(files.end(), inFolder.begin(), inFolder.end());
    }
    return files;
}

// The value of a header line "# key: value", or "" when the header has none.
std::string headerValue(const std::vector<std::string>& header, const std::string& key) {
    for (const std::string& line : header) {
        std::size_t at = line.find_first_not_of("# ");
        if (at == std::string::npos || line.compare(at, key.size(), key) != 0) {
            continue;
        }
        at += key.size();
        if (at < line.size() && line[at] == ':') {
            const std::size_t v = line.find_first_not_of(' ', at + 1);
            return v == std::string::npos ? "" : line.substr(v);
        }
    }
    return "";
}

// The rate unit a channel's samples are in for the noise terms (its own, else its sensor's).
noise::RateUnit channelUnit(const analysis::Channel& c, const std::string& file) {
    const std::string unit = c.unit == "m/s^2" ? "m/s2" : c.unit;
    if (const std::optional<noise::RateUnit> u = noise::parseRateUnit(unit)) {
        return *u;
    }
    if (!c.unit.empty() && c.unit != "counts") {
        throw io::InputError(file, 0, 0,
                             "column " + c.name + " is in " + c.unit +
                                 ", a unit the noise terms do not know");
    }
    if (c.unit == "counts") {
        throw io::InputError(
            file, 0, 0, "column " + c.name + " is in raw counts and the header gives no scale");
    }
    return noise::defaultUnit(c.sensor);
}

// The channels of the spec's sensor in an imported file, as the window maps it.
analysis::DataSet specChannels(const store::ImportedTable& imported, const judge::Spec& spec,
                               const ArgParser& args) {
    analysis::ColumnMapping mapping = analysis::defaultMapping(imported);
    if (!applyRateOptions(args, mapping)) {
        throw io::InputError(imported.table.source, 0, 0,
                             "no sample rate in the file: give --rate HZ");
    }
    const analysis::DataSet all = analysis::makeDataSet(imported, mapping);
    std::vector<std::string> columns;
    std::string others;
    for (const analysis::Channel& c : all.channels) {
        if (c.sensor == spec.sensor) {
            columns.push_back(c.name);
        } else {
            others += (others.empty() ? "" : ", ") + c.name + " (" +
                      std::string(noise::sensorName(c.sensor)) + ")";
        }
    }
    if (columns.empty()) {
        throw io::InputError(imported.table.source, 0, 0,
                             "no " + std::string(noise::sensorName(spec.sensor)) +
                                 " channel for the spec " + spec.name +
                                 (others.empty() ? std::string(" (no channels)")
                                                 : " (its channels: " + others + ")"));
    }
    mapping.columns = columns;
    return analysis::makeDataSet(imported, mapping);
}

std::string timingLine(const analysis::DataSet& data) {
    if (data.gaps.gaps == 0) {
        return std::string("no gaps at ") + io::JsonWriter::number(data.sampleRateHz) + " Hz (" +
               data.rateOrigin + ")";
    }
    return std::to_string(data.gaps.gaps) + (data.gaps.gaps == 1 ? " gap, " : " gaps, ") +
           io::JsonWriter::number(data.gaps.missingSamples) +
           " samples missing: the samples either side are analysed as consecutive";
}

// One recording analysed by the one analysis (analyseChannels) and judged.
judge::UnitReport judgeUnit(const std::string& path, const judge::Spec& spec, double confidence,
                            const ArgParser& args) {
    const store::ImportedTable imported = importFile(path, &args);
    const analysis::DataSet data = specChannels(imported, spec, args);
    analysis::AllanSettings settings;
    settings.tau0 = data.tau0();
    settings.confidence = confidence;
    const analysis::AllanJobResult result = analyseChannels(data, settings);
    judge::UnitReport u;
    u.file = data.source;
    u.unit = headerValue(data.header, "unit_name");
    if (u.unit.empty()) {
        u.unit = fs::path(path).stem().string();
    }
    u.banner = headerValue(data.header, "board");
    u.startTime = headerValue(data.header, "start_time");
    u.operatorName = headerValue(data.header, "operator");
    u.rateHz = data.sampleRateHz;
    u.samples = data.rows;
    u.seconds = static_cast<double>(data.rows) * data.tau0();
    u.gaps = data.gaps.gaps;
    u.missingSamples = data.gaps.missingSamples;
    u.timing = timingLine(data);
    for (const analysis::SensorOversampling& s : result.sensors) {
        u.oversampling.push_back(s.determined ? s.message() : s.note);
    }
    for (std::size_t i = 0; i < result.channels.size(); ++i) {
        const analysis::AllanChannelResult& r = result.channels[i];
        if (!r.fit) {
            throw io::InputError(u.file, 0, 0, "column " + r.name + ": " + r.fitError);
        }
        const noise::RateUnit unit = channelUnit(data.channels[i], u.file);
        u.axes.push_back(judge::judgeAxis(spec, r.name, *r.fit, unit, confidence));
        judge::UnitCurve curve;
        curve.channel = r.name;
        curve.unit = unit;
        curve.model = r.fit->coefficients;
        for (const allan::DeviationPoint& p : r.deviation.points) {
            curve.tau.push_back(p.tau);
            curve.dev.push_back(p.dev);
            curve.low.push_back(p.devLow);
            curve.high.push_back(p.devHigh);
        }
        u.curves.push_back(std::move(curve));
    }
    judge::settleUnit(u);
    return u;
}

std::string utcNow() {
    const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    std::tm tm{};
    gmtime_r(&now, &tm);
    char buffer[32];
    std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buffer;
}

void writeFile(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << bytes;
    out.close();
    if (!out) {
        throw std::runtime_error("report: cannot write " + path);
    }
}

std::string unitLine(const judge::UnitReport& u) {
    std::string line = u.unit + "  " + std::string(judge::verdictName(u.verdict)) + "  " +
                       judge::formatDuration(u.seconds);
    if (u.verdict == judge::Verdict::Undecided) {
        line += std::string("  (decided by a recording of ") +
                judge::formatDuration(u.neededSeconds) + ")";
    }
    for (const judge::AxisVerdict& a : u.axes) {
        for (const judge::TermVerdict& t : a.terms) {
            if (t.verdict != judge::Verdict::Pass) {
                line += "  " + a.channel + " " + t.key + " " + std::string(verdictName(t.verdict));
            }
        }
    }
    return line + "\n";
}

int run(CommandContext& context) {
    ArgParser args("report",
                   {{"spec", true, "NAME|FILE", "a shipped spec's name or a spec file (required)"},
                    {"output", true, "PDF", "write the report to PDF"},
                    {"summary", true, "FILE", "write the summary: .json or .csv"},
                    {"confidence", true, "68|95", "interval of the verdicts (default 68)"},
                    {"operator", true, "NAME", "who made the recordings (default: the header's)"},
                    {"rate", true, "HZ", "sample rate of files whose header has none"},
                    {"tau0", true, "S", "sample period, instead of --rate"},
                    logOptions()[0],
                    logOptions()[1],
                    {"help", false, "", "show this help"}});
    args.parse(context.args);
    if (printHelpIfAsked(args, kSynopsis, context.out)) {
        return kExitOk;
    }
    if (!args.has("spec")) {
        throw io::InputError("report needs --spec NAME|FILE (shipped: ADXL345, L3G4200D, "
                             "HMC5883L)");
    }
    if (args.positional().empty()) {
        throw io::InputError("report needs at least one FILE or FOLDER (see --help)");
    }
    const std::string summary = args.valueOr("summary", "");
    const bool csv = summary.size() > 4 && summary.substr(summary.size() - 4) == ".csv";
    if (!summary.empty() && !csv &&
        (summary.size() < 5 || summary.substr(summary.size() - 5) != ".json")) {
        throw io::InputError("--summary " + summary + ": give a .json or a .csv file");
    }
    judge::BatchReport batch;
    batch.spec = judge::loadSpec(args.valueOr("spec", ""), specFolders());
    batch.confidence = args.choiceOr("confidence", {"68", "95"}, "68") == "95" ? 0.95 : 0.6827;
    batch.softwareVersion = kVersion;
    batch.date = utcNow();
    batch.operatorName = args.valueOr("operator", "");
    for (const std::string& file :
         expandInputs(args.positional(), {args.valueOr("output", ""), summary})) {
        try {
            batch.units.push_back(judgeUnit(file, batch.spec, batch.confidence, args));
            if (batch.operatorName.empty()) {
                batch.operatorName = batch.units.back().operatorName;
            }
            context.out << unitLine(batch.units.back());
        } catch (const io::InputError& e) {
            // Named, skipped and reported: the rest of the batch is still judged.
            batch.skipped.push_back({file, e.what()});
            context.err << "report: skipped " << file << ": " << e.what() << '\n';
        }
    }
    if (!args.value("output").value_or("").empty()) {
        writeFile(*args.value("output"), judge::reportPdf(batch));
    }
    if (!summary.empty()) {
        writeFile(summary, csv ? judge::summaryCsv(batch) : judge::summaryJson(batch));
    }
    if (batch.units.empty()) {
        context.out << "batch: no unit judged (" << batch.skipped.size() << " skipped)\n";
    } else {
        context.out << "batch: " << judge::verdictName(batch.verdict()) << " ("
                    << batch.units.size() << " judged, " << batch.skipped.size() << " skipped)\n";
    }
    if (!batch.skipped.empty() || batch.units.empty()) {
        return kExitBadInput;
    }
    return batch.verdict() == judge::Verdict::Pass ? kExitOk : kExitFailure;
}

const bool registered = registerCommand(
    {"report", kSynopsis, "judge recordings against a datasheet spec: PDF and summary", &run});

} // namespace
} // namespace imutester::cli
