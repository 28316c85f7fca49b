#include "logs/RosBagReader.h"

#include "logs/Decompress.h"

#include <map>
#include <stdexcept>
#include <string_view>

namespace imutester::logs {
namespace {

constexpr std::string_view kMagic = "#ROSBAG V2.0\n";
constexpr std::uint64_t kMaxChunkBytes = std::uint64_t{1} << 30;

enum Op : std::uint8_t {
    kMessageData = 0x02,
    kBagHeader = 0x03,
    kIndexData = 0x04,
    kChunk = 0x05,
    kChunkInfo = 0x06,
    kConnection = 0x07,
};

using Fields = std::map<std::string, std::string, std::less<>>;

// "name=value" fields, each prefixed by its 32-bit length. False when they overrun.
bool parseFields(std::span<const std::uint8_t> bytes, Fields& fields) {
    std::size_t pos = 0;
    while (pos < bytes.size()) {
        if (bytes.size() - pos < 4) {
            return false;
        }
        const std::uint32_t len = loadLe<std::uint32_t>(bytes.data() + pos);
        pos += 4;
        if (len > bytes.size() - pos) {
            return false;
        }
        const std::string_view field(reinterpret_cast<const char*>(bytes.data() + pos), len);
        pos += len;
        const auto eq = field.find('=');
        if (eq == std::string_view::npos) {
            return false;
        }
        fields.emplace(std::string(field.substr(0, eq)), std::string(field.substr(eq + 1)));
    }
    return true;
}

template <typename T> bool fieldAs(const Fields& f, std::string_view name, T& out) {
    const auto it = f.find(name);
    if (it == f.end() || it->second.size() != sizeof(T)) {
        return false;
    }
    out = loadLe<T>(reinterpret_cast<const std::uint8_t*>(it->second.data()));
    return true;
}

class Reader {
public:
    Reader(ByteSource& file, LogSink& sink)
        : file_(file)
        , sink_(sink) {}

    void run() {
        if (!file_.has(0, kMagic.size())) {
            file_.fail(0, "not a ROS bag: shorter than the '#ROSBAG V2.0' line");
        }
        const auto magic = file_.view(0, kMagic.size());
        if (std::string_view(reinterpret_cast<const char*>(magic.data()), magic.size()) != kMagic) {
            if (magic[0] == '#' && magic.size() > 8 && magic[1] == 'R') {
                file_.fail(0, "a ROS bag of another version than 2.0");
            }
            file_.fail(0, "not a ROS bag v2.0 (no '#ROSBAG V2.0' line)");
        }
        records(file_, kMagic.size(), 0, false);
        if (unknownOps_ > 0) {
            sink_.warn(std::to_string(unknownOps_) + " records of unknown kind skipped");
        }
        if (orphans_ > 0) {
            sink_.warn(std::to_string(orphans_) + " messages name no known connection (skipped)");
        }
    }

private:
    // Walks the records of src from pos; in a chunk, messages name the chunk's file offset
    // (base), positions inside decompressed bytes not being file offsets.
    void records(ByteSource& src, std::uint64_t pos, std::uint64_t base, bool inChunk) {
        while (pos < src.size()) {
            const std::uint64_t at = inChunk ? base : pos;
            if (!src.has(pos, 4)) {
                return cut(at, inChunk, "a record header length");
            }
            const std::uint32_t headerLen = loadLe<std::uint32_t>(src.view(pos, 4).data());
            if (!src.has(pos + 4, headerLen + std::uint64_t{4})) {
                return cut(at, inChunk,
                           "a record header of " + std::to_string(headerLen) + " bytes");
            }
            Fields fields;
            if (!parseFields(src.view(pos + 4, headerLen), fields)) {
                return damaged(at, inChunk, "record header fields overrun their record");
            }
            const std::uint64_t dataAt = pos + 4 + headerLen + 4;
            const std::uint32_t dataLen =
                loadLe<std::uint32_t>(src.view(pos + 4 + headerLen, 4).data());
            if (!src.has(dataAt, dataLen)) {
                return cut(at, inChunk, "a record's " + std::to_string(dataLen) + " data bytes");
            }
            std::uint8_t op = 0;
            if (!fieldAs(fields, "op", op)) {
                return damaged(at, inChunk, "record without an 'op' field");
            }
            switch (op) {
            case kChunk:
                if (inChunk) {
                    return damaged(at, true, "a chunk inside a chunk");
                }
                chunk(fields, src.view(dataAt, dataLen), at);
                break;
            case kConnection:
                connection(fields, src.view(dataAt, dataLen), at);
                break;
            case kMessageData:
                messageData(fields, src.view(dataAt, dataLen), at);
                break;
            case kBagHeader:
            case kIndexData:
            case kChunkInfo:
                break;
            default:
                ++unknownOps_;
                break;
            }
            pos = dataAt + dataLen;
        }
    }

    void cut(std::uint64_t at, bool inChunk, const std::string& what) {
        sink_.warn(ByteSource::at(at, std::string(inChunk ? "the chunk here" : "file") +
                                          " ends inside " + what + "; read up to there"));
    }
    void damaged(std::uint64_t at, bool inChunk, const std::string& what) {
        sink_.warn(ByteSource::at(
            at, what + (inChunk ? "; rest of the chunk skipped" : "; read up to there")));
    }

    void chunk(const Fields& fields, std::span<const std::uint8_t> data, std::uint64_t at) {
        std::uint32_t size = 0;
        const auto compression = fields.find("compression");
        if (!fieldAs(fields, "size", size) || compression == fields.end()) {
            sink_.warn(ByteSource::at(at, "chunk without compression or size; skipped"));
            return;
        }
        Compression c = Compression::None;
        if (compression->second == "bz2") {
            c = Compression::Bz2;
        } else if (compression->second == "lz4") {
            c = Compression::Lz4;
        } else if (compression->second != "none") {
            sink_.warn(ByteSource::at(at, "chunk compressed with unknown '" + compression->second +
                                              "'; skipped"));
            return;
        }
        if (size > kMaxChunkBytes) {
            sink_.warn(ByteSource::at(at, "chunk declares " + std::to_string(size) +
                                              " bytes, more than 1 GiB; skipped"));
            return;
        }
        if (c == Compression::None) {
            // Read in place (the file is not read again until the chunk is done).
            if (data.size() != size) {
                sink_.warn(ByteSource::at(at, "uncompressed chunk holds " +
                                                  std::to_string(data.size()) +
                                                  " bytes, declares " + std::to_string(size)));
            }
            MemorySource inner(file_.name(), data);
            records(inner, 0, at, true);
            return;
        }
        if (const auto error = decompress(c, data, size, buffer_)) {
            sink_.warn(ByteSource::at(at, "chunk: " + *error + "; skipped"));
            return;
        }
        MemorySource inner(file_.name(), buffer_);
        records(inner, 0, at, true);
    }

    void connection(const Fields& fields, std::span<const std::uint8_t> data, std::uint64_t at) {
        std::uint32_t id = 0;
        const auto topic = fields.find("topic");
        if (!fieldAs(fields, "conn", id) || topic == fields.end()) {
            sink_.warn(ByteSource::at(at, "connection record without conn or topic; skipped"));
            return;
        }
        if (connections_.count(id)) {
            return; // the index section repeats the chunks' connections
        }
        Fields header;
        if (!parseFields(data, header)) {
            sink_.warn(ByteSource::at(at, "connection " + topic->second +
                                              ": header fields overrun; no definition"));
        }
        const auto type = header.find("type");
        const auto definition = header.find("message_definition");
        const std::string typeName = type == header.end() ? std::string() : type->second;
        std::shared_ptr<const MessageLayout> layout;
        if (definition != header.end()) {
            try {
                layout = compileRosLayout(typeName, definition->second, RosEncoding::Ros1);
            } catch (const std::invalid_argument& e) {
                sink_.warn(ByteSource::at(at, "connection " + topic->second + " (" + typeName +
                                                  "): " + e.what()));
            }
        }
        connections_[id] = sink_.declare(topic->second, typeName, std::move(layout));
    }

    void messageData(const Fields& fields, std::span<const std::uint8_t> data, std::uint64_t at) {
        std::uint32_t id = 0;
        std::uint64_t time = 0;
        if (!fieldAs(fields, "conn", id) || !fieldAs(fields, "time", time)) {
            sink_.warn(ByteSource::at(at, "message record without conn or time; skipped"));
            return;
        }
        const auto it = connections_.find(id);
        if (it == connections_.end()) {
            ++orphans_;
            return;
        }
        // time: uint32 seconds then uint32 nanoseconds.
        const std::int64_t ns = static_cast<std::int64_t>(time & 0xFFFFFFFFU) * 1'000'000'000 +
                                static_cast<std::int64_t>(time >> 32);
        sink_.message(it->second, ns, data);
    }

    ByteSource& file_;
    LogSink& sink_;
    std::map<std::uint32_t, std::size_t> connections_;
    std::vector<std::uint8_t> buffer_;
    std::uint64_t unknownOps_ = 0;
    std::uint64_t orphans_ = 0;
};

} // namespace

void readRosBag(ByteSource& source, LogSink& sink) {
    Reader(source, sink).run();
}

} // namespace imutester::logs
