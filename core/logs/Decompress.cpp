#include "logs/Decompress.h"

#include <algorithm>
#include <array>
#include <bzlib.h>
#include <lz4frame.h>
#include <memory>
#include <zstd.h>

namespace imutester::logs {
namespace {

// Grows out towards declared as the decompressor asks for room; false when it is full already.
bool grow(std::vector<std::uint8_t>& out, std::size_t used, std::uint64_t declared) {
    if (used < out.size()) {
        return true;
    }
    if (out.size() >= declared) {
        return false;
    }
    const std::uint64_t next = std::min<std::uint64_t>(
        declared, std::max<std::uint64_t>(std::uint64_t{1} << 16, out.size() * 2));
    out.resize(static_cast<std::size_t>(next));
    return true;
}

std::optional<std::string> finish(std::vector<std::uint8_t>& out, std::size_t used,
                                  std::uint64_t declared) {
    if (used != declared) {
        return "decompressed to " + std::to_string(used) + " bytes, the record declares " +
               std::to_string(declared);
    }
    out.resize(used);
    return std::nullopt;
}

std::optional<std::string> zstd(std::span<const std::uint8_t> in, std::uint64_t declared,
                                std::vector<std::uint8_t>& out) {
    std::unique_ptr<ZSTD_DCtx, decltype(&ZSTD_freeDCtx)> ctx(ZSTD_createDCtx(), &ZSTD_freeDCtx);
    ZSTD_inBuffer input{in.data(), in.size(), 0};
    std::size_t used = 0;
    std::size_t last = 1; // 0 once a frame is complete and flushed
    while (input.pos < input.size || last != 0) {
        if (!grow(out, used, declared)) {
            return "zstd data decompress to more than the declared " + std::to_string(declared) +
                   " bytes";
        }
        const std::size_t before = input.pos;
        ZSTD_outBuffer output{out.data() + used, out.size() - used, 0};
        last = ZSTD_decompressStream(ctx.get(), &output, &input);
        if (ZSTD_isError(last)) {
            return std::string("zstd: ") + ZSTD_getErrorName(last);
        }
        used += output.pos;
        if (output.pos == 0 && input.pos == before && last != 0) {
            return "zstd frame is cut short";
        }
    }
    return finish(out, used, declared);
}

std::optional<std::string> lz4(std::span<const std::uint8_t> in, std::uint64_t declared,
                               std::vector<std::uint8_t>& out) {
    LZ4F_dctx* raw = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION))) {
        return "lz4: cannot create a decompression context";
    }
    std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> ctx(
        raw, &LZ4F_freeDecompressionContext);
    std::size_t pos = 0;
    std::size_t used = 0;
    std::size_t hint = 1;
    while (hint != 0) {
        if (!grow(out, used, declared)) {
            return "lz4 data decompress to more than the declared " + std::to_string(declared) +
                   " bytes";
        }
        std::size_t dstSize = out.size() - used;
        std::size_t srcSize = in.size() - pos;
        hint = LZ4F_decompress(ctx.get(), out.data() + used, &dstSize, in.data() + pos, &srcSize,
                               nullptr);
        if (LZ4F_isError(hint)) {
            return std::string("lz4: ") + LZ4F_getErrorName(hint);
        }
        pos += srcSize;
        used += dstSize;
        if (hint != 0 && pos == in.size() && dstSize == 0) {
            return "lz4 frame is cut short";
        }
    }
    return finish(out, used, declared);
}

std::optional<std::string> bz2(std::span<const std::uint8_t> in, std::uint64_t declared,
                               std::vector<std::uint8_t>& out) {
    bz_stream s{};
    if (BZ2_bzDecompressInit(&s, 0, 0) != BZ_OK) {
        return "bz2: cannot create a decompression context";
    }
    std::unique_ptr<bz_stream, void (*)(bz_stream*)> guard(
        &s, [](bz_stream* p) { BZ2_bzDecompressEnd(p); });
    // bzlib takes non-const input and unsigned int sizes: feed at most 1 GiB per call.
    s.next_in = const_cast<char*>(reinterpret_cast<const char*>(in.data()));
    std::size_t fed = 0;
    std::size_t used = 0;
    for (;;) {
        if (s.avail_in == 0 && fed < in.size()) {
            const std::size_t n = std::min<std::size_t>(in.size() - fed, std::size_t{1} << 30);
            s.next_in = const_cast<char*>(reinterpret_cast<const char*>(in.data() + fed));
            s.avail_in = static_cast<unsigned>(n);
            fed += n;
        }
        if (!grow(out, used, declared)) {
            return "bz2 data decompress to more than the declared " + std::to_string(declared) +
                   " bytes";
        }
        const std::size_t room = std::min<std::size_t>(out.size() - used, std::size_t{1} << 30);
        s.next_out = reinterpret_cast<char*>(out.data() + used);
        s.avail_out = static_cast<unsigned>(room);
        const int rc = BZ2_bzDecompress(&s);
        used += room - s.avail_out;
        if (rc == BZ_STREAM_END) {
            break;
        }
        if (rc != BZ_OK) {
            return "bz2: damaged data (error " + std::to_string(rc) + ")";
        }
        if (s.avail_in == 0 && fed == in.size() && room == s.avail_out) {
            return "bz2 stream is cut short";
        }
    }
    return finish(out, used, declared);
}

} // namespace

std::optional<std::string> decompress(Compression compression, std::span<const std::uint8_t> in,
                                      std::uint64_t declaredSize, std::vector<std::uint8_t>& out) {
    out.clear();
    switch (compression) {
    case Compression::None:
        if (in.size() != declaredSize) {
            return "chunk holds " + std::to_string(in.size()) + " bytes, the record declares " +
                   std::to_string(declaredSize);
        }
        out.assign(in.begin(), in.end());
        return std::nullopt;
    case Compression::Zstd:
        return zstd(in, declaredSize, out);
    case Compression::Lz4:
        return lz4(in, declaredSize, out);
    case Compression::Bz2:
        return bz2(in, declaredSize, out);
    }
    return "unknown compression";
}

std::uint32_t crc32(std::span<const std::uint8_t> bytes) noexcept {
    static const std::array<std::uint32_t, 256> table = [] {
        std::array<std::uint32_t, 256> t{};
        for (std::uint32_t i = 0; i < 256; ++i) {
            std::uint32_t c = i;
            for (int k = 0; k < 8; ++k) {
                c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
            }
            t[i] = c;
        }
        return t;
    }();
    std::uint32_t c = 0xFFFFFFFFU;
    for (const std::uint8_t b : bytes) {
        c = table[(c ^ b) & 0xFFU] ^ (c >> 8);
    }
    return c ^ 0xFFFFFFFFU;
}

} // namespace imutester::logs
