#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace imutester::store {

// The file, open for reading; closes on scope exit.
class InputFile {
public:
    // Throws io::InputError with the loader's "cannot open" and "read error" messages.
    explicit InputFile(const std::string& path);
    ~InputFile();
    InputFile(const InputFile&) = delete;
    InputFile& operator=(const InputFile&) = delete;
    [[nodiscard]] std::uint64_t size() const noexcept { return size_; }

    // Up to n bytes at offset into to; 0 at the end of the file. A failure is the loader's
    // "read error".
    std::size_t readAt(char* to, std::size_t n, std::uint64_t offset) const;

private:
    std::string path_;
    int fd_ = -1;
    std::uint64_t size_ = 0;
};

// Bytes of a file from `from` up to `limit`, read a window at a time into a buffer that stays
// in the caches. Reading beats mapping here: on the 2-core VM of docs/benchmarks.md, pread into
// a 256 KiB buffer moves 9 GB/s per core out of the page cache, while mapping the same pages
// (page tables set up and torn down, each entry a hypervisor call) and reading them gave
// 2 GB/s, which was a third of the parse's time.
class TextWindow {
public:
    // buffer and capacity belong to the caller, who keeps them from one piece to the next; they
    // grow here to a window and a line of the loader's longest.
    TextWindow(const InputFile& file, std::uint64_t from, std::uint64_t limit, std::size_t chunk,
               std::unique_ptr<char[]>& buffer, std::size_t& capacity, const std::string& path);

    [[nodiscard]] const char* begin() const noexcept { return data_; }
    [[nodiscard]] const char* end() const noexcept { return data_ + size_; }
    // Everything up to the limit has been read.
    [[nodiscard]] bool complete() const noexcept { return next_ == limit_; }
    [[nodiscard]] std::uint64_t offsetOf(const char* p) const noexcept {
        return base_ + static_cast<std::uint64_t>(p - data_);
    }

    // Keeps the bytes from p on and reads on until `want` bytes follow p, or to the limit;
    // returns p's new address (the kept bytes move to the buffer's start).
    const char* fill(const char* p, std::size_t want);

    // fill(p, chunk): the next window.
    const char* refill(const char* p) { return fill(p, chunk_); }
    // fill with more than what follows p (a line not yet ended): a window more, or twice as
    // much, so that a long line is not moved again and again.
    const char* extend(const char* p) {
        const auto kept = static_cast<std::size_t>(end() - p);
        return fill(p, kept + std::max(kept, chunk_));
    }

private:
    const InputFile& file_;
    const std::string& path_;
    std::size_t chunk_;
    char* data_ = nullptr;
    std::size_t capacity_ = 0;
    std::size_t size_ = 0;   // bytes in the buffer
    std::uint64_t base_ = 0; // the file offset of data_[0]
    std::uint64_t next_ = 0; // the file offset of the next byte to read
    std::uint64_t limit_ = 0;
};

} // namespace imutester::store
