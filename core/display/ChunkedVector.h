#pragma once

#include <algorithm>
#include <cstddef>
#include <memory>
#include <vector>

namespace imutester::display {

// A growing array in fixed chunks of 2^Shift elements: appending never moves what is there.
// std::vector doubles and copies, and on the GUI thread of a long session that copy (with the
// page faults of its fresh memory) came every time the history doubled: 100 ms at 2.3 hours of
// 1 kHz, 200 ms at 4.7 hours. Here each chunk is allocated once, when the first element in it
// arrives.
template <class T, std::size_t Shift = 10> class ChunkedVector {
public:
    static constexpr std::size_t kChunk = std::size_t{1} << Shift;

    void push_back(const T& value) {
        if ((size_ & (kChunk - 1)) == 0) {
            chunks_.push_back(std::make_unique_for_overwrite<T[]>(kChunk));
        }
        chunks_.back()[size_ & (kChunk - 1)] = value;
        ++size_;
    }
    [[nodiscard]] T& operator[](std::size_t i) noexcept {
        return chunks_[i >> Shift][i & (kChunk - 1)];
    }
    [[nodiscard]] const T& operator[](std::size_t i) const noexcept {
        return chunks_[i >> Shift][i & (kChunk - 1)];
    }
    [[nodiscard]] T& back() noexcept { return (*this)[size_ - 1]; }
    [[nodiscard]] std::size_t size() const noexcept { return size_; }
    [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
    // Elements allocated (whole chunks still held).
    [[nodiscard]] std::size_t capacity() const noexcept {
        return (chunks_.size() - released_) * kChunk;
    }
    // Frees the chunks wholly before element i (they must not be read again); indices of the
    // others stay as they were.
    void releaseBefore(std::size_t i) noexcept {
        for (; released_ < std::min(i >> Shift, chunks_.size()); ++released_) {
            chunks_[released_].reset();
        }
    }
    // The first element still held (a multiple of kChunk).
    [[nodiscard]] std::size_t firstHeld() const noexcept { return released_ << Shift; }
    void clear() noexcept {
        chunks_.clear();
        size_ = 0;
        released_ = 0;
    }

private:
    std::vector<std::unique_ptr<T[]>> chunks_;
    std::size_t size_ = 0;
    std::size_t released_ = 0; // chunks freed at the front
};

} // namespace imutester::display
