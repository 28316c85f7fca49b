#include "logs/Ros2SqliteReader.h"

#include "io/InputError.h"

#include <cstring>
#include <map>
#include <memory>
#include <sqlite3.h>
#include <stdexcept>

namespace imutester::logs {
namespace {

using Db = std::unique_ptr<sqlite3, decltype(&sqlite3_close)>;
using Statement = std::unique_ptr<sqlite3_stmt, decltype(&sqlite3_finalize)>;

Statement prepare(sqlite3* db, const char* sql) {
    sqlite3_stmt* raw = nullptr;
    if (sqlite3_prepare_v2(db, sql, -1, &raw, nullptr) != SQLITE_OK) {
        sqlite3_finalize(raw);
        return {nullptr, &sqlite3_finalize};
    }
    return {raw, &sqlite3_finalize};
}

std::string text(sqlite3_stmt* s, int column) {
    const unsigned char* t = sqlite3_column_text(s, column);
    return t == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(t));
}

void readDatabase(sqlite3* db, const std::string& name, LogSink& sink) {
    auto fail = [&](const std::string& reason) {
        throw io::InputError(name, 0, 0, reason + " (" + sqlite3_errmsg(db) + ")");
    };
    // Definitions stored by ROS 2 Jazzy and later.
    std::map<std::string, std::pair<std::string, std::string>> definitions;
    if (auto d = prepare(db, "SELECT topic_type, encoding, encoded_message_definition FROM "
                             "message_definitions")) {
        while (sqlite3_step(d.get()) == SQLITE_ROW) {
            definitions[text(d.get(), 0)] = {text(d.get(), 1), text(d.get(), 2)};
        }
    }
    auto topics = prepare(db, "SELECT id, name, type, serialization_format FROM topics");
    if (!topics) {
        fail("not a rosbag2 SQLite database: no table 'topics'");
    }
    std::map<std::int64_t, std::size_t> handles;
    int rc = 0;
    while ((rc = sqlite3_step(topics.get())) == SQLITE_ROW) {
        const std::int64_t id = sqlite3_column_int64(topics.get(), 0);
        const std::string topic = text(topics.get(), 1);
        const std::string type = text(topics.get(), 2);
        const std::string format = text(topics.get(), 3);
        std::shared_ptr<const MessageLayout> layout;
        try {
            const auto d = definitions.find(type);
            if (format != "cdr") {
                sink.warn("topic " + topic + ": serialization " + format + " is not decoded");
            } else if (d != definitions.end() && d->second.first == "ros2msg" &&
                       !d->second.second.empty()) {
                layout = compileRosLayout(type, d->second.second, RosEncoding::Cdr);
            } else if (!builtinDefinition(type, RosEncoding::Cdr).empty()) {
                layout = compileRosLayout(type, builtinDefinition(type, RosEncoding::Cdr),
                                          RosEncoding::Cdr);
            }
        } catch (const std::invalid_argument& e) {
            sink.warn("topic " + topic + " (" + type + "): " + e.what());
        }
        handles[id] = sink.declare(topic, type, std::move(layout));
    }
    if (rc != SQLITE_DONE) {
        fail("cannot read table 'topics'");
    }
    auto messages = prepare(db, "SELECT id, topic_id, timestamp, data FROM messages");
    if (!messages) {
        fail("not a rosbag2 SQLite database: no table 'messages'");
    }
    std::uint64_t orphans = 0;
    while ((rc = sqlite3_step(messages.get())) == SQLITE_ROW) {
        const auto it = handles.find(sqlite3_column_int64(messages.get(), 1));
        if (it == handles.end()) {
            ++orphans;
            continue;
        }
        const std::int64_t ns = sqlite3_column_int64(messages.get(), 2);
        if (!sink.wants(it->second)) {
            sink.message(it->second, ns, {});
            continue;
        }
        const void* blob = sqlite3_column_blob(messages.get(), 3);
        const int bytes = sqlite3_column_bytes(messages.get(), 3);
        const std::span<const std::uint8_t> payload(
            static_cast<const std::uint8_t*>(blob),
            blob == nullptr ? 0 : static_cast<std::size_t>(bytes));
        sink.message(it->second, ns, payload);
    }
    if (rc != SQLITE_DONE) {
        // A damaged page: what was read stays, as for the other formats.
        sink.warn(std::string("reading table 'messages' stopped: ") + sqlite3_errmsg(db) +
                  "; read up to there");
    }
    if (orphans > 0) {
        sink.warn(std::to_string(orphans) + " messages name no topic (skipped)");
    }
}

std::string_view trim(std::string_view s) noexcept {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r' ||
                          s.front() == '"' || s.front() == '\'')) {
        s.remove_prefix(1);
    }
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' ||
                          s.back() == '"' || s.back() == '\'')) {
        s.remove_suffix(1);
    }
    return s;
}

} // namespace

void readRos2Sqlite(const std::string& path, LogSink& sink) {
    sqlite3* raw = nullptr;
    const int rc = sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READONLY, nullptr);
    Db db(raw, &sqlite3_close);
    if (rc != SQLITE_OK) {
        throw io::InputError(path, 0, 0,
                             std::string("cannot open as SQLite: ") +
                                 (raw ? sqlite3_errmsg(raw) : "out of memory"));
    }
    readDatabase(db.get(), path, sink);
}

void readRos2SqliteImage(std::span<const std::uint8_t> image, const std::string& name,
                         LogSink& sink) {
    sqlite3* raw = nullptr;
    if (sqlite3_open_v2(":memory:", &raw, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
        sqlite3_close(raw);
        throw io::InputError(name, 0, 0, "cannot open an in-memory SQLite database");
    }
    Db db(raw, &sqlite3_close);
    // sqlite3_deserialize wants a writable buffer it may own: give it a copy.
    auto* copy = static_cast<unsigned char*>(sqlite3_malloc64(image.size() + 1));
    if (copy == nullptr) {
        throw io::InputError(name, 0, 0, "out of memory");
    }
    std::memcpy(copy, image.data(), image.size());
    if (sqlite3_deserialize(db.get(), "main", copy, static_cast<sqlite3_int64>(image.size()),
                            static_cast<sqlite3_int64>(image.size() + 1),
                            SQLITE_DESERIALIZE_FREEONCLOSE | SQLITE_DESERIALIZE_READONLY) !=
        SQLITE_OK) {
        throw io::InputError(name, 0, 0, "not an SQLite database image");
    }
    readDatabase(db.get(), name, sink);
}

BagMetadata parseBagMetadata(std::string_view yaml) {
    BagMetadata m;
    enum class Section { None, Files, Topics } section = Section::None;
    std::string topic;
    while (!yaml.empty()) {
        const auto eol = yaml.find('\n');
        const std::string_view raw = yaml.substr(0, eol);
        yaml = eol == std::string_view::npos ? std::string_view{} : yaml.substr(eol + 1);
        const std::string_view line = trim(raw);
        const std::size_t indent = raw.find_first_not_of(' ');
        if (line.empty()) {
            continue;
        }
        if (line.starts_with("storage_identifier:")) {
            m.storage = std::string(trim(line.substr(19)));
            section = Section::None;
        } else if (line.starts_with("relative_file_paths:")) {
            section = Section::Files;
        } else if (line.starts_with("topics_with_message_count:")) {
            section = Section::Topics;
        } else if (section == Section::Files && line.starts_with("- ")) {
            m.files.emplace_back(trim(line.substr(2)));
        } else if (section == Section::Topics && line.starts_with("name:")) {
            topic = std::string(trim(line.substr(5)));
        } else if (section == Section::Topics && line.starts_with("message_count:") &&
                   !topic.empty()) {
            try {
                m.counts.emplace_back(topic, std::stoull(std::string(trim(line.substr(14)))));
            } catch (const std::exception&) {
            }
            topic.clear();
        } else if (indent != std::string_view::npos && indent <= 2 && !line.starts_with("- ") &&
                   section == Section::Files) {
            section = Section::None;
        }
    }
    return m;
}

std::vector<std::pair<std::string, std::uint64_t>> metadataMessageCounts(std::string_view yaml) {
    return parseBagMetadata(yaml).counts;
}

} // namespace imutester::logs
