#pragma once

#include "display/ChunkedVector.h"

#include <array>
#include <cstddef>
#include <span>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

namespace imutester::display {

// Minimum and maximum of every block of 64, 1024, 16384, ... rows of a growing series, kept in
// memory while the rows themselves stay in the store: 0.27 bytes a row (an 8-hour session at
// 1 kHz: 7.7 MB a column), so the extremes of any long range come from a few dozen lookups and
// only the pieces of a range shorter than a block are read from the rows.
// Bounded (setBounded, issue 24): the base level (blocks of 64) is kept only for the newest
// 65536 to 131072 rows; older base blocks are derived again from the rows when a range needs
// them, the 16 of one level-1 block (1024 rows) at a time, the kCachedChunks used last kept
// (544 KiB a column at most, filled only when older history is drawn: enough for the bucket
// boundaries of a 2000-pixel plot). Memory then grows by the coarse levels alone: 0.017 bytes a row
// (8 h at 1 kHz: 0.5 MB a column).
class BlockPyramid {
public:
    static constexpr std::size_t kBlockShift = 6; // rows per base block: 64
    static constexpr std::size_t kBlock = std::size_t{1} << kBlockShift;
    static constexpr std::size_t kShift = 4; // blocks per block one level up: 16
    static constexpr std::size_t kFanOut = std::size_t{1} << kShift;
    // Base blocks held at least (the ChunkedVector's chunk), base blocks per derived chunk (one
    // block one level up) and derived chunks kept.
    static constexpr std::size_t kHeldBlocks = ChunkedVector<std::pair<double, double>>::kChunk;
    static constexpr std::size_t kChunkBlocks = kFanOut;
    static constexpr std::size_t kCachedChunks = 2048;

    // Bounded or not; set before the first row (a pyramid with rows is cleared).
    void setBounded(bool bounded);
    [[nodiscard]] bool bounded() const noexcept { return bounded_; }
    // Bytes held: the levels' chunks and the derived chunks.
    [[nodiscard]] std::size_t memoryBytes() const noexcept;

    // Extends the pyramid by rows continuing the series given so far.
    void append(const double* values, std::size_t count);
    // Extends it by whole base blocks given as their extremes (size() must be a multiple of 64):
    // blocks computed elsewhere, on another thread or kept in the store's derived cache.
    void appendBlocks(std::span<const std::pair<double, double>> blocks);
    // The extremes of each complete block of 64 of values[0, count), appended to out, four
    // lanes at a time (a scalar min/max chain waits on each compare: a third of opening a big
    // file went there).
    template <class Out>
    static void blockExtremes(const double* values, std::size_t count, Out& out) {
        using V = double __attribute__((vector_size(32)));
        for (std::size_t b = 0; b + kBlock <= count; b += kBlock) {
            V lo;
            __builtin_memcpy(&lo, values + b, sizeof lo);
            V hi = lo;
            for (std::size_t i = b + 4; i < b + kBlock; i += 4) {
                V v;
                __builtin_memcpy(&v, values + i, sizeof v);
                lo = v < lo ? v : lo;
                hi = hi < v ? v : hi;
            }
            const double l01 = lo[1] < lo[0] ? lo[1] : lo[0];
            const double l23 = lo[3] < lo[2] ? lo[3] : lo[2];
            const double h01 = hi[0] < hi[1] ? hi[1] : hi[0];
            const double h23 = hi[2] < hi[3] ? hi[3] : hi[2];
            out.emplace_back(l23 < l01 ? l23 : l01, h01 < h23 ? h23 : h01);
        }
    }
    void clear();
    [[nodiscard]] std::size_t size() const noexcept { return rows_; }
    // Complete base blocks.
    [[nodiscard]] std::size_t blocks() const noexcept {
        return levels_.empty() ? 0 : levels_[0].size();
    }

    // The extremes of base blocks [a, b) (b <= blocks(), a < b); a bounded pyramid derives the
    // base blocks it no longer holds from rowAt(i).
    template <class RowAt>
    [[nodiscard]] std::pair<double, double> blockRange(std::size_t a, std::size_t b,
                                                       const RowAt& rowAt) const {
        const std::pair<double, double> first = baseBlock(a, rowAt);
        double lo = first.first;
        double hi = first.second;
        const auto take = [&](std::size_t level, std::size_t x, std::size_t y) {
            for (std::size_t i = x; i < y; ++i) {
                const std::pair<double, double> e =
                    level == 0 ? baseBlock(i, rowAt) : levels_[level][i];
                lo = e.first < lo ? e.first : lo;
                hi = e.second > hi ? e.second : hi;
            }
        };
        // Bottom up: at each level the pieces before the first and after the last whole block
        // of the level above (fewer than 16 each), then the whole blocks one level up. A block
        // one level up is whole when all its 16 blocks below lie in [a, b), so none is partial.
        for (std::size_t level = 0; level < levels_.size(); ++level) {
            const std::size_t upA = (a + kFanOut - 1) >> kShift;
            const std::size_t upB = b >> kShift;
            if (level + 1 == levels_.size() || upA >= upB) {
                take(level, a, b);
                break;
            }
            take(level, a, upA << kShift);
            take(level, upB << kShift, b);
            a = upA;
            b = upB;
        }
        return {lo, hi};
    }
    // The extremes of rows [begin, end) (end <= size(), begin < end): whole blocks from the
    // pyramid, the pieces at both ends from rowAt(i) (the rows, in the store).
    // A range that starts on a block boundary reads no row before its first whole block: a
    // decimation over hours snaps its buckets to blocks and then reads the store only at the
    // very end (each row read elsewhere would map another chunk of the column).
    template <class RowAt>
    [[nodiscard]] std::pair<double, double> range(std::size_t begin, std::size_t end,
                                                  const RowAt& rowAt) const {
        const std::size_t a = (begin + kBlock - 1) >> kBlockShift;
        const std::size_t b = std::min(end >> kBlockShift, blocks());
        double lo = 0.0;
        double hi = 0.0;
        const auto rows = [&](std::size_t x, std::size_t y) {
            for (std::size_t i = x; i < y; ++i) {
                const double v = rowAt(i);
                lo = v < lo ? v : lo;
                hi = v > hi ? v : hi;
            }
        };
        if (a >= b) {
            lo = rowAt(begin);
            hi = lo;
            rows(begin + 1, end);
            return {lo, hi};
        }
        std::tie(lo, hi) = blockRange(a, b, rowAt);
        rows(begin, a << kBlockShift);
        rows(b << kBlockShift, end);
        return {lo, hi};
    }

private:
    void pushBlock(std::pair<double, double> extremes);
    // Frees the base blocks before the newest whole chunk (bounded only).
    void releaseOldBlocks();

    // Base block i, held or derived from the rows.
    template <class RowAt>
    [[nodiscard]] std::pair<double, double> baseBlock(std::size_t i, const RowAt& rowAt) const {
        if (i >= levels_[0].firstHeld()) {
            return levels_[0][i];
        }
        const std::size_t chunk = i / kChunkBlocks;
        if (const auto it = slotOf_.find(chunk); it != slotOf_.end()) {
            Derived& d = derived_[it->second];
            d.used = ++uses_;
            return d.blocks[i % kChunkBlocks];
        }
        Derived& d = derivedSlot(chunk);
        // Every block of the chunk is below firstHeld(), so whole: kChunkBlocks * 64 rows.
        const std::size_t first = chunk * kChunkBlocks * kBlock;
        std::array<double, kChunkBlocks * kBlock> rows;
        for (std::size_t r = 0; r < rows.size(); ++r) {
            rows[r] = rowAt(first + r);
        }
        Blocks out{d.blocks};
        blockExtremes(rows.data(), rows.size(), out);
        return d.blocks[i % kChunkBlocks];
    }

    // A chunk of base blocks derived again from the rows.
    struct Derived {
        std::size_t chunk = 0;
        std::size_t used = 0; // uses_ at its last use
        std::array<std::pair<double, double>, kChunkBlocks> blocks;
    };
    // blockExtremes' output into a Derived's array.
    struct Blocks {
        std::array<std::pair<double, double>, kChunkBlocks>& to;
        std::size_t n = 0;
        void emplace_back(double lo, double hi) noexcept { to[n++] = {lo, hi}; }
    };
    // The slot for a chunk about to be derived: a free one, else the least recently used.
    Derived& derivedSlot(std::size_t chunk) const;

    // levels_[k]: extremes of blocks of 64 * 16^k rows; complete blocks only at level 0, the
    // last entry of a higher level may cover a partial block (never used for a range past it).
    std::vector<ChunkedVector<std::pair<double, double>>> levels_;
    std::pair<double, double> partial_{0.0, 0.0}; // the rows of the unfinished base block
    std::size_t rows_ = 0;
    bool bounded_ = false;
    // The derived chunks (GUI thread only, as every use of a pyramid).
    mutable std::vector<Derived> derived_;
    mutable std::unordered_map<std::size_t, std::size_t> slotOf_; // chunk -> index in derived_
    mutable std::size_t uses_ = 0;
};

} // namespace imutester::display
