#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace imutester::logs {

// The chunk compressions of ROS 1 bags (bz2, lz4) and MCAP (zstd, lz4). lz4 is the LZ4 frame
// format in both (roslz4 writes LZ4 frames).
enum class Compression { None, Bz2, Lz4, Zstd };

// Decompresses in into out, which ends up exactly declaredSize bytes. out grows as the
// decompressor produces bytes, never past declaredSize, so a hostile size field costs no memory
// the data do not fill. Returns the reason when the data are damaged or their size differs.
[[nodiscard]] std::optional<std::string> decompress(Compression compression,
                                                    std::span<const std::uint8_t> in,
                                                    std::uint64_t declaredSize,
                                                    std::vector<std::uint8_t>& out);

// CRC-32 (ISO-HDLC, as zlib and MCAP compute it).
[[nodiscard]] std::uint32_t crc32(std::span<const std::uint8_t> bytes) noexcept;

} // namespace imutester::logs
