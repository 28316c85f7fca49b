#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace imutester::protocol {

// Why a line from the board was skipped.
enum class MalformedKind : std::uint8_t {
    Garbage,    // bytes outside printable ASCII, or a line type the protocol does not know
    Partial,    // a line cut by a connect or disconnect (the tail or head of a line)
    TooLong,    // longer than kMaxLineBytes before its newline
    FieldCount, // a data line with the wrong number of fields
    NonNumeric, // a field that is not an integer in range
    Checksum,   // missing or wrong checksum
    Sequence,   // a counter that does not advance (duplicate or backwards)
    // Protocol v2 (FrameV2.h): bytes between two zero delimiters that are no frame, counted as
    // the frames they stand for (one frame's worth of bytes, 32, or part of it, is one).
    FrameLength, // the wrong number of bytes (one lost, or a stray zero)
    FrameCobs,   // not valid COBS, or not a data frame
    FrameCrc,    // a CRC-16 that does not match (a byte changed)
};

inline constexpr std::size_t kMalformedKindCount = 10;

// The kind's name as reported in JSON and on screen.
[[nodiscard]] constexpr std::string_view malformedKindName(MalformedKind kind) noexcept {
    constexpr std::array<std::string_view, kMalformedKindCount> names{
        "garbage",  "partial",  "too_long",     "field_count", "non_numeric",
        "checksum", "sequence", "frame_length", "frame_cobs",  "frame_crc"};
    return names[static_cast<std::size_t>(kind)];
}

// Skipped lines counted by kind.
struct MalformedCounters {
    std::array<std::uint64_t, kMalformedKindCount> byKind{};

    void add(MalformedKind kind) noexcept { ++byKind[static_cast<std::size_t>(kind)]; }
    [[nodiscard]] std::uint64_t count(MalformedKind kind) const noexcept {
        return byKind[static_cast<std::size_t>(kind)];
    }
    [[nodiscard]] std::uint64_t total() const noexcept {
        std::uint64_t sum = 0;
        for (const std::uint64_t n : byKind) {
            sum += n;
        }
        return sum;
    }
};

} // namespace imutester::protocol
