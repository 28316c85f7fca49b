#pragma once

#include "store/SampleStore.h"

#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

namespace imutester::store {

// Data derived from a store and kept beside it so that reopening a file costs no recomputation
// (the time series' pyramid of extremes, the Allan results of a column): one file per key under
// <store>/derived/. A file is valid only for the store it was made from: its header repeats the
// key, the store's rows and what the store is a cache of (source size and mtime), and anything
// else (another version, a cut file, a rebuilt store) reads as absent. Writing is best effort:
// a cache that cannot be written (read-only folder, disk full, a store whose folder is already
// gone) is simply not kept.
// 16 hex digits naming a cache entry (FNV-1a of text): derived files, and the import cache's
// folders.
[[nodiscard]] std::string hashName(std::string_view text);

[[nodiscard]] std::optional<std::string> readDerived(const SampleStore& store,
                                                     std::string_view key);
bool writeDerived(const SampleStore& store, std::string_view key, std::string_view bytes) noexcept;
// readDerived of a payload of exactly `bytes` bytes, straight into out (no copy of a big
// payload through a string); false when absent, stale or of another length.
[[nodiscard]] bool readDerivedInto(const SampleStore& store, std::string_view key, void* out,
                                   std::size_t bytes);

// Little helpers to put plain values into such a payload and take them out again, bounds
// checked (a short payload reads as false, never past its end).
class DerivedWriter {
public:
    template <class T> void put(const T& value) {
        static_assert(std::is_trivially_copyable_v<T>);
        bytes_.append(reinterpret_cast<const char*>(&value), sizeof value);
    }
    void putString(std::string_view text) {
        put<std::uint64_t>(text.size());
        bytes_.append(text);
    }
    [[nodiscard]] const std::string& bytes() const noexcept { return bytes_; }

private:
    std::string bytes_;
};

class DerivedReader {
public:
    explicit DerivedReader(std::string_view bytes)
        : bytes_(bytes) {}
    template <class T> [[nodiscard]] bool get(T& value) {
        static_assert(std::is_trivially_copyable_v<T>);
        if (bytes_.size() - at_ < sizeof value) {
            return false;
        }
        std::memcpy(&value, bytes_.data() + at_, sizeof value);
        at_ += sizeof value;
        return true;
    }
    [[nodiscard]] bool getString(std::string& text) {
        std::uint64_t n = 0;
        if (!get(n) || bytes_.size() - at_ < n) {
            return false;
        }
        text.assign(bytes_.substr(at_, n));
        at_ += n;
        return true;
    }
    // The bytes not yet read (for a bulk array: check its size first).
    [[nodiscard]] std::string_view rest() const noexcept { return bytes_.substr(at_); }
    void skip(std::size_t n) noexcept { at_ += std::min(n, bytes_.size() - at_); }
    [[nodiscard]] bool atEnd() const noexcept { return at_ == bytes_.size(); }

private:
    std::string_view bytes_;
    std::size_t at_ = 0;
};

} // namespace imutester::store
