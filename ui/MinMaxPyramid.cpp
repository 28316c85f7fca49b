#include "MinMaxPyramid.h"

#include <algorithm>

namespace imutester::ui {

void MinMaxPyramid::clear() {
    levels_.clear();
    size_ = 0;
}

void MinMaxPyramid::append(std::span<const float> values) {
    for (const float v : values) {
        std::size_t block = size_++ >> kShift;
        std::pair<float, float> extremes{v, v};
        if (levels_.empty()) {
            levels_.emplace_back();
        }
        // Fold the sample into its block at every level, bottom up.
        for (std::size_t level = 0;; ++level) {
            std::vector<std::pair<float, float>>& blocks = levels_[level];
            if (blocks.size() <= block) {
                blocks.push_back(extremes);
            } else {
                blocks[block].first = std::min(blocks[block].first, extremes.first);
                blocks[block].second = std::max(blocks[block].second, extremes.second);
            }
            extremes = blocks[block];
            if (blocks.size() == 1) {
                break; // the top level: one block covers everything
            }
            if (levels_.size() == level + 1) {
                // This level just got its second block: build the level above from it.
                std::vector<std::pair<float, float>> up;
                for (std::size_t j = 0; j < levels_[level].size(); ++j) {
                    const std::pair<float, float>& b = levels_[level][j];
                    if (up.size() <= (j >> kShift)) {
                        up.push_back(b);
                    } else {
                        up.back().first = std::min(up.back().first, b.first);
                        up.back().second = std::max(up.back().second, b.second);
                    }
                }
                levels_.push_back(std::move(up)); // invalidates `blocks`: leave the loop now
                break;
            }
            block >>= kShift;
        }
    }
}

std::pair<float, float> MinMaxPyramid::range(std::span<const float> series, std::size_t begin,
                                             std::size_t end) const noexcept {
    float lo = series[begin];
    float hi = series[begin];
    const auto samples = [&](std::size_t a, std::size_t b) {
        for (std::size_t i = a; i < b; ++i) {
            lo = std::min(lo, series[i]);
            hi = std::max(hi, series[i]);
        }
    };
    const auto blocks = [&](const std::vector<std::pair<float, float>>& level, std::size_t a,
                            std::size_t b) {
        for (std::size_t i = a; i < b; ++i) {
            lo = std::min(lo, level[i].first);
            hi = std::max(hi, level[i].second);
        }
    };
    // Bottom up: at each level the pieces before the first and after the last whole block of the
    // level above (fewer than 16 each), then the whole blocks one level up. Every block used
    // lies inside [begin, end), so none is the partial last block of its level.
    std::size_t a = (begin + kFanOut - 1) >> kShift; // the whole level-1 blocks: [a, b)
    std::size_t b = end >> kShift;
    if (a >= b) {
        samples(begin, end);
        return {lo, hi};
    }
    samples(begin, a << kShift);
    samples(b << kShift, end);
    for (std::size_t level = 0; level < levels_.size(); ++level) {
        const std::size_t upA = (a + kFanOut - 1) >> kShift;
        const std::size_t upB = b >> kShift;
        if (level + 1 == levels_.size() || upA >= upB) {
            blocks(levels_[level], a, b);
            break;
        }
        blocks(levels_[level], a, upA << kShift);
        blocks(levels_[level], upB << kShift, b);
        a = upA;
        b = upB;
    }
    return {lo, hi};
}

} // namespace imutester::ui
