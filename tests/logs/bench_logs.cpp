// Read throughput of the log readers (core/logs) on ~1 GB logs written with the independent
// writers of LogWriters.h: for each format, the file is written, then read in a child process
// three times (listing every topic, reading the IMU topic, and the IMU topic into a store, as the
// window and the CLI open it), with the wall time, MB/s, messages/s
// and the child's peak resident memory. The file is read hot (just written: in the page cache).
// Usage: bench_logs [DIR (default /tmp)] [MiB (default 1024)] [FORMAT...]
// Not a test: its figures go to docs/benchmarks.md.
#include "LogWriters.h"

#include "logs/LogReader.h"
#include "logstore/LogStore.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace imutester;
using namespace imutester::test::logwriters;
namespace fs = std::filesystem;

namespace {

constexpr double kRate = 400.0;
constexpr std::size_t kBlock = 20000;

std::int64_t blockStart(std::size_t block) {
    return 1'700'000'000'000'000'000 +
           static_cast<std::int64_t>(block * kBlock) * static_cast<std::int64_t>(1e9 / kRate);
}

void append(std::ofstream& out, const Bytes& b, std::size_t from, std::size_t to) {
    out.write(reinterpret_cast<const char*>(b.data() + from),
              static_cast<std::streamsize>(to - from));
}

std::uint64_t bagIndexPos(const Bytes& b) {
    const std::string key = "index_pos=";
    const auto it = std::search(b.begin(), b.end(), key.begin(), key.end());
    std::uint64_t v = 0;
    std::memcpy(&v, &*(it + static_cast<long>(key.size())), 8);
    return v;
}

// Writes a log of about targetBytes, in blocks of samples (the writers build a block in memory).
std::string writeLog(const std::string& dir, const std::string& format, std::uint64_t targetBytes) {
    const std::string ext = format.starts_with("bag")    ? ".bag"
                            : format.starts_with("mcap") ? ".mcap"
                            : format == "ulog"           ? ".ulg"
                            : format == "db3"            ? ".db3"
                                                         : ".csv";
    const std::string path = dir + "/bench_" + format + ext;
    if (format == "db3") {
        // rosbag2 SQLite: one database, ~350 bytes a message.
        const std::size_t n = static_cast<std::size_t>(targetBytes / 420);
        SqliteOptions o;
        o.metadataYaml = false;
        return sqliteBag(dir, "bench_db3", makeSamples(n, kRate, 1, blockStart(0)), o);
    }
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    std::uint64_t written = 0;
    Bytes last;
    for (std::size_t block = 0; written < targetBytes; ++block) {
        const std::vector<ImuSample> s = makeSamples(kBlock, kRate, block + 1, blockStart(block));
        const bool first = block == 0;
        if (format == "ulog") {
            static const std::size_t definitions = ulog({}).size();
            const Bytes b = ulog(s);
            append(out, b, first ? 0 : definitions, b.size());
            written += b.size();
        } else if (format.starts_with("mcap")) {
            const std::string c = format == "mcap-zstd"  ? "zstd"
                                  : format == "mcap-lz4" ? "lz4"
                                                         : "";
            last = mcap(s, c, false, 1000);
            // magic + header record at the start, data end + footer + magic at the end.
            const std::size_t head = 8 + 9 + 8 + 4 + 21;
            append(out, last, first ? 0 : head, last.size() - 50);
            written += last.size();
        } else if (format.starts_with("bag")) {
            const std::string c = format.substr(4);
            last = rosbag(s, c, 2000);
            append(out, last, first ? 0 : 13 + 4096, bagIndexPos(last));
            written += last.size();
        } else {
            const std::string text = euroc(s);
            const std::size_t from = first ? 0 : text.find('\n') + 1;
            out.write(text.data() + from, static_cast<std::streamsize>(text.size() - from));
            written += text.size();
        }
    }
    if (format.starts_with("mcap")) {
        append(out, last, last.size() - 50, last.size());
    } else if (format.starts_with("bag")) {
        append(out, last, bagIndexPos(last), last.size());
    }
    return path;
}

// In the child: lists the log (every message of every topic decoded) and prints "seconds
// messages".
int listChild(const std::string& path) {
    const auto t0 = std::chrono::steady_clock::now();
    std::uint64_t messages = 0;
    for (const logs::TopicInfo& t : logs::listTopics(path).topics) {
        messages += t.messages;
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%.6f %llu\n", s, static_cast<unsigned long long>(messages));
    return 0;
}

// In the child: reads one topic (one pass) and prints "seconds samples".
int readChild(const std::string& path, const std::string& topic) {
    const auto t0 = std::chrono::steady_clock::now();
    logs::ReadOptions o;
    o.topic = topic;
    const logs::LogTable t = logs::readTopic(path, o);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%.6f %zu\n", s, t.rows());
    return 0;
}

// In the child: the topic into a store (logstore::importLog, streaming, no cache: the store is
// built in a temporary folder and deleted) and prints "seconds samples".
int storeChild(const std::string& path, const std::string& topic) {
    const auto t0 = std::chrono::steady_clock::now();
    logs::ReadOptions o;
    o.topic = topic;
    store::ImportOptions options;
    options.useCache = false;
    const store::ImportedTable t = logstore::importLog(path, o, options);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%.6f %zu\n", s, t.store->rows());
    return 0;
}

struct Run {
    double seconds = 0;
    unsigned long long messages = 0;
    long peakKiB = 0;
};

Run spawn(const std::string& self, const std::vector<std::string>& args) {
    int pipefd[2];
    if (pipe(pipefd) != 0) {
        std::exit(1);
    }
    const pid_t pid = fork();
    if (pid == 0) {
        dup2(pipefd[1], 1);
        std::vector<char*> argv;
        argv.push_back(const_cast<char*>(self.c_str()));
        for (const std::string& a : args) {
            argv.push_back(const_cast<char*>(a.c_str()));
        }
        argv.push_back(nullptr);
        execv(self.c_str(), argv.data());
        _exit(127);
    }
    close(pipefd[1]);
    char buffer[256] = {};
    const ssize_t n = read(pipefd[0], buffer, sizeof buffer - 1);
    close(pipefd[0]);
    int status = 0;
    rusage usage{};
    wait4(pid, &status, 0, &usage);
    Run r;
    if (n > 0) {
        std::sscanf(buffer, "%lf %llu", &r.seconds, &r.messages);
    }
    r.peakKiB = usage.ru_maxrss;
    return r;
}

} // namespace

int main(int argc, char** argv) {
    if (argc >= 3 && std::string(argv[1]) == "--list") {
        return listChild(argv[2]);
    }
    if (argc >= 4 && std::string(argv[1]) == "--read") {
        return readChild(argv[2], argv[3]);
    }
    if (argc >= 4 && std::string(argv[1]) == "--store") {
        return storeChild(argv[2], argv[3]);
    }
    const std::string dir = argc > 1 ? argv[1] : "/tmp";
    const std::uint64_t mib = argc > 2 ? std::stoull(argv[2]) : 1024;
    std::vector<std::string> formats;
    for (int k = 3; k < argc; ++k) {
        formats.emplace_back(argv[k]);
    }
    if (formats.empty()) {
        formats = {"ulog",      "bag-none", "bag-lz4", "bag-bz2", "mcap-none",
                   "mcap-zstd", "mcap-lz4", "db3",     "csv"};
    }
    const std::string self = fs::canonical("/proc/self/exe").string();
    std::printf(
        "| format | file MB | list: s | MB/s | messages/s | peak MB | read IMU topic: s | MB/s "
        "| samples/s | peak MB | into a store: s | MB/s | peak MB |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const std::string& f : formats) {
        const std::string path = writeLog(dir, f, mib << 20);
        ::sync(); // the reads below do not compete with the write-back of the file
        const double mb = static_cast<double>(fs::file_size(path)) / 1e6;
        const std::string topic = f == "ulog"             ? "sensor_combined"
                                  : f.starts_with("bag")  ? "/imu/data"
                                  : f.starts_with("mcap") ? "/imu"
                                  : f == "db3"            ? "/imu/data_raw"
                                                          : "csv";
        const Run list = spawn(self, {"--list", path});
        const Run read = spawn(self, {"--read", path, topic});
        const Run stored = spawn(self, {"--store", path, topic});
        std::printf("| %s | %.0f | %.2f | %.0f | %.3g | %.0f | %.2f | %.0f | %.3g | %.0f | %.2f | "
                    "%.0f | %.0f |\n",
                    f.c_str(), mb, list.seconds, mb / list.seconds,
                    static_cast<double>(list.messages) / list.seconds,
                    static_cast<double>(list.peakKiB) / 1024.0, read.seconds, mb / read.seconds,
                    static_cast<double>(read.messages) / read.seconds,
                    static_cast<double>(read.peakKiB) / 1024.0, stored.seconds, mb / stored.seconds,
                    static_cast<double>(stored.peakKiB) / 1024.0);
        std::fflush(stdout);
        if (std::getenv("BENCH_LOGS_KEEP") == nullptr) {
            fs::remove(path);
        }
    }
    return 0;
}
