// imutester-cli procedure: the seed paper's applicability procedure, headless, on a board that
// takes commands (RATE and POSE: the simulator rotates itself).
#include "BoardLink.h"
#include "Command.h"
#include "Version.h"

#include "acquisition/AcquisitionSession.h"
#include "cli/ArgParser.h"
#include "io/InputError.h"
#include "procedure/ProcedureAnalysis.h"
#include "procedure/ProcedureDriver.h"
#include "procedure/ProcedureReport.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <thread>
#include <utility>

namespace imutester::cli {
namespace {

std::size_t countOption(const ArgParser& args, const std::string& name, std::int64_t fallback,
                        std::int64_t minimum, std::int64_t maximum) {
    const std::int64_t value = args.integerOr(name, fallback);
    if (value < minimum || value > maximum) {
        throw io::InputError("--" + name + ": " + std::to_string(value) + " is outside " +
                             std::to_string(minimum) + ".." + std::to_string(maximum));
    }
    return static_cast<std::size_t>(value);
}

std::string progressLine(const procedure::ProcedureDriver& driver) {
    const procedure::DriverStatus s = driver.status();
    char text[256];
    std::snprintf(text, sizeof text,
                  "%3.0f %% done, about %.0f s left, %zu of %zu poses: ", 100.0 * s.progress,
                  s.secondsLeft, s.posesDone, driver.settings().poses);
    std::string line = text;
    line += s.prompt;
    if (s.pointsNeeded > 0) {
        line += " (" + std::to_string(s.points) + "/" + std::to_string(s.pointsNeeded) + ")";
    }
    return line;
}

// The stepping and the analysis the options ask for (their ranges checked).
std::pair<procedure::DriverSettings, procedure::AnalysisSettings>
procedureSettings(const ArgParser& args, const std::string& port) {
    const auto f1 = args.number("f1");
    if (!f1) {
        throw io::InputError("--f1 is required (the first sample frequency in Hz)");
    }
    procedure::DriverSettings driver;
    driver.f1Hz = *f1;
    driver.steps = countOption(args, "steps", 3, 1, 20);
    if (!(driver.f1Hz >= 0.1) || driver.f1Hz * static_cast<double>(driver.steps) > 10000.0) {
        throw io::InputError("--f1: the rates f1 .. steps f1 must lie within 0.1..10000 Hz");
    }
    driver.poses = countOption(args, "poses", 6, 2, 1000);
    driver.staticPoints = countOption(args, "points", 16000, 16000, 100'000'000);
    driver.posePoints = countOption(args, "pose-points", 300, 32, 10'000'000);
    driver.seed = static_cast<std::uint64_t>(args.integerOr("seed", 1));
    driver.port = port;
    driver.appVersion = kVersion;
    procedure::AnalysisSettings analysis;
    analysis.dm = static_cast<std::int64_t>(countOption(args, "dm", 1, 1, 1'000'000));
    analysis.columns = countOption(args, "columns", 8, 1, 1000);
    const std::int64_t largest = 1 + static_cast<std::int64_t>(analysis.columns - 1) * analysis.dm;
    if (static_cast<std::int64_t>(driver.posePoints) < 2 * largest) {
        throw io::InputError("--pose-points: " + std::to_string(driver.posePoints) +
                             " points give fewer than two averages of the largest factor m = " +
                             std::to_string(largest));
    }
    return {driver, analysis};
}

// Steps the procedure until it ends (or is interrupted, or the board goes), with a progress
// line on standard error every 10 s.
void pumpProcedure(procedure::ProcedureDriver& run, acquisition::AcquisitionSession& session,
                   std::chrono::steady_clock::time_point wallStart, std::ostream& err) {
    auto lastReport = wallStart;
    while (!run.finished()) {
        if (interrupted()) {
            run.abort("interrupted");
            break;
        }
        if (session.finished() && session.state() != acquisition::SessionState::Failed) {
            run.abort("the session ended: " + session.lastError());
            break;
        }
        run.pump();
        const auto now = std::chrono::steady_clock::now();
        if (now - lastReport > std::chrono::seconds(10)) {
            err << "imutester-cli procedure: " << progressLine(run) << '\n';
            lastReport = now;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
}

// The verdicts on standard output: text, or procedureJson.
void writeVerdicts(std::ostream& out, const std::string& format,
                   const procedure::ProcedureResult& result, const std::string& folder,
                   std::size_t recordings, std::size_t restarts) {
    if (format == "json") {
        out << procedure::procedureJson(result) << '\n';
    } else {
        char line[160];
        for (std::size_t i = 0; i < result.frequenciesHz.size(); ++i) {
            std::snprintf(line, sizeof line, "f%zu = %g Hz: %s: ", i + 1, result.frequenciesHz[i],
                          result.verdicts[i].applicable ? "applicable" : "not applicable");
            out << line << result.verdicts[i].reason << '\n';
        }
        const std::size_t col = result.best.col;
        out << "best cell: f" << result.best.row + 1 << ", "
            << (col < result.factors.size() ? "m = " + std::to_string(result.factors[col])
                                            : std::string("the curve's maximum"))
            << "\nreport: " << folder << " (" << recordings << " recordings, " << restarts
            << " restarted)\n";
    }
}

int runProcedure(CommandContext& context) {
    ArgParser args(
        "procedure",
        {{"port", true, "PORT", "serial port or pseudo-terminal of a board that takes commands"},
         {"baud", true, "B", "baud rate (default 115200)"},
         {"f1", true, "HZ", "first sample frequency; f_i = i f1"},
         {"steps", true, "N", "number of sample frequencies (default 3)"},
         {"poses", true, "N", "number of poses (default 6)"},
         {"dm", true, "K", "step of the averaging factor: m = 1, 1+K, ... (default 1)"},
         {"columns", true, "N", "averaging factors per row (default 8)"},
         {"points", true, "N", "points per static recording, at least 16000 (default 16000)"},
         {"pose-points", true, "N", "points per pose and frequency (default 300)"},
         {"seed", true, "K", "seed of the commanded poses (default 1)"},
         {"output", true, "DIR", "report folder: recordings, matrices, report.json"},
         {"format", true, "text|json", "summary format (default text)"},
         {"give-up", true, "S", "stop when the board stays away S seconds (default 30)"},
         {"help", false, "", "show this help"}});
    args.parse(context.args);
    if (args.has("help")) {
        context.out << "Usage: imutester-cli procedure --port P --f1 HZ [--steps 3] [--poses 6] "
                       "[--dm K] --output DIR [--format json]\n\nRuns the seed paper's rotation "
                       "test (docs/procedure.md) on a board that takes RATE and\nPOSE commands "
                       "and prints {\"frequencies\": [...], \"results\": [[...]], \"best\": "
                       "{\"row\": i,\n\"col\": j}, \"applicable\": [...], \"prediction_ratio\": "
                       "[[...]]}. Progress goes to stderr.\n\n"
                    << args.usage();
        return kExitOk;
    }
    rejectPositional(args);
    acquisition::SessionSettings settings;
    readBoardLink(args, settings);
    const std::string output = requiredValue(args, "output", "the report folder");
    auto [driver, analysis] = procedureSettings(args, settings.port.port);
    const std::string format = args.choiceOr("format", {"text", "json"}, "text");

    std::error_code error;
    const std::filesystem::path folder(output);
    std::filesystem::create_directories(folder / "recordings", error);
    if (error) {
        context.err << "imutester-cli procedure: cannot create " << (folder / "recordings").string()
                    << ": " << error.message() << '\n';
        return kExitFailure;
    }
    driver.recordingsFolder = (folder / "recordings").string();

    settings.recordingPath = (folder / "session.csv").string();
    settings.appVersion = kVersion;
    // The board may power up polling fast; the first rate is set before any sample is kept.
    char rate[64];
    std::snprintf(rate, sizeof rate, "RATE %g", driver.f1Hz);
    settings.startupCommands = {rate};

    catchInterrupts();
    const auto wallStart = std::chrono::steady_clock::now();
    acquisition::AcquisitionSession session(settings);
    if (!startSession(session, "procedure", context.err)) {
        return kExitFailure;
    }
    procedure::ProcedureDriver run(session, driver);
    pumpProcedure(run, session, wallStart, context.err);
    session.stop();
    const procedure::DriverStatus status = run.status();
    if (status.step == procedure::DriverStep::Failed) {
        context.err << "imutester-cli procedure: " << settings.port.port << ": " << status.error
                    << '\n';
        return kExitFailure;
    }
    const procedure::ProcedureResult result =
        procedure::analyseProcedure(run.recordings(), analysis);
    try {
        (void)procedure::writeReportFiles(folder.string(), result);
    } catch (const std::runtime_error& e) {
        context.err << "imutester-cli procedure: " << e.what() << '\n';
        return kExitFailure;
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
    writeVerdicts(context.out, format, result, folder.string(), run.recordingFiles().size(),
                  status.restarts);
    context.err << "imutester-cli procedure: done in " << std::lround(wall) << " s wall\n";
    return kExitOk;
}

const bool registered = registerCommand(
    {"procedure",
     "procedure --port P --f1 HZ [--steps 3] [--poses 6] [--dm K] --output DIR [--format json]",
     "the seed paper's applicability procedure (rotation test and prediction check), headless",
     runProcedure});

} // namespace
} // namespace imutester::cli
