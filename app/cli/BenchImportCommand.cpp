// imutester-cli bench-import: opening big files through the store importer. Parsing speed of
// recording text on 1 and N threads; then, each in a child process so that its peak memory is
// its own: the first import of the file (into a fresh cache), the reopen (the cache hit), and
// `adev` of all nine axes (cold, then with its cache). A benchmark, not a test: the figures go
// to docs/benchmarks.md ("Opening big files").
#include "Command.h"

#include "cli/ArgParser.h"
#include "io/InputError.h"
#include "io/JsonWriter.h"
#include "store/TableImport.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace imutester::cli {
namespace {

using Clock = std::chrono::steady_clock;

constexpr const char* kSynopsis =
    "bench-import [FILE] [--rows N] [--threads N] [--keep-cache] [--format text|json]";

// A recording as core/recording writes it, with the simulated board's magnitudes in counts.
void writeRecording(const std::string& path, std::int64_t rows) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << "# IMUTester recording\n# format: imutester-recording 1\n# poll_hz: 1000\n"
           "# rate_hz: 1000\n# accel_scale_g_per_lsb: 0.0039\n# gyro_scale_dps_per_lsb: 0.00875\n"
           "# mag_scale_gauss_per_lsb: 0.0009174311926605505\n"
           "seq,t_us,ax,ay,az,gx,gy,gz,mx,my,mz\n";
    std::mt19937 random(8);
    std::normal_distribution<double> noise(0.0, 1.0);
    const int mean[9] = {-4, 2, 254, 0, 0, 0, 275, -2, -476};
    const double sigma[9] = {2, 2, 2, 60, 60, 60, 1, 1, 1};
    std::string buffer;
    char line[160];
    for (std::int64_t i = 0; i < rows; ++i) {
        int n = std::snprintf(line, sizeof line, "%lld,%lld", static_cast<long long>(i),
                              static_cast<long long>(i * 1000));
        for (int k = 0; k < 9; ++k) {
            n += std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n), ",%d",
                               mean[k] + static_cast<int>(sigma[k] * noise(random)));
        }
        buffer.append(line, static_cast<std::size_t>(n)).push_back('\n');
        if (buffer.size() > (1 << 20)) {
            out << buffer;
            buffer.clear();
        }
    }
    out << buffer;
    if (!out) {
        throw std::runtime_error("cannot write " + path);
    }
}

struct Run {
    double wall = 0.0;   // s
    double cpu = 0.0;    // s, user + system
    double peakMb = 0.0; // the child's peak resident set (VmHWM: mapped file pages included)
};

// Runs imutester-cli with args in a child (its own resident set), environment plus env.
Run runChild(const std::vector<std::string>& args, const std::vector<std::string>& env) {
    const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
    std::vector<std::string> all{self};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : all) {
        argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    std::vector<std::string> envStrings = env;
    std::vector<char*> envp;
    for (std::string& e : envStrings) {
        envp.push_back(e.data());
    }
    for (char** e = environ; *e != nullptr; ++e) {
        envp.push_back(*e);
    }
    envp.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    const auto start = Clock::now();
    const int spawned =
        posix_spawn(&pid, self.c_str(), &actions, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&actions);
    if (spawned != 0) {
        throw std::runtime_error("cannot start " + self + ": " + std::strerror(spawned));
    }
    int status = 0;
    rusage usage{};
    if (::wait4(pid, &status, 0, &usage) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        throw std::runtime_error("imutester-cli " + args.front() + " failed");
    }
    Run r;
    r.wall = std::chrono::duration<double>(Clock::now() - start).count();
    r.cpu = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
            static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) * 1e-6;
    r.peakMb = static_cast<double>(usage.ru_maxrss) / 1024.0;
    return r;
}

// Parsing speed: the file imported without a cache (the store goes to a temporary folder).
double importMbPerSecond(const std::string& path, unsigned threads, std::uint64_t bytes) {
    store::ImportOptions options;
    options.useCache = false;
    options.threads = threads;
    const auto start = Clock::now();
    const store::ImportedTable t = store::importTable(path, options);
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    if (t.table.rows == 0) {
        throw std::runtime_error("no rows");
    }
    return static_cast<double>(bytes) / 1e6 / seconds;
}

void field(io::JsonWriter& json, const char* name, const Run& r) {
    json.key(name)
        .beginObject()
        .field("wall_s", r.wall)
        .field("cpu_s", r.cpu)
        .field("peak_rss_mb", r.peakMb)
        .endObject();
}

int run(CommandContext& context) {
    ArgParser args("bench-import",
                   {{"rows", true, "N", "rows of the generated recording without FILE (5000000)"},
                    {"threads", true, "N", "threads of the parallel import (default: all cores)"},
                    {"keep-cache", false, "", "leave the benchmark's cache folder in /tmp"},
                    {"step", true, "import", "internal: one step, in a child process"},
                    {"cache", true, "DIR", "internal: the child's cache folder"},
                    {"format", true, "text|json", "output format (default text)"},
                    {"help", false, "", "show this help"}});
    args.parse(context.args);
    if (args.has("help")) {
        context.out << "Usage: imutester-cli " << kSynopsis << "\n\n" << args.usage();
        return kExitOk;
    }
    if (args.positional().size() > 1) {
        throw io::InputError("bench-import takes at most one FILE (see --help)");
    }
    const std::int64_t threadOption = args.integerOr("threads", 0);
    if (threadOption < 0 || threadOption > 64) {
        throw io::InputError("--threads must be between 0 (all cores) and 64");
    }
    const auto threads = threadOption > 0 ? static_cast<unsigned>(threadOption)
                                          : std::max(1u, std::thread::hardware_concurrency());
    if (args.has("step")) {
        store::ImportOptions options;
        options.cacheFolder = args.valueOr("cache", "");
        options.threads = threads;
        (void)store::importTable(args.positional().at(0), options);
        return kExitOk;
    }
    const std::string format = args.choiceOr("format", {"text", "json"}, "text");
    const std::string work = (std::filesystem::temp_directory_path() /
                              ("imutester-bench-import-" + std::to_string(::getpid())))
                                 .string();
    std::filesystem::create_directories(work);
    std::string path;
    if (args.positional().empty()) {
        path = work + "/recording.csv";
        writeRecording(path, args.integerOr("rows", 5'000'000));
    } else {
        path = args.positional()[0];
    }
    const std::uint64_t bytes = std::filesystem::file_size(path);

    const std::string cache = work + "/cache";
    const std::string threadText = std::to_string(threads);
    const Run first = runChild(
        {"bench-import", path, "--step", "import", "--cache", cache, "--threads", threadText}, {});
    const Run reopen = runChild(
        {"bench-import", path, "--step", "import", "--cache", cache, "--threads", threadText}, {});
    // adev as a user runs it: its default cache folder (here under the benchmark's folder).
    const std::vector<std::string> adev{
        "adev",     path,   "--column", "ax,ay,az,gx,gy,gz,mx,my,mz",
        "--format", "json", "--output", "/dev/null"};
    const std::vector<std::string> env{"XDG_CACHE_HOME=" + work + "/xdg"};
    const Run adevCold = runChild(adev, env);
    const Run adevCached = runChild(adev, env);
    // In this process only after the children: a child's peak resident set starts from its
    // parent's at the spawn (Linux carries the high-water mark across exec).
    const double mbOne = importMbPerSecond(path, 1, bytes);
    const double mbAll = importMbPerSecond(path, threads, bytes);
    if (!args.has("keep-cache")) {
        std::filesystem::remove_all(work);
    }

    if (format == "json") {
        io::JsonWriter json;
        json.beginObject()
            .field("file", path)
            .field("bytes", static_cast<std::int64_t>(bytes))
            .field("threads", static_cast<std::int64_t>(threads))
            .field("import_mb_per_s_1_thread", mbOne)
            .field("import_mb_per_s", mbAll);
        field(json, "first_import", first);
        field(json, "reopen", reopen);
        field(json, "adev_nine_columns_cold", adevCold);
        field(json, "adev_nine_columns_cached", adevCached);
        json.endObject();
        context.out << json.str() << '\n';
        return kExitOk;
    }
    const auto line = [&](const char* what, const Run& r) {
        char text[200];
        std::snprintf(text, sizeof text, "%-28s %7.2f s wall, %7.2f s CPU, peak %7.0f MB\n", what,
                      r.wall, r.cpu, r.peakMb);
        context.out << text;
    };
    char text[200];
    std::snprintf(text, sizeof text,
                  "%s: %.0f MB; import %.0f MB/s on 1 thread, %.0f MB/s on %u (no cache)\n",
                  path.c_str(), static_cast<double>(bytes) / 1e6, mbOne, mbAll, threads);
    context.out << text;
    line("first import (to the cache)", first);
    line("reopen (cache hit)", reopen);
    line("adev, nine columns, cold", adevCold);
    line("adev, nine columns, cached", adevCached);
    return kExitOk;
}

const bool registered = registerCommand(
    {"bench-import", kSynopsis,
     "benchmark opening big files: parse speed, import, reopen and adev of nine columns", &run});

} // namespace
} // namespace imutester::cli
