#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace imutester::protocol {

// The nine axes of the GY-80 in the order of the recording's columns.
inline constexpr std::size_t kAxisCount = 9;
inline constexpr std::array<std::string_view, kAxisCount> kAxisNames{"ax", "ay", "az", "gx", "gy",
                                                                     "gz", "mx", "my", "mz"};

// A sample's fresh flags (the board's data-ready bits, docs/protocol.md): bit k set when sensor
// k (0 accelerometer, 1 gyroscope, 2 magnetometer) had a new reading; kNoFreshFlags when the
// board sent none.
inline constexpr std::uint8_t kNoFreshFlags = 0xFF;
inline constexpr std::size_t kFreshSensorCount = 3;
inline constexpr std::array<std::string_view, kFreshSensorCount> kFreshNames{"fresh_a", "fresh_g",
                                                                             "fresh_m"};

// One reading of the board. seq and tUs come from the device (unwrapped to 64 bits by the
// decoder), never from the host clock. axes hold raw counts (LSB) in protocol v1, or the numbers
// as printed by the board in generic mode.
struct Sample {
    std::uint64_t seq = 0;
    std::uint64_t tUs = 0;
    std::array<double, kAxisCount> axes{};
    std::uint8_t fresh = kNoFreshFlags;
};

// A hole in the device's sequence: missing samples between two received ones.
struct Gap {
    std::uint64_t afterSeq = 0;  // last sequence number received before the gap
    std::uint64_t missing = 0;   // sequence numbers skipped
    std::uint64_t tUsBefore = 0; // device time of the sample before the gap
    std::uint64_t tUsAfter = 0;  // device time of the sample after it
    bool restart = false;        // the board's counter restarted (reset or power cycle)
};

} // namespace imutester::protocol
