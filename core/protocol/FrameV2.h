#pragma once

#include "protocol/LineProtocol.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace imutester::protocol {

// IMUTester protocol v2 (docs/protocol.md, "Protocol v2"): each poll is a fixed-size binary
// frame, COBS-encoded (Cheshire & Baker 1999) and ended by a zero byte, so that a lost or
// damaged byte costs the one frame it falls in. The payload, 30 bytes, little-endian:
//   [0] 0x00 (the frame's kind: data; it makes every encoded frame begin with 0x01)
//   [1..4] seq u32, [5..8] t_us u32, [9..26] ax ay az gx gy gz mx my mz i16,
//   [27] flags: bits 0-2 fresh accel, gyro, mag; bit 3 set when bits 0-2 are valid,
//   [28..29] CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF) of bytes 0..27.
// Text (banner, replies, comments) stays lines, each followed by a zero byte.
inline constexpr std::size_t kFramePayloadBytes = 30;
inline constexpr std::size_t kFrameEncodedBytes = kFramePayloadBytes + 1; // COBS adds one
inline constexpr std::size_t kFrameWireBytes = kFrameEncodedBytes + 1;    // and the zero
inline constexpr std::uint8_t kFrameStartByte = 0x01; // the COBS code of payload[0] == 0
inline constexpr std::uint8_t kFrameFlagsValid = 0x08;

// CRC-16/CCITT-FALSE (check value of "123456789": 0x29B1).
[[nodiscard]] std::uint16_t crc16Ccitt(std::span<const std::uint8_t> bytes) noexcept;

// Appends data's frame, encoded, with its zero byte. DataLine::fresh (0-7 or kNoFreshFlags)
// gives the flags byte.
void appendFrame(std::string& out, const DataLine& data);

// Why an encoded frame was refused.
enum class FrameError : std::uint8_t { None, Length, Cobs, Crc, Kind };

// Decodes one encoded frame (without its zero byte) into data.
[[nodiscard]] FrameError decodeFrame(std::span<const std::uint8_t> encoded,
                                     DataLine& data) noexcept;

} // namespace imutester::protocol
