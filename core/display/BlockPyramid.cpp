#include "BlockPyramid.h"

#include <algorithm>
#include <stdexcept>

namespace imutester::display {

void BlockPyramid::clear() {
    levels_.clear();
    partial_ = {0.0, 0.0};
    rows_ = 0;
}

void BlockPyramid::append(const double* values, std::size_t count) {
    for (std::size_t i = 0; i < count; ++i) {
        const double v = values[i];
        if ((rows_ & (kBlock - 1)) == 0) {
            partial_ = {v, v};
        } else {
            partial_.first = std::min(partial_.first, v);
            partial_.second = std::max(partial_.second, v);
        }
        ++rows_;
        if ((rows_ & (kBlock - 1)) == 0) {
            pushBlock(partial_);
        }
    }
}

void BlockPyramid::appendBlocks(std::span<const std::pair<double, double>> blocks) {
    if ((rows_ & (kBlock - 1)) != 0) {
        throw std::logic_error("BlockPyramid::appendBlocks after a partial block");
    }
    if (rows_ != 0 || blocks.size() < 2) {
        for (const std::pair<double, double>& b : blocks) {
            rows_ += kBlock;
            pushBlock(b);
        }
        return;
    }
    // A whole file's blocks at once: each level folded from the one below in one pass, as
    // pushBlock would have built it block by block.
    levels_.clear();
    levels_.emplace_back();
    for (const std::pair<double, double>& b : blocks) {
        levels_[0].push_back(b);
    }
    rows_ = blocks.size() * kBlock;
    while (levels_.back().size() > 1) {
        const auto& below = levels_.back();
        ChunkedVector<std::pair<double, double>> up;
        for (std::size_t j = 0; j < below.size(); j += kFanOut) {
            std::pair<double, double> e = below[j];
            for (std::size_t i = j + 1; i < std::min(below.size(), j + kFanOut); ++i) {
                e.first = std::min(e.first, below[i].first);
                e.second = std::max(e.second, below[i].second);
            }
            up.push_back(e);
        }
        levels_.push_back(std::move(up));
    }
}

void BlockPyramid::pushBlock(std::pair<double, double> extremes) {
    if (levels_.empty()) {
        levels_.emplace_back();
    }
    levels_[0].push_back(extremes);
    std::size_t index = levels_[0].size() - 1;
    for (std::size_t level = 1;; ++level) {
        index >>= kShift;
        if (levels_[level - 1].size() <= 1) {
            break; // one block covers everything below: no level above yet
        }
        if (levels_.size() == level) {
            // The level below just got its second block: build this level from it.
            ChunkedVector<std::pair<double, double>> up;
            const auto& below = levels_[level - 1];
            for (std::size_t j = 0; j < below.size(); ++j) {
                if (up.size() <= (j >> kShift)) {
                    up.push_back(below[j]);
                } else {
                    up.back().first = std::min(up.back().first, below[j].first);
                    up.back().second = std::max(up.back().second, below[j].second);
                }
            }
            levels_.push_back(std::move(up));
            break;
        }
        auto& blocks = levels_[level];
        if (blocks.size() <= index) {
            blocks.push_back(extremes);
        } else {
            blocks[index].first = std::min(blocks[index].first, extremes.first);
            blocks[index].second = std::max(blocks[index].second, extremes.second);
        }
    }
}

std::pair<double, double> BlockPyramid::blockRange(std::size_t a, std::size_t b) const noexcept {
    double lo = levels_[0][a].first;
    double hi = levels_[0][a].second;
    const auto take = [&](const ChunkedVector<std::pair<double, double>>& level, std::size_t x,
                          std::size_t y) {
        for (std::size_t i = x; i < y; ++i) {
            lo = std::min(lo, level[i].first);
            hi = std::max(hi, level[i].second);
        }
    };
    // Bottom up: at each level the pieces before the first and after the last whole block of
    // the level above (fewer than 16 each), then the whole blocks one level up. A block one
    // level up is whole when all its 16 blocks below lie in [a, b), so none is partial.
    for (std::size_t level = 0; level < levels_.size(); ++level) {
        const std::size_t upA = (a + kFanOut - 1) >> kShift;
        const std::size_t upB = b >> kShift;
        if (level + 1 == levels_.size() || upA >= upB) {
            take(levels_[level], a, b);
            break;
        }
        take(levels_[level], a, upA << kShift);
        take(levels_[level], upB << kShift, b);
        a = upA;
        b = upB;
    }
    return {lo, hi};
}

} // namespace imutester::display
