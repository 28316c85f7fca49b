#include "logs/LogReader.h"

#include "io/InputError.h"
#include "logs/ByteSource.h"
#include "logs/CsvLogReader.h"
#include "logs/LogSink.h"
#include "logs/McapReader.h"
#include "logs/Ros2SqliteReader.h"
#include "logs/RosBagReader.h"
#include "logs/TimingQuality.h"
#include "logs/ULogReader.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

namespace imutester::logs {
namespace {

namespace fs = std::filesystem;

std::string head(const std::string& path, std::size_t n) {
    std::ifstream in(path, std::ios::binary);
    std::string bytes(n, '\0');
    in.read(bytes.data(), static_cast<std::streamsize>(n));
    bytes.resize(static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
    return bytes;
}

std::string readSmallFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::string text;
    char buffer[4096];
    while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
        text.append(buffer, static_cast<std::size_t>(in.gcount()));
        if (text.size() > (1U << 22)) {
            throw io::InputError(path, 0, 0, "larger than 4 MiB: not a rosbag2 metadata.yaml");
        }
    }
    return text;
}

std::optional<LogFormat> formatOfBytes(const std::string& bytes, const std::string& path) {
    if (bytes.starts_with(std::string("ULog\x01\x12\x35", 7))) {
        return LogFormat::ULog;
    }
    if (bytes.starts_with("#ROSBAG V")) {
        return LogFormat::RosBag;
    }
    if (bytes.starts_with("\x89MCAP")) {
        return LogFormat::Mcap;
    }
    if (bytes.starts_with(std::string("SQLite format 3\0", 16))) {
        return LogFormat::Ros2Sqlite;
    }
    const std::string ext = fs::path(path).extension().string();
    if ((ext == ".csv" || ext == ".txt" || ext.empty()) && looksLikeTimestampCsv(bytes)) {
        return LogFormat::TimestampCsv;
    }
    return std::nullopt;
}

// The storage files of a rosbag2 directory, and its metadata's message counts.
BagMetadata bagDirectory(const std::string& dir) {
    const fs::path meta = fs::path(dir) / "metadata.yaml";
    BagMetadata m = parseBagMetadata(readSmallFile(meta.string()));
    if (m.files.empty()) {
        // metadata.yaml without file list: every storage file of the directory.
        std::vector<std::string> found;
        for (const auto& entry : fs::directory_iterator(dir)) {
            const std::string ext = entry.path().extension().string();
            if (ext == ".db3" || ext == ".mcap") {
                found.push_back(entry.path().filename().string());
            }
        }
        std::sort(found.begin(), found.end());
        m.files = found;
    }
    for (std::string& f : m.files) {
        if (f.find("..") != std::string::npos || fs::path(f).is_absolute()) {
            throw io::InputError(meta.string(), 0, 0,
                                 "relative_file_paths entry '" + f + "' leaves the bag directory");
        }
        f = (fs::path(dir) / f).string();
    }
    if (m.files.empty()) {
        throw io::InputError(dir, 0, 0, "rosbag2 directory without .db3 or .mcap files");
    }
    return m;
}

void readInto(const std::string& path, LogFormat format, LogSink& sink) {
    switch (format) {
    case LogFormat::ULog: {
        FileSource src(path, sink.report());
        readULog(src, sink);
        return;
    }
    case LogFormat::RosBag: {
        FileSource src(path, sink.report());
        readRosBag(src, sink);
        return;
    }
    case LogFormat::Mcap: {
        FileSource src(path, sink.report());
        readMcap(src, sink);
        return;
    }
    case LogFormat::Ros2Sqlite:
        readRos2Sqlite(path, sink);
        return;
    case LogFormat::TimestampCsv:
        return;
    }
}

// Reads a file or a rosbag2 directory (its files in order) into sink; cross-checks the
// metadata's counts when the caller passes them.
void readAll(const std::string& path, LogFormat format, LogSink& sink,
             std::vector<std::pair<std::string, std::uint64_t>>* counts) {
    if (fs::is_directory(path)) {
        BagMetadata m = bagDirectory(path);
        for (const std::string& file : m.files) {
            const auto f = formatOfBytes(head(file, 64), file);
            if (!f || (*f != LogFormat::Mcap && *f != LogFormat::Ros2Sqlite)) {
                throw io::InputError(file, 0, 0, "neither a rosbag2 SQLite nor an MCAP file");
            }
            readInto(file, *f, sink);
        }
        if (counts) {
            *counts = m.counts;
        }
        return;
    }
    readInto(path, format, sink);
    if (counts && format == LogFormat::Ros2Sqlite) {
        // A .db3 next to its metadata.yaml: use the counts as a cross-check.
        const fs::path meta = fs::path(path).parent_path() / "metadata.yaml";
        std::error_code ec;
        if (fs::is_regular_file(meta, ec)) {
            *counts = parseBagMetadata(readSmallFile(meta.string())).counts;
        }
    }
}

LogContents csvContents(const std::string& path, const std::optional<TimeUnit>& unit,
                        const ReadProgress* report) {
    // Listing keeps no value: the rows go to a sink that drops them.
    struct Drop final : RowSink {
        void columns(const std::vector<LogColumn>&) override {}
        void row(std::int64_t, const std::vector<double>&) override {}
    } drop;
    ReadOptions streamed;
    streamed.rows = &drop;
    FileSource src(path, report);
    CsvTimeUnit how;
    const LogTable t = readTimestampCsv(src, unit, &how, &streamed);
    LogContents c;
    c.source = path;
    c.format = LogFormat::TimestampCsv;
    TopicInfo info;
    info.name = "csv";
    info.type = "csv (time " + std::string(timeUnitName(how.unit)) + ", unit from " + how.how + ")";
    info.messages = t.rows();
    if (const double interval = nominalIntervalS(t.time); interval > 0.0) {
        info.nominalRateHz = 1.0 / interval;
    }
    info.firstNs = t.originNs;
    const double spanNs = std::min(t.time.back() * 1e9, 9e18);
    if (__builtin_add_overflow(t.originNs, static_cast<std::int64_t>(spanNs), &info.lastNs)) {
        info.lastNs = t.originNs;
    }
    for (const LogColumn& col : t.info) {
        info.fields.push_back(col.name);
        if (!col.axis.empty()) {
            info.axes.push_back(col.axis);
        }
    }
    c.topics.push_back(info);
    c.warnings = t.warnings;
    return c;
}

void checkCounts(const std::vector<std::pair<std::string, std::uint64_t>>& counts,
                 const std::vector<TopicInfo>& topics, std::vector<std::string>& warnings) {
    for (const auto& entry : counts) {
        const std::string& name = entry.first;
        const std::uint64_t count = entry.second;
        const auto it = std::find_if(topics.begin(), topics.end(),
                                     [&name](const TopicInfo& t) { return t.name == name; });
        const std::uint64_t seen = it == topics.end() ? 0 : it->messages + it->undecoded;
        if (seen != count) {
            warnings.push_back("metadata.yaml counts " + std::to_string(count) + " messages on " +
                               name + ", the storage holds " + std::to_string(seen));
        }
    }
}

LogFormat formatOrThrow(const std::string& path) {
    const auto f = detectFormat(path);
    if (!f) {
        throw io::InputError(path, 0, 0,
                             "not a log this reader knows (PX4 ULog, ROS 1 bag v2.0, MCAP, rosbag2 "
                             "SQLite or directory, timestamped CSV)");
    }
    return *f;
}

} // namespace

std::optional<LogFormat> detectFormat(const std::string& path) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
        if (!fs::is_regular_file(fs::path(path) / "metadata.yaml", ec)) {
            return std::nullopt;
        }
        const BagMetadata m =
            parseBagMetadata(readSmallFile((fs::path(path) / "metadata.yaml").string()));
        return m.storage == "mcap" ? LogFormat::Mcap : LogFormat::Ros2Sqlite;
    }
    if (!fs::is_regular_file(path, ec)) {
        return std::nullopt;
    }
    return formatOfBytes(head(path, 512), path);
}

bool isLogFile(const std::string& path) {
    return detectFormat(path).has_value();
}

LogContents listTopics(const std::string& path, const ReadProgress* report) {
    const LogFormat format = formatOrThrow(path);
    if (format == LogFormat::TimestampCsv) {
        return csvContents(path, std::nullopt, report);
    }
    LogSink sink(path, format, nullptr);
    sink.setReport(report);
    std::vector<std::pair<std::string, std::uint64_t>> counts;
    readAll(path, format, sink, &counts);
    LogContents c = sink.contents();
    checkCounts(counts, c.topics, c.warnings);
    return c;
}

LogTable readTopic(const std::string& path, const ReadOptions& options) {
    const LogFormat format = formatOrThrow(path);
    if (format == LogFormat::TimestampCsv) {
        FileSource src(path, options.report);
        return readTimestampCsv(src, options.csvTimeUnit, nullptr, &options);
    }
    ReadOptions read = options;
    if (read.topic.empty()) {
        const LogContents c = listTopics(path, options.report);
        const auto k = c.proposedImuTopic();
        if (!k) {
            throw c.noImuTopicError();
        }
        read.topic = c.topics[*k].name;
    }
    LogSink sink(path, format, &read);
    sink.setReport(options.report);
    readAll(path, format, sink, nullptr);
    return sink.table();
}

} // namespace imutester::logs
