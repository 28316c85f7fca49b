#include "protocol/FrameV2.h"

namespace imutester::protocol {
namespace {

void putU32(std::uint8_t* at, std::uint32_t v) noexcept {
    for (int i = 0; i < 4; ++i) {
        at[i] = static_cast<std::uint8_t>(v >> (8 * i));
    }
}

std::uint32_t getU32(const std::uint8_t* at) noexcept {
    return static_cast<std::uint32_t>(at[0]) | static_cast<std::uint32_t>(at[1]) << 8 |
           static_cast<std::uint32_t>(at[2]) << 16 | static_cast<std::uint32_t>(at[3]) << 24;
}

} // namespace

std::uint16_t crc16Ccitt(std::span<const std::uint8_t> bytes) noexcept {
    std::uint16_t crc = 0xFFFF;
    for (const std::uint8_t b : bytes) {
        crc = static_cast<std::uint16_t>(crc ^ (static_cast<std::uint16_t>(b) << 8));
        for (int bit = 0; bit < 8; ++bit) {
            crc = (crc & 0x8000) != 0 ? static_cast<std::uint16_t>((crc << 1) ^ 0x1021)
                                      : static_cast<std::uint16_t>(crc << 1);
        }
    }
    return crc;
}

void appendFrame(std::string& out, const DataLine& data) {
    std::array<std::uint8_t, kFramePayloadBytes> p{};
    p[0] = 0x00;
    putU32(&p[1], data.seq);
    putU32(&p[5], data.tUs);
    for (std::size_t k = 0; k < data.counts.size(); ++k) {
        const auto v = static_cast<std::uint16_t>(static_cast<std::int16_t>(data.counts[k]));
        p[9 + 2 * k] = static_cast<std::uint8_t>(v & 0xFF);
        p[10 + 2 * k] = static_cast<std::uint8_t>(v >> 8);
    }
    p[27] = data.fresh <= 7 ? static_cast<std::uint8_t>(kFrameFlagsValid | data.fresh) : 0;
    const std::uint16_t crc = crc16Ccitt(std::span(p).first(28));
    p[28] = static_cast<std::uint8_t>(crc & 0xFF);
    p[29] = static_cast<std::uint8_t>(crc >> 8);
    // COBS: each zero is replaced by the distance to the next one (the frame's end counts as
    // one); a code byte goes before each run.
    std::size_t codeAt = out.size();
    out += '\x01';
    std::uint8_t code = 1;
    for (const std::uint8_t b : p) {
        if (b == 0) {
            out[codeAt] = static_cast<char>(code);
            codeAt = out.size();
            out += '\x01';
            code = 1;
        } else {
            out += static_cast<char>(b);
            ++code; // a 30-byte payload never reaches a run of 254
        }
    }
    out[codeAt] = static_cast<char>(code);
    out += '\0';
}

FrameError decodeFrame(std::span<const std::uint8_t> encoded, DataLine& data) noexcept {
    if (encoded.size() != kFrameEncodedBytes) {
        return FrameError::Length;
    }
    std::array<std::uint8_t, kFramePayloadBytes> p{};
    std::size_t out = 0;
    std::size_t i = 0;
    while (i < encoded.size()) {
        const std::uint8_t code = encoded[i++];
        if (code == 0 || i + code - 1 > encoded.size()) {
            return FrameError::Cobs;
        }
        for (std::uint8_t k = 1; k < code; ++k) {
            if (encoded[i] == 0 || out == p.size()) {
                return FrameError::Cobs;
            }
            p[out++] = encoded[i++];
        }
        if (i < encoded.size()) { // a code before the end stands for a zero
            if (out == p.size()) {
                return FrameError::Cobs;
            }
            p[out++] = 0;
        }
    }
    if (out != p.size()) {
        return FrameError::Cobs;
    }
    const std::uint16_t crc = crc16Ccitt(std::span(p).first(28));
    if (p[28] != (crc & 0xFF) || p[29] != (crc >> 8)) {
        return FrameError::Crc;
    }
    // A data frame; flags without their valid bit must be 0 (one frame, one encoding).
    if (p[0] != 0x00 || (p[27] & 0xF0) != 0 || ((p[27] & kFrameFlagsValid) == 0 && p[27] != 0)) {
        return FrameError::Kind;
    }
    data.seq = getU32(&p[1]);
    data.tUs = getU32(&p[5]);
    for (std::size_t k = 0; k < data.counts.size(); ++k) {
        data.counts[k] = static_cast<std::int16_t>(
            static_cast<std::uint16_t>(p[9 + 2 * k] | p[10 + 2 * k] << 8));
    }
    data.fresh = (p[27] & kFrameFlagsValid) != 0 ? static_cast<std::uint8_t>(p[27] & 0x07) : 0xFF;
    return FrameError::None;
}

} // namespace imutester::protocol
