// imutester-cli bench-parse: throughput of the board-line decoder and CPU use of a 1 kHz
// acquisition from imutester-sim over a pseudo-terminal. A benchmark, not a test: the figures
// go to docs/benchmarks.md ("Acquisition").
#include "Command.h"
#include "Version.h"

#include "acquisition/AcquisitionSession.h"
#include "cli/ArgParser.h"
#include "io/InputError.h"
#include "io/JsonWriter.h"
#include "protocol/StreamDecoder.h"
#include "sim/Board.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <thread>

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace imutester::cli {
namespace {

using Clock = std::chrono::steady_clock;

struct CountingSink final : protocol::DecoderSink {
    std::uint64_t samples = 0;
    double checksum = 0.0; // keeps the optimiser from dropping the work
    void sample(const protocol::Sample& s) override {
        ++samples;
        checksum += s.axes[8];
    }
};

double cpuSeconds() {
    rusage usage{};
    ::getrusage(RUSAGE_SELF, &usage);
    return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
           static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) * 1e-6;
}

// Lines per second through StreamDecoder, fed in 1 KiB chunks as the reader thread delivers
// them; the best of several passes.
double decoderLinesPerSecond(const std::string& bytes, std::uint64_t lines, int passes) {
    double best = 0.0;
    for (int p = 0; p < passes; ++p) {
        CountingSink sink;
        protocol::StreamDecoder decoder(sink);
        const auto start = Clock::now();
        for (std::size_t i = 0; i < bytes.size(); i += 1024) {
            decoder.feed(std::string_view(bytes).substr(i, 1024));
        }
        const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
        if (sink.samples != lines) {
            throw std::runtime_error("decoder lost lines in the benchmark");
        }
        best = std::max(best, static_cast<double>(lines) / seconds);
    }
    return best;
}

// Runs imutester-sim at pollHz for seconds and records it as `record` does; returns the CPU
// share of one core used by this process (reader + worker threads).
double acquisitionCpuPercent(const std::string& simPath, double pollHz, double seconds,
                             std::uint64_t& rows, std::uint64_t& malformed) {
    const std::string link = "/tmp/imutester-bench-" + std::to_string(::getpid());
    const std::string rate = std::to_string(pollHz);
    const std::string duration = std::to_string(seconds + 5.0);
    std::vector<std::string> args{simPath, "--link",     link,    "--poll-rate",
                                  rate,    "--duration", duration};
    std::vector<char*> argv;
    for (std::string& a : args) {
        argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    const int spawned = posix_spawn(&pid, simPath.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (spawned != 0) {
        throw std::runtime_error("cannot start " + simPath + ": " + std::strerror(spawned));
    }
    for (int i = 0; i < 500 && !std::filesystem::is_symlink(link); ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    acquisition::SessionSettings settings;
    settings.port.port = link;
    settings.recordingPath = link + ".csv";
    settings.stopAfterDeviceSeconds = seconds;
    settings.appVersion = kVersion;
    acquisition::AcquisitionSession session(settings);
    const double cpuStart = cpuSeconds();
    const auto wallStart = Clock::now();
    session.start();
    while (!session.finished()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    session.stop();
    const double wall = std::chrono::duration<double>(Clock::now() - wallStart).count();
    const double cpu = cpuSeconds() - cpuStart;
    ::kill(pid, SIGTERM);
    ::waitpid(pid, nullptr, 0);
    std::filesystem::remove(settings.recordingPath);
    if (session.stopReason() != acquisition::StopReason::Duration) {
        throw std::runtime_error("acquisition failed: " + session.lastError());
    }
    rows = session.counters().recordedRows;
    malformed = session.counters().decoder.malformed.total();
    return 100.0 * cpu / wall;
}

int runBenchParse(CommandContext& context) {
    ArgParser args("bench-parse",
                   {{"lines", true, "N", "lines for the decoder benchmark (default 2000000)"},
                    {"acquire-seconds", true, "S",
                     "length of the 1 kHz acquisition (default 30; "
                     "0 skips it)"},
                    {"sim", true, "PATH", "imutester-sim (default: next to imutester-cli)"},
                    {"format", true, "text|json", "output format (default text)"},
                    {"help", false, "", "show this help"}});
    args.parse(context.args);
    if (args.has("help")) {
        context.out << "Usage: imutester-cli bench-parse [--lines N] [--acquire-seconds S] "
                       "[--format json]\n\n"
                    << args.usage();
        return kExitOk;
    }
    const std::int64_t lines = args.integerOr("lines", 2'000'000);
    if (lines < 1000) {
        throw io::InputError("--lines must be at least 1000");
    }
    const double acquireSeconds = args.numberOr("acquire-seconds", 30.0);
    std::string simPath = args.valueOr("sim", "");
    if (simPath.empty()) {
        simPath = (std::filesystem::read_symlink("/proc/self/exe").parent_path() / "imutester-sim")
                      .string();
    }
    const std::string format = args.choiceOr("format", {"text", "json"}, "text");

    // Realistic lines: the simulated board at 1 kHz, with its noise and checksums.
    sim::BoardConfig config;
    sim::Board board(config);
    std::string bytes;
    bytes.reserve(static_cast<std::size_t>(lines) * 64);
    board.advanceTo(static_cast<std::uint64_t>(lines) * 1000 - 1, bytes);
    const double linesPerSecond =
        decoderLinesPerSecond(bytes, static_cast<std::uint64_t>(lines), 5);
    const double mbPerSecond =
        linesPerSecond * static_cast<double>(bytes.size()) / static_cast<double>(lines) / 1e6;

    double cpuPercent = 0.0;
    std::uint64_t rows = 0;
    std::uint64_t malformed = 0;
    if (acquireSeconds > 0.0) {
        cpuPercent = acquisitionCpuPercent(simPath, 1000.0, acquireSeconds, rows, malformed);
    }
    if (format == "json") {
        io::JsonWriter json;
        json.beginObject();
        json.field("decoder_lines_per_s", linesPerSecond);
        json.field("decoder_mb_per_s", mbPerSecond);
        json.field("acquisition_seconds", acquireSeconds);
        json.field("acquisition_rows", static_cast<std::int64_t>(rows));
        json.field("acquisition_malformed", static_cast<std::int64_t>(malformed));
        json.field("acquisition_cpu_percent", cpuPercent);
        json.endObject();
        context.out << json.str() << '\n';
    } else {
        context.out << "decoder: " << linesPerSecond << " lines/s (" << mbPerSecond
                    << " MB/s, one core)\n";
        if (acquireSeconds > 0.0) {
            context.out << "1 kHz acquisition for " << acquireSeconds << " s: " << rows << " rows, "
                        << malformed << " malformed, " << cpuPercent << " % of one core\n";
        }
    }
    return kExitOk;
}

const bool registered = registerCommand(
    {"bench-parse", "bench-parse [--lines N] [--acquire-seconds S] [--format json]",
     "benchmark the board-line decoder and the CPU use of a 1 kHz acquisition", runBenchParse});

} // namespace
} // namespace imutester::cli
