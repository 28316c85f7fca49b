#pragma once

#include "logs/LogTable.h"

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

namespace imutester::logs {

static_assert(std::endian::native == std::endian::little,
              "the log readers assume a little-endian host");

// The bytes of a log, read at offsets: a file read through a window (a multi-GB log is never
// loaded whole) or bytes in memory (tests, fuzzing, a decompressed chunk).
class ByteSource {
public:
    explicit ByteSource(std::string name)
        : name_(std::move(name)) {}
    virtual ~ByteSource() = default;
    ByteSource(const ByteSource&) = delete;
    ByteSource& operator=(const ByteSource&) = delete;

    [[nodiscard]] virtual std::uint64_t size() const noexcept = 0;
    // n bytes at offset, valid until the next call; the caller checks has(offset, n) first.
    [[nodiscard]] virtual std::span<const std::uint8_t> view(std::uint64_t offset,
                                                             std::size_t n) = 0;

    [[nodiscard]] bool has(std::uint64_t offset, std::uint64_t n) const noexcept {
        return offset <= size() && n <= size() - offset;
    }
    [[nodiscard]] const std::string& name() const noexcept { return name_; }
    // Throws io::InputError "NAME: byte OFFSET: reason".
    [[noreturn]] void fail(std::uint64_t offset, const std::string& reason) const;
    // "byte OFFSET: reason", for warnings.
    [[nodiscard]] static std::string at(std::uint64_t offset, const std::string& reason);

private:
    std::string name_;
};

// A file through a 1 MiB window; reads larger than the window go to a buffer of their size.
class FileSource final : public ByteSource {
public:
    // Throws io::InputError when the file cannot be opened. report, when set, hears the offset
    // of each window read and can stop the read (ReadCancelled).
    explicit FileSource(const std::string& path, const ReadProgress* report = nullptr);
    ~FileSource() override;

    [[nodiscard]] std::uint64_t size() const noexcept override { return size_; }
    [[nodiscard]] std::span<const std::uint8_t> view(std::uint64_t offset, std::size_t n) override;

private:
    int fd_ = -1;
    std::uint64_t size_ = 0;
    std::vector<std::uint8_t> window_;
    std::uint64_t windowOffset_ = 0;
    std::size_t windowBytes_ = 0;
    std::vector<std::uint8_t> large_;
    const ReadProgress* report_ = nullptr;

    void reportAt(std::uint64_t offset) const;
};

// Bytes owned elsewhere (they must outlive the source).
class MemorySource final : public ByteSource {
public:
    MemorySource(std::string name, std::span<const std::uint8_t> bytes,
                 std::uint64_t baseOffset = 0)
        : ByteSource(std::move(name))
        , bytes_(bytes)
        , base_(baseOffset) {}

    [[nodiscard]] std::uint64_t size() const noexcept override { return bytes_.size(); }
    [[nodiscard]] std::span<const std::uint8_t> view(std::uint64_t offset, std::size_t n) override {
        return bytes_.subspan(static_cast<std::size_t>(offset), n);
    }
    // Offset of these bytes in the file they came from (0 for a decompressed chunk's own bytes).
    [[nodiscard]] std::uint64_t baseOffset() const noexcept { return base_; }

private:
    std::span<const std::uint8_t> bytes_;
    std::uint64_t base_ = 0;
};

// Little-endian fields; the caller has checked the bytes are there.
template <typename T> [[nodiscard]] inline T loadLe(const std::uint8_t* p) noexcept {
    T v;
    std::memcpy(&v, p, sizeof(T));
    return v;
}

} // namespace imutester::logs
