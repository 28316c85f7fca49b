#include "logs/McapReader.h"

#include "logs/Decompress.h"

#include <array>
#include <map>
#include <stdexcept>

namespace imutester::logs {
namespace {

constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
constexpr std::uint64_t kMaxChunkBytes = std::uint64_t{1} << 30;

enum Op : std::uint8_t {
    kHeader = 0x01,
    kFooter = 0x02,
    kSchema = 0x03,
    kChannel = 0x04,
    kMessage = 0x05,
    kChunk = 0x06,
    kStatistics = 0x0B,
    kDataEnd = 0x0F,
};

// Reads the fields of one record; every read is checked against the record's length.
struct Fields {
    std::span<const std::uint8_t> b;
    std::size_t pos = 0;
    bool ok = true;

    template <typename T> T num() {
        if (!ok || b.size() - pos < sizeof(T)) {
            ok = false;
            return T{};
        }
        const T v = loadLe<T>(b.data() + pos);
        pos += sizeof(T);
        return v;
    }
    std::span<const std::uint8_t> bytes(std::uint64_t n) {
        if (!ok || b.size() - pos < n) {
            ok = false;
            return {};
        }
        const auto s = b.subspan(pos, static_cast<std::size_t>(n));
        pos += static_cast<std::size_t>(n);
        return s;
    }
    std::string str() {
        const auto s = bytes(num<std::uint32_t>());
        return {s.begin(), s.end()};
    }
};

struct Schema {
    std::string name;
    std::string encoding;
    std::string data;
};

class Reader {
public:
    Reader(ByteSource& file, LogSink& sink)
        : file_(file)
        , sink_(sink) {}

    void run() {
        if (!file_.has(0, kMagic.size())) {
            file_.fail(0, "not an MCAP file: shorter than its magic");
        }
        const auto magic = file_.view(0, kMagic.size());
        if (!std::equal(kMagic.begin(), kMagic.end(), magic.begin())) {
            file_.fail(0, "not an MCAP file (no MCAP0 magic)");
        }
        records(file_, kMagic.size(), 0, false);
        if (!sawFooter_) {
            sink_.warn("no footer: the file was not closed (recording cut?); read up to its end");
        }
        if (statistics_) {
            for (const auto& [channel, count] : statisticsCounts_) {
                const std::uint64_t seen = counted_.count(channel) ? counted_.at(channel) : 0;
                if (seen != count) {
                    sink_.warn("channel " + std::to_string(channel) + ": the summary counts " +
                               std::to_string(count) + " messages, the data hold " +
                               std::to_string(seen));
                }
            }
        }
    }

private:
    void records(ByteSource& src, std::uint64_t pos, std::uint64_t chunkAt, bool inChunk) {
        while (pos < src.size()) {
            const std::uint64_t at = inChunk ? chunkAt : pos;
            if (!src.has(pos, 9)) {
                if (!inChunk && src.has(pos, kMagic.size()) && sawFooter_) {
                    return; // the closing magic
                }
                sink_.warn(ByteSource::at(at, std::string(inChunk ? "chunk" : "file") +
                                                  " ends inside a record header; read up to "
                                                  "there"));
                return;
            }
            const auto h = src.view(pos, 9);
            const std::uint8_t op = h[0];
            const std::uint64_t len = loadLe<std::uint64_t>(h.data() + 1);
            if (!inChunk && sawFooter_) {
                return; // after the footer comes only the magic
            }
            if (!src.has(pos + 9, len)) {
                sink_.warn(ByteSource::at(
                    at, std::string(inChunk ? "a record in the chunk" : "a record") + " declares " +
                            std::to_string(len) + " bytes past the end; read up to there"));
                return;
            }
            if (len > kMaxChunkBytes + 64) {
                sink_.warn(ByteSource::at(at, "record of " + std::to_string(len) +
                                                  " bytes, more than 1 GiB; read up to there"));
                return;
            }
            const auto body = src.view(pos + 9, static_cast<std::size_t>(len));
            switch (op) {
            case kSchema:
                schema(body, at);
                break;
            case kChannel:
                channel(body, at);
                break;
            case kMessage:
                message(body, at);
                break;
            case kChunk:
                if (inChunk) {
                    sink_.warn(ByteSource::at(at, "a chunk inside a chunk; rest skipped"));
                    return;
                }
                chunk(body, pos);
                break;
            case kStatistics:
                statistics(body);
                break;
            case kFooter:
                sawFooter_ = true;
                break;
            default:
                break; // header, indexes, attachments, metadata, data end: nothing to read
            }
            pos += 9 + len;
        }
    }

    void schema(std::span<const std::uint8_t> body, std::uint64_t at) {
        Fields f{body};
        const auto id = f.num<std::uint16_t>();
        Schema s;
        s.name = f.str();
        s.encoding = f.str();
        s.data = f.str();
        if (!f.ok) {
            sink_.warn(ByteSource::at(at, "schema record overruns its length; skipped"));
            return;
        }
        schemas_.emplace(id, std::move(s));
    }

    void channel(std::span<const std::uint8_t> body, std::uint64_t at) {
        Fields f{body};
        const auto id = f.num<std::uint16_t>();
        const auto schemaId = f.num<std::uint16_t>();
        const std::string topic = f.str();
        const std::string encoding = f.str();
        if (!f.ok) {
            sink_.warn(ByteSource::at(at, "channel record overruns its length; skipped"));
            return;
        }
        if (channels_.count(id)) {
            return; // the summary repeats the data section's channels
        }
        const auto s = schemas_.find(schemaId);
        std::string type = s == schemas_.end() ? std::string() : s->second.name;
        std::shared_ptr<const MessageLayout> layout;
        try {
            if (s == schemas_.end()) {
                sink_.warn(ByteSource::at(at, "channel " + topic + " names schema " +
                                                  std::to_string(schemaId) +
                                                  " that the file does not hold"));
            } else if (encoding == "cdr" && s->second.encoding == "ros2msg") {
                layout = compileRosLayout(type, s->second.data, RosEncoding::Cdr);
            } else if (encoding == "ros1" && s->second.encoding == "ros1msg") {
                layout = compileRosLayout(type, s->second.data, RosEncoding::Ros1);
            } else if (encoding == "cdr" && !builtinDefinition(type, RosEncoding::Cdr).empty()) {
                // A ros2idl or empty schema of a type whose definition is known.
                layout = compileRosLayout(type, builtinDefinition(type, RosEncoding::Cdr),
                                          RosEncoding::Cdr);
            } else {
                sink_.warn("channel " + topic + ": " + encoding + " messages with a " +
                           s->second.encoding + " schema are not decoded");
            }
        } catch (const std::invalid_argument& e) {
            sink_.warn(ByteSource::at(at, "channel " + topic + " (" + type + "): " + e.what()));
        }
        channels_[id] = sink_.declare(topic, type, std::move(layout));
    }

    void message(std::span<const std::uint8_t> body, std::uint64_t at) {
        Fields f{body};
        const auto id = f.num<std::uint16_t>();
        f.num<std::uint32_t>(); // sequence
        const auto logTime = f.num<std::uint64_t>();
        f.num<std::uint64_t>(); // publish time
        if (!f.ok) {
            sink_.warn(ByteSource::at(at, "message record shorter than its fields; skipped"));
            return;
        }
        const auto it = channels_.find(id);
        if (it == channels_.end()) {
            ++orphans_;
            return;
        }
        ++counted_[id];
        const std::int64_t ns =
            logTime > 9'000'000'000'000'000'000ULL ? 0 : static_cast<std::int64_t>(logTime);
        sink_.message(it->second, ns, body.subspan(f.pos));
    }

    void chunk(std::span<const std::uint8_t> body, std::uint64_t at) {
        Fields f{body};
        f.num<std::uint64_t>(); // start time
        f.num<std::uint64_t>(); // end time
        const auto size = f.num<std::uint64_t>();
        const auto crc = f.num<std::uint32_t>();
        const std::string compression = f.str();
        const auto recordsLen = f.num<std::uint64_t>();
        const auto data = f.bytes(recordsLen);
        if (!f.ok) {
            sink_.warn(ByteSource::at(at, "chunk record overruns its length; skipped"));
            return;
        }
        Compression c = Compression::None;
        if (compression == "zstd") {
            c = Compression::Zstd;
        } else if (compression == "lz4") {
            c = Compression::Lz4;
        } else if (!compression.empty()) {
            sink_.warn(
                ByteSource::at(at, "chunk compressed with unknown '" + compression + "'; skipped"));
            return;
        }
        if (size > kMaxChunkBytes) {
            sink_.warn(ByteSource::at(at, "chunk declares " + std::to_string(size) +
                                              " bytes, more than 1 GiB; skipped"));
            return;
        }
        std::span<const std::uint8_t> plain = data;
        if (c != Compression::None) {
            if (const auto error = decompress(c, data, size, buffer_)) {
                sink_.warn(ByteSource::at(at, "chunk: " + *error + "; skipped"));
                return;
            }
            plain = buffer_;
        } else if (data.size() != size) {
            sink_.warn(ByteSource::at(at, "chunk holds " + std::to_string(data.size()) +
                                              " bytes, declares " + std::to_string(size) +
                                              "; skipped"));
            return;
        }
        if (crc != 0 && crc32(plain) != crc) {
            sink_.warn(ByteSource::at(at, "chunk fails its CRC; skipped"));
            return;
        }
        MemorySource inner(file_.name(), plain);
        records(inner, 0, at, true);
    }

    void statistics(std::span<const std::uint8_t> body) {
        Fields f{body};
        f.num<std::uint64_t>(); // message count
        f.num<std::uint16_t>(); // schemas
        f.num<std::uint32_t>(); // channels
        f.num<std::uint32_t>(); // attachments
        f.num<std::uint32_t>(); // metadata
        f.num<std::uint32_t>(); // chunks
        f.num<std::uint64_t>(); // start
        f.num<std::uint64_t>(); // end
        const auto mapLen = f.num<std::uint32_t>();
        Fields m{f.bytes(mapLen)};
        if (!f.ok) {
            return;
        }
        std::map<std::uint16_t, std::uint64_t> counts;
        while (m.pos < m.b.size() && m.ok) {
            const auto channel = m.num<std::uint16_t>();
            const auto count = m.num<std::uint64_t>();
            if (m.ok) {
                counts[channel] = count;
            }
        }
        if (m.ok) {
            statistics_ = true;
            statisticsCounts_ = std::move(counts);
        }
    }

    ByteSource& file_;
    LogSink& sink_;
    std::map<std::uint16_t, Schema> schemas_;
    std::map<std::uint16_t, std::size_t> channels_;
    std::map<std::uint16_t, std::uint64_t> counted_;
    std::map<std::uint16_t, std::uint64_t> statisticsCounts_;
    std::vector<std::uint8_t> buffer_;
    std::uint64_t orphans_ = 0;
    bool sawFooter_ = false;
    bool statistics_ = false;

public:
    void finish() {
        if (orphans_ > 0) {
            sink_.warn(std::to_string(orphans_) + " messages name no known channel (skipped)");
        }
    }
};

} // namespace

void readMcap(ByteSource& source, LogSink& sink) {
    Reader r(source, sink);
    r.run();
    r.finish();
}

} // namespace imutester::logs
