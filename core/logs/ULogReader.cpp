#include "logs/ULogReader.h"

#include <algorithm>
#include <array>
#include <map>
#include <stdexcept>

namespace imutester::logs {
namespace {

constexpr std::array<std::uint8_t, 7> kMagic = {'U', 'L', 'o', 'g', 0x01, 0x12, 0x35};
constexpr int kMaxDepth = 8;
constexpr std::size_t kMaxColumns = 4096;

enum class Prim { I8, U8, I16, U16, I32, U32, I64, U64, F32, F64, Bool, Char };

struct Slot {
    std::size_t offset;
    Prim prim;
};

class ULogLayout final : public MessageLayout {
public:
    ULogLayout(std::vector<std::string> names, std::vector<Slot> slots, std::size_t needed)
        : slots_(std::move(slots))
        , needed_(needed) {
        names_ = std::move(names);
    }

    bool decode(std::span<const std::uint8_t> payload, std::span<double> out) const override {
        // Trailing padding may be left out of a data message; the fields may not.
        if (payload.size() < needed_ || out.size() != slots_.size()) {
            return false;
        }
        const std::uint8_t* p = payload.data();
        for (std::size_t k = 0; k < slots_.size(); ++k) {
            const std::uint8_t* q = p + slots_[k].offset;
            switch (slots_[k].prim) {
            case Prim::I8:
                out[k] = static_cast<std::int8_t>(q[0]);
                break;
            case Prim::U8:
            case Prim::Bool:
            case Prim::Char:
                out[k] = q[0];
                break;
            case Prim::I16:
                out[k] = loadLe<std::int16_t>(q);
                break;
            case Prim::U16:
                out[k] = loadLe<std::uint16_t>(q);
                break;
            case Prim::I32:
                out[k] = loadLe<std::int32_t>(q);
                break;
            case Prim::U32:
                out[k] = loadLe<std::uint32_t>(q);
                break;
            case Prim::I64:
                out[k] = static_cast<double>(loadLe<std::int64_t>(q));
                break;
            case Prim::U64:
                out[k] = static_cast<double>(loadLe<std::uint64_t>(q));
                break;
            case Prim::F32:
                out[k] = loadLe<float>(q);
                break;
            case Prim::F64:
                out[k] = loadLe<double>(q);
                break;
            }
        }
        return true;
    }

private:
    std::vector<Slot> slots_;
    std::size_t needed_;
};

struct FormatField {
    std::string type;
    std::string name;
    std::uint32_t count = 1;
    bool array = false;
};

bool primitive(const std::string& t, Prim& p, std::size_t& size) {
    static const std::map<std::string, std::pair<Prim, std::size_t>> table = {
        {"int8_t", {Prim::I8, 1}},    {"uint8_t", {Prim::U8, 1}},   {"int16_t", {Prim::I16, 2}},
        {"uint16_t", {Prim::U16, 2}}, {"int32_t", {Prim::I32, 4}},  {"uint32_t", {Prim::U32, 4}},
        {"int64_t", {Prim::I64, 8}},  {"uint64_t", {Prim::U64, 8}}, {"float", {Prim::F32, 4}},
        {"double", {Prim::F64, 8}},   {"bool", {Prim::Bool, 1}},    {"char", {Prim::Char, 1}},
    };
    const auto it = table.find(t);
    if (it == table.end()) {
        return false;
    }
    p = it->second.first;
    size = it->second.second;
    return true;
}

class Reader {
public:
    Reader(ByteSource& source, LogSink& sink)
        : src_(source)
        , sink_(sink) {}

    void run() {
        if (!src_.has(0, 16)) {
            src_.fail(0, "not a ULog file: shorter than its 16-byte header");
        }
        const auto header = src_.view(0, 16);
        if (!std::equal(kMagic.begin(), kMagic.end(), header.begin())) {
            src_.fail(0, "not a ULog file (no 'ULog' magic)");
        }
        std::uint64_t pos = 16;
        std::size_t nextAppended = 0;
        while (pos < src_.size()) {
            if (!src_.has(pos, 3)) {
                sink_.warn(ByteSource::at(pos, "file ends inside a message header; read up to "
                                               "there"));
                break;
            }
            const auto h = src_.view(pos, 3);
            const std::uint16_t size = loadLe<std::uint16_t>(h.data());
            const char type = static_cast<char>(h[2]);
            // Appended data (ULog flag bits): data written after a cut-off message resume at a
            // recorded offset; a message that crosses it was cut.
            while (nextAppended < appended_.size() && appended_[nextAppended] <= pos) {
                ++nextAppended;
            }
            if (nextAppended < appended_.size() && pos + 3 + size > appended_[nextAppended]) {
                sink_.warn(ByteSource::at(pos, "message cut where appended data begin (byte " +
                                                   std::to_string(appended_[nextAppended]) +
                                                   "); continuing there"));
                pos = appended_[nextAppended];
                continue;
            }
            if (!src_.has(pos + 3, size)) {
                sink_.warn(ByteSource::at(pos, "file ends inside a message of " +
                                                   std::to_string(size) +
                                                   " bytes (log cut short?); read up to there"));
                break;
            }
            const auto body = src_.view(pos + 3, size);
            handle(type, body, pos, pos == 16);
            pos += 3 + static_cast<std::uint64_t>(size);
        }
        if (unknownTypes_ > 0) {
            sink_.warn(std::to_string(unknownTypes_) + " messages of unknown type skipped");
        }
        if (unsubscribed_ > 0) {
            sink_.warn(std::to_string(unsubscribed_) +
                       " data messages name no subscription (skipped)");
        }
    }

private:
    void handle(char type, std::span<const std::uint8_t> body, std::uint64_t pos, bool first) {
        switch (type) {
        case 'B':
            if (first) {
                flags(body, pos);
            }
            return;
        case 'F':
            format(body, pos);
            return;
        case 'A':
            subscribe(body, pos);
            return;
        case 'R':
            if (body.size() >= 2) {
                handles_.erase(loadLe<std::uint16_t>(body.data()));
            }
            return;
        case 'D': {
            if (body.size() < 2) {
                ++unsubscribed_;
                return;
            }
            const auto it = handles_.find(loadLe<std::uint16_t>(body.data()));
            if (it == handles_.end()) {
                ++unsubscribed_;
                return;
            }
            const auto payload = body.subspan(2);
            // The sink reads the timestamp field; the first 8 bytes are it.
            const std::int64_t us =
                payload.size() >= 8
                    ? static_cast<std::int64_t>(loadLe<std::uint64_t>(payload.data()) &
                                                0x7FFFFFFFFFFFFFFF)
                    : 0;
            sink_.message(it->second, us > 9'000'000'000'000'000 ? 0 : us * 1000, payload);
            return;
        }
        case 'O':
            if (body.size() >= 2) {
                const std::uint16_t ms = loadLe<std::uint16_t>(body.data());
                sink_.dropout(static_cast<std::int64_t>(ms) * 1'000'000,
                              "ULog dropout of " + std::to_string(ms) + " ms at byte " +
                                  std::to_string(pos));
            }
            return;
        case 'I':
        case 'M':
        case 'P':
        case 'Q':
        case 'L':
        case 'C':
        case 'S':
            return;
        default:
            ++unknownTypes_;
            return;
        }
    }

    void flags(std::span<const std::uint8_t> body, std::uint64_t pos) {
        if (body.size() < 40) {
            src_.fail(pos,
                      "flag bits message is " + std::to_string(body.size()) + " bytes, needs 40");
        }
        // incompat_flags[0] bit 0 is DATA_APPENDED; any other bit is a feature this reader
        // does not know, and the specification says such a log must not be read.
        if ((body[8] & ~1U) != 0 || std::any_of(body.begin() + 9, body.begin() + 16,
                                                [](std::uint8_t b) { return b != 0; })) {
            src_.fail(pos, "the log uses incompatible ULog features this reader does not know");
        }
        if ((body[8] & 1U) != 0) {
            for (int k = 0; k < 3; ++k) {
                const std::uint64_t at = loadLe<std::uint64_t>(body.data() + 16 + 8 * k);
                if (at != 0 && at < src_.size()) {
                    appended_.push_back(at);
                }
            }
            std::sort(appended_.begin(), appended_.end());
        }
    }

    void format(std::span<const std::uint8_t> body, std::uint64_t pos) {
        const std::string text(body.begin(), body.end());
        const auto colon = text.find(':');
        if (colon == std::string::npos || colon == 0) {
            sink_.warn(ByteSource::at(pos, "format definition without 'name:' skipped"));
            return;
        }
        std::vector<FormatField> fields;
        std::size_t start = colon + 1;
        while (start < text.size()) {
            auto end = text.find(';', start);
            if (end == std::string::npos) {
                end = text.size();
            }
            const std::string item = text.substr(start, end - start);
            start = end + 1;
            if (item.empty()) {
                continue;
            }
            const auto space = item.find(' ');
            if (space == std::string::npos) {
                sink_.warn(ByteSource::at(pos, "format field '" + item + "' has no name"));
                return;
            }
            FormatField f;
            f.type = item.substr(0, space);
            f.name = item.substr(space + 1);
            if (const auto b = f.type.find('['); b != std::string::npos) {
                const auto e = f.type.find(']', b);
                try {
                    const unsigned long n = std::stoul(f.type.substr(b + 1, e - b - 1));
                    if (e == std::string::npos || n == 0 || n > 65535) {
                        throw std::out_of_range("length");
                    }
                    f.count = static_cast<std::uint32_t>(n);
                } catch (const std::exception&) {
                    sink_.warn(
                        ByteSource::at(pos, "format field '" + item + "' has a bad array length"));
                    return;
                }
                f.array = true;
                f.type = f.type.substr(0, b);
            }
            fields.push_back(std::move(f));
        }
        formats_[text.substr(0, colon)] = std::move(fields);
    }

    // Flattens format name at offset; returns its size in bytes.
    std::size_t flatten(const std::string& name, std::size_t offset, const std::string& prefix,
                        int depth, std::vector<std::string>& names, std::vector<Slot>& slots,
                        std::size_t& needed) {
        if (depth > kMaxDepth) {
            throw std::invalid_argument("format " + name + " nests deeper than 8 levels");
        }
        const auto it = formats_.find(name);
        if (it == formats_.end()) {
            throw std::invalid_argument("no format definition for '" + name + "'");
        }
        std::size_t at = offset;
        for (const FormatField& f : it->second) {
            Prim p{};
            std::size_t size = 0;
            const bool padding = f.name.starts_with("_padding");
            for (std::uint32_t k = 0; k < f.count; ++k) {
                std::string full = prefix;
                full += f.name;
                if (f.array) {
                    full += '[';
                    full += std::to_string(k);
                    full += ']';
                }
                if (primitive(f.type, p, size)) {
                    if (!padding && p != Prim::Char) {
                        names.push_back(full);
                        slots.push_back({at, p});
                    }
                    if (!padding) {
                        needed = std::max(needed, at + size);
                    }
                    at += size;
                } else {
                    at += flatten(f.type, at, full + ".", depth + 1, names, slots, needed);
                }
                if (names.size() > kMaxColumns || at > 65535) {
                    throw std::invalid_argument("format " + name + " is larger than a message");
                }
            }
        }
        return at - offset;
    }

    void subscribe(std::span<const std::uint8_t> body, std::uint64_t pos) {
        if (body.size() < 4) {
            sink_.warn(ByteSource::at(pos, "subscription message too short, skipped"));
            return;
        }
        const std::uint8_t multi = body[0];
        const std::uint16_t id = loadLe<std::uint16_t>(body.data() + 1);
        const std::string name(body.begin() + 3, body.end());
        std::shared_ptr<const MessageLayout> layout;
        try {
            std::vector<std::string> names;
            std::vector<Slot> slots;
            std::size_t needed = 0;
            flatten(name, 0, "", 0, names, slots, needed);
            layout = std::make_shared<ULogLayout>(std::move(names), std::move(slots), needed);
        } catch (const std::invalid_argument& e) {
            sink_.warn(ByteSource::at(pos, "subscription " + name + ": " + e.what()));
        }
        const std::string topic = multi == 0 ? name : name + "/" + std::to_string(multi);
        handles_[id] = sink_.declare(topic, name, std::move(layout));
    }

    ByteSource& src_;
    LogSink& sink_;
    std::map<std::string, std::vector<FormatField>> formats_;
    std::map<std::uint16_t, std::size_t> handles_;
    std::vector<std::uint64_t> appended_;
    std::uint64_t unknownTypes_ = 0;
    std::uint64_t unsubscribed_ = 0;
};

} // namespace

void readULog(ByteSource& source, LogSink& sink) {
    Reader(source, sink).run();
}

} // namespace imutester::logs
