#include "BlockPyramid.h"

#include <algorithm>
#include <stdexcept>

namespace imutester::display {

void BlockPyramid::clear() {
    levels_.clear();
    derived_.clear();
    slotOf_.clear();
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
    releaseOldBlocks();
}

void BlockPyramid::pushBlock(std::pair<double, double> extremes) {
    if (levels_.empty()) {
        levels_.emplace_back();
    }
    levels_[0].push_back(extremes);
    releaseOldBlocks();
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

void BlockPyramid::setBounded(bool bounded) {
    clear();
    bounded_ = bounded;
}

std::size_t BlockPyramid::memoryBytes() const noexcept {
    std::size_t bytes = 0;
    for (const auto& level : levels_) {
        bytes += level.capacity() * sizeof(std::pair<double, double>);
    }
    // The derived chunks and their index (a node and a bucket each, about).
    bytes += derived_.capacity() * sizeof(Derived) + slotOf_.size() * 4 * sizeof(std::size_t);
    return bytes;
}

void BlockPyramid::releaseOldBlocks() {
    if (!bounded_ || levels_.empty()) {
        return;
    }
    const std::size_t n = levels_[0].size();
    // Keep the newest whole chunk and the growing one: a live plot's last minute needs no row.
    if (n >= 2 * kHeldBlocks) {
        levels_[0].releaseBefore((n / kHeldBlocks - 1) * kHeldBlocks);
    }
}

BlockPyramid::Derived& BlockPyramid::derivedSlot(std::size_t chunk) const {
    Derived* slot = nullptr;
    if (derived_.size() < kCachedChunks) {
        slot = &derived_.emplace_back();
    } else {
        slot =
            &*std::min_element(derived_.begin(), derived_.end(),
                               [](const Derived& x, const Derived& y) { return x.used < y.used; });
        slotOf_.erase(slot->chunk);
    }
    slotOf_[chunk] = static_cast<std::size_t>(slot - derived_.data());
    slot->chunk = chunk;
    slot->used = ++uses_;
    return *slot;
}

} // namespace imutester::display
