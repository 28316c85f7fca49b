#pragma once

#include "display/ChunkedVector.h"

#include <cstddef>
#include <span>
#include <tuple>
#include <utility>
#include <vector>

namespace imutester::display {

// Minimum and maximum of every block of 64, 1024, 16384, ... rows of a growing series, kept in
// memory while the rows themselves stay in the store: 0.13 bytes a row (an 8-hour session at
// 1 kHz: 3.8 MB a column), so the extremes of any long range come from a few dozen lookups and
// only the pieces of a range shorter than a block are read from the rows.
class BlockPyramid {
public:
    static constexpr std::size_t kBlockShift = 6; // rows per base block: 64
    static constexpr std::size_t kBlock = std::size_t{1} << kBlockShift;
    static constexpr std::size_t kShift = 4; // blocks per block one level up: 16
    static constexpr std::size_t kFanOut = std::size_t{1} << kShift;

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

    // The extremes of base blocks [a, b) (b <= blocks(), a < b).
    [[nodiscard]] std::pair<double, double> blockRange(std::size_t a, std::size_t b) const noexcept;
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
        std::tie(lo, hi) = blockRange(a, b);
        rows(begin, a << kBlockShift);
        rows(b << kBlockShift, end);
        return {lo, hi};
    }

private:
    void pushBlock(std::pair<double, double> extremes);

    // levels_[k]: extremes of blocks of 64 * 16^k rows; complete blocks only at level 0, the
    // last entry of a higher level may cover a partial block (never used for a range past it).
    std::vector<ChunkedVector<std::pair<double, double>>> levels_;
    std::pair<double, double> partial_{0.0, 0.0}; // the rows of the unfinished base block
    std::size_t rows_ = 0;
};

} // namespace imutester::display
