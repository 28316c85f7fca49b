#include "store/CsvBodyParser.h"

#include "store/TextWindow.h"

#include "io/RowScanner.h"

#include <fast_float/fast_float.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#include <emmintrin.h>

namespace imutester::store {
namespace {

constexpr std::size_t kMaxIntegerWidth = 64;

constexpr std::uint64_t kPowersOf10[9] = {1,      10,      100,      1000,     10000,
                                          100000, 1000000, 10000000, 100000000};

// The value of the first n (1..8) characters of word, all digits.
inline std::uint64_t digitsValue(std::uint64_t word, std::size_t n) noexcept {
    std::uint64_t t = (word ^ 0x3030303030303030ULL) << (8 * (8 - n)); // leading zeros
    t = (t * 10) + (t >> 8);
    t = (((t & 0x000000ff000000ffULL) * 0x000f424000000064ULL) +
         (((t >> 16) & 0x000000ff000000ffULL) * 0x0000271000000001ULL)) >>
        32;
    return t;
}

// Bit i of each mask describes p[i], for the 64 bytes from p: the delimiter or a newline,
// the newline, a minus, anything that is none of these nor a digit.
struct RowMasks {
    std::uint64_t separators = 0;
    std::uint64_t newline = 0;
    std::uint64_t minus = 0;
    std::uint64_t other = 0;
};
[[nodiscard]] inline RowMasks rowMasks(const char* p, char delimiter) noexcept {
    const __m128i delimiters = _mm_set1_epi8(delimiter);
    const __m128i newline = _mm_set1_epi8('\n');
    const __m128i minus = _mm_set1_epi8('-');
    const __m128i zero = _mm_set1_epi8('0');
    const __m128i nine = _mm_set1_epi8('9');
    RowMasks m;
    for (int i = 0; i < 4; ++i) {
        const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * i));
        const __m128i isNewline = _mm_cmpeq_epi8(b, newline);
        const __m128i isSeparator = _mm_or_si128(_mm_cmpeq_epi8(b, delimiters), isNewline);
        const __m128i isMinus = _mm_cmpeq_epi8(b, minus);
        const __m128i isDigit = _mm_and_si128(_mm_cmpeq_epi8(_mm_max_epu8(b, zero), b),
                                              _mm_cmpeq_epi8(_mm_min_epu8(b, nine), b));
        const __m128i known = _mm_or_si128(_mm_or_si128(isSeparator, isMinus), isDigit);
        const auto bits = [](__m128i v) {
            return static_cast<std::uint64_t>(static_cast<std::uint32_t>(_mm_movemask_epi8(v)));
        };
        const int shift = 16 * i;
        m.separators |= bits(isSeparator) << shift;
        m.newline |= bits(isNewline) << shift;
        m.minus |= bits(isMinus) << shift;
        m.other |= (bits(known) ^ 0xffffu) << shift;
    }
    // Only the first newline ends the row.
    m.newline &= ~m.newline + 1;
    return m;
}

} // namespace

// The private members below are defined inline, as they were in the class body when the parser
// lived in TableImport.cpp: the library is compiled position-independent, where a member with
// external linkage that is not inline may be interposed and is never inlined, and the row
// functions must inline into parseLines (a call per row cost the import speed).
CsvBodyParser::CsvBodyParser(const std::string& path, const InputFile& file, const Head& head,
                             std::vector<ValueType> types, std::size_t pieceBytes,
                             std::size_t readBytes)
    : path_(path)
    , file_(file)
    , head_(head)
    , types_(std::move(types))
    , width_(types_.size())
    , pieceBytes_(std::max<std::size_t>(1, pieceBytes))
    , readBytes_(std::max<std::size_t>(1, readBytes))
    , delimiter_(head.table.delimiter)
    , blankDelimited_(delimiter_ == ' ' || delimiter_ == '\t')
    , integerRows_(!blankDelimited_ && width_ <= kMaxIntegerWidth &&
                   std::none_of(types_.begin(), types_.end(),
                                [](ValueType t) { return t == ValueType::Float64; })) {}

std::size_t CsvBodyParser::pieces() const noexcept {
    const std::uint64_t body = file_.size() - head_.end;
    return static_cast<std::size_t>((body + pieceBytes_ - 1) / pieceBytes_);
}

// Hazard: slot.piece and slot.done belong to the pipeline (under its mutex), not to this.
void CsvBodyParser::parse(std::size_t piece, Slot& slot) const {
    slot.rows = 0;
    slot.lines = 0;
    slot.annotations.clear();
    slot.droppedLine.reset();
    slot.error.reset();
    slot.errorLine = 0;
    slot.needsFloat = false;
    slot.failure = nullptr;
    try {
        parseLines(piece, slot);
    } catch (const NeedsFloat&) {
        slot.needsFloat = true;
    } catch (...) {
        slot.failure = std::current_exception();
    }
}

inline void CsvBodyParser::reserve(Slot& slot, std::size_t rows) const {
    if (rows <= slot.capacity && slot.columns.size() == width_) {
        return;
    }
    const std::size_t capacity = std::max(rows, slot.capacity * 2);
    std::vector<std::unique_ptr<std::byte[]>> grown(width_);
    for (std::size_t k = 0; k < width_; ++k) {
        // Default-initialised: pages are touched only as rows are written.
        grown[k].reset(new std::byte[capacity * widthOf(types_[k])]);
        if (k < slot.columns.size() && slot.rows > 0) {
            std::memcpy(grown[k].get(), slot.columns[k].get(), slot.rows * widthOf(types_[k]));
        }
    }
    slot.columns = std::move(grown);
    slot.capacity = capacity;
}

inline void CsvBodyParser::parseLines(std::size_t piece, Slot& slot) const {
    const std::uint64_t size = file_.size();
    const std::uint64_t begin = head_.end + static_cast<std::uint64_t>(piece) * pieceBytes_;
    const std::uint64_t end = std::min<std::uint64_t>(size, begin + pieceBytes_);
    slot.bytes = end - begin;
    // Lines that start before `end` are ours; the last may run on for a line's length.
    const std::uint64_t limit = std::min<std::uint64_t>(size, end + io::kMaxLineBytes + 2);
    const bool atEof = limit == size;
    TextWindow text(file_, piece == 0 ? begin : begin - 1, limit, readBytes_, slot.text,
                    slot.textCapacity, path_);
    reserve(slot, std::max<std::size_t>(64, pieceBytes_ / (2 * width_) + 16));
    const char* p = text.refill(text.begin());
    if (piece > 0) {
        // The piece's first line starts after the first newline at or past begin - 1.
        while (true) {
            const auto* nl = static_cast<const char*>(
                std::memchr(p, '\n', static_cast<std::size_t>(text.end() - p)));
            if (nl != nullptr) {
                p = nl + 1;
                break;
            }
            if (text.complete() || text.offsetOf(text.end()) >= end) {
                return; // no line starts here: inside one that an earlier piece reads
            }
            p = text.refill(text.end());
        }
    }
    // A window is refilled when fewer bytes than this are left in it.
    const std::size_t lowWater = std::min<std::size_t>(4096, readBytes_ / 2 + 1);
    while (text.offsetOf(p) < end) {
        if (static_cast<std::size_t>(text.end() - p) < lowWater) {
            p = text.refill(p);
        }
        ++slot.lines;
        if (slot.rows == slot.capacity) {
            reserve(slot, slot.capacity * 2);
        }
        if (*p != '#' && *p != '\n') {
            const char* next =
                integerRows_ ? integerRow(p, text.end(), slot) : fastRow(p, text.end(), slot);
            if (next != nullptr && static_cast<std::size_t>(next - p - 1) <= io::kMaxLineBytes) {
                ++slot.rows;
                p = next;
                continue;
            }
        }
        // The general path: find the line, classify it, and parse it as the loader does.
        const char* nl = nullptr;
        for (std::size_t searched = 0;;) {
            nl = static_cast<const char*>(std::memchr(
                p + searched, '\n', static_cast<std::size_t>(text.end() - p) - searched));
            const auto held = static_cast<std::size_t>(text.end() - p);
            if (nl != nullptr || text.complete() || held >= io::kMaxLineBytes + 2) {
                break;
            }
            searched = held;
            p = text.extend(p);
        }
        bool terminated = nl != nullptr;
        std::string_view line;
        if (nl != nullptr) {
            line = std::string_view(p, static_cast<std::size_t>(nl - p));
        } else if (atEof && text.complete()) {
            line = std::string_view(p, static_cast<std::size_t>(text.end() - p));
        } else {
            // Longer than the loader's limit: its "line longer than 1 MiB".
            line = std::string_view(p, io::kMaxLineBytes + 1);
            terminated = true;
        }
        if (!generalLine(line, terminated, slot)) {
            return;
        }
        p = nl != nullptr ? nl + 1 : text.end();
    }
}

// One line that the fast path did not take; false when the piece stops at it (an error).
inline bool CsvBodyParser::generalLine(std::string_view line, bool terminated, Slot& slot) const {
    if (line.size() <= io::kMaxLineBytes) {
        const std::string_view content = io::trimBlanks(line);
        if (content.empty()) {
            return true;
        }
        if (content.front() == '#') {
            slot.annotations.push_back({slot.rows, std::string(io::trimBlanks(content.substr(1)))});
            return true;
        }
    }
    std::string text = head_.context;
    text.append(line);
    if (terminated) {
        text += '\n';
    }
    io::TextTable t;
    try {
        t = io::parseTextTable(text, path_);
    } catch (const io::InputError& e) {
        slot.error = e;
        slot.errorLine = e.line() == head_.contextLines + 1 ? slot.lines : 0;
        return false;
    }
    const std::size_t contextRows = 1;
    if (t.rows == contextRows) {
        slot.droppedLine = slot.lines; // a truncated last row, dropped with a warning
        return true;
    }
    for (std::size_t k = 0; k < width_; ++k) {
        store(slot, k, t.columns[k].back());
    }
    ++slot.rows;
    return true;
}

inline void CsvBodyParser::store(Slot& slot, std::size_t k, double v) const {
    std::byte* out = slot.columns[k].get();
    switch (types_[k]) {
    case ValueType::Int32: {
        if (!(v == std::floor(v) && v >= -2147483648.0 && v <= 2147483647.0)) {
            throw NeedsFloat{};
        }
        const auto i = static_cast<std::int32_t>(v);
        std::memcpy(out + slot.rows * 4, &i, 4);
        break;
    }
    case ValueType::Int64: {
        if (!(v == std::floor(v) && std::fabs(v) <= 9007199254740992.0)) {
            throw NeedsFloat{};
        }
        const auto i = static_cast<std::int64_t>(v);
        std::memcpy(out + slot.rows * 8, &i, 8);
        break;
    }
    case ValueType::Float64:
        std::memcpy(out + slot.rows * 8, &v, 8);
        break;
    }
}

// A parsed row of integers into the slot's next row; false (nothing stored) when a value
// does not fit its int32 column.
inline bool CsvBodyParser::storeIntegers(const std::int64_t* values, Slot& slot) const {
    for (std::size_t k = 0; k < width_; ++k) {
        if (types_[k] == ValueType::Int32 &&
            (values[k] < std::numeric_limits<std::int32_t>::min() ||
             values[k] > std::numeric_limits<std::int32_t>::max())) {
            return false;
        }
    }
    const std::size_t row = slot.rows;
    for (std::size_t k = 0; k < width_; ++k) {
        if (types_[k] == ValueType::Int32) {
            // The buffer is an array of std::byte: int32 objects live in it (C++20).
            reinterpret_cast<std::int32_t*>(slot.columns[k].get())[row] =
                static_cast<std::int32_t>(values[k]);
        } else {
            reinterpret_cast<std::int64_t*>(slot.columns[k].get())[row] = values[k];
        }
    }
    return true;
}

// The recordings' fast path: a terminated row of integers ("-12,345") separated by the
// delimiter, nothing else; the same contract as fastRow. Cells are read without a bound
// check per character while the window has 64 bytes left (a cell is cut at 18 digits),
// and stored once the whole row has parsed.
inline const char* CsvBodyParser::integerRow(const char* p, const char* end, Slot& slot) const {
    std::int64_t values[kMaxIntegerWidth];
    // The row's delimiters and newline found at once (SSE2, 64 bytes), and every byte up to
    // the newline checked to be a digit, a minus or a separator: each cell's bounds are then
    // known without reading the cell before it, and the cells parse side by side (a
    // digit-by-digit walk made every cell wait for the one before). Longer rows, and the
    // last 128 bytes of a window, take the one-cell-at-a-time path.
    if (end - p < 128 || width_ > 32) {
        return integerRowScalar(p, end, slot);
    }
    const RowMasks masks = rowMasks(p, delimiter_);
    if (masks.newline == 0) {
        return integerRowScalar(p, end, slot); // a row longer than 64 bytes
    }
    // The bytes of the row, its newline included.
    const std::uint64_t inRow = masks.newline ^ (masks.newline - 1);
    const std::uint64_t separators = masks.separators & inRow;    // the newline the last one
    const std::uint64_t starts = ((separators << 1) | 1) & inRow; // each cell's first byte
    if ((masks.other & inRow) != 0 || (masks.minus & inRow & ~starts) != 0) {
        return nullptr; // blanks, '\r', '.', 'e', '+': the other paths
    }
    // One separator per cell, counted as the cells are taken (std::popcount is a library
    // call on the x86-64 baseline, which has no popcnt instruction).
    std::uint64_t mask = separators;
    const char* cell = p;
    for (std::size_t k = 0; k < width_; ++k) {
        if (mask == 0) {
            return nullptr; // too few cells: the other paths report it
        }
        const char* const stop = p + std::countr_zero(mask);
        mask &= mask - 1;
        const bool negative = *cell == '-';
        const char* const digits = cell + (negative ? 1 : 0);
        const auto n = static_cast<std::size_t>(stop - digits);
        if (n == 0 || n > 18) {
            return nullptr;
        }
        std::uint64_t word;
        std::memcpy(&word, digits, 8);
        std::uint64_t v = 0;
        if (n <= 8) {
            v = digitsValue(word, n);
        } else {
            v = digitsValue(word, 8);
            for (std::size_t at = 8; at < n; at += 8) {
                std::memcpy(&word, digits + at, 8);
                const std::size_t take = std::min<std::size_t>(8, n - at);
                v = v * kPowersOf10[take] + digitsValue(word, take);
            }
        }
        values[k] = negative ? -static_cast<std::int64_t>(v) : static_cast<std::int64_t>(v);
        cell = stop + 1;
    }
    if (mask != 0) {
        return nullptr; // too many cells
    }
    p = cell;
    return storeIntegers(values, slot) ? p : nullptr;
}

inline const char* CsvBodyParser::integerRowScalar(const char* p, const char* end,
                                                   Slot& slot) const {
    std::int64_t values[kMaxIntegerWidth];
    for (std::size_t k = 0; k < width_; ++k) {
        if (end - p < 64) {
            return fastRow(p, end, slot);
        }
        const bool negative = *p == '-';
        p += negative ? 1 : 0;
        const char* const digits = p;
        std::int64_t v = 0;
        auto d = static_cast<unsigned>(*p) - '0';
        // At most 18 digits (no overflow; a 19th is not the delimiter and fails below).
        while (d < 10 && p - digits < 18) {
            v = v * 10 + d;
            d = static_cast<unsigned>(*++p) - '0';
        }
        if (p == digits || p - digits > 18) {
            return nullptr;
        }
        values[k] = negative ? -v : v;
        const char expected = k + 1 < width_ ? delimiter_ : '\n';
        if (*p != expected) {
            return nullptr; // blanks, '\r', '.', 'e', ...: fastRow or the general path
        }
        ++p;
    }
    return storeIntegers(values, slot) ? p : nullptr;
}

// The fast path: one terminated row of plain numbers (integers into integer columns), with
// the loader's cell rules; the position after its newline, or nullptr for anything else
// (the general path then decides, with the loader's own code).
inline const char* CsvBodyParser::fastRow(const char* p, const char* end, Slot& slot) const {
    for (std::size_t k = 0; k < width_; ++k) {
        while (p < end && (*p == ' ' || *p == '\t')) {
            ++p;
        }
        if (p == end) {
            return nullptr;
        }
        if (*p == '+') {
            ++p; // the loader takes one leading '+'
            if (p == end || *p == '+' || *p == '-') {
                return nullptr;
            }
        }
        std::byte* out = slot.columns[k].get();
        if (types_[k] == ValueType::Float64) {
            double v = 0.0;
            const auto r = fast_float::from_chars(p, end, v);
            if (r.ec != std::errc() || r.ptr == p || !std::isfinite(v)) {
                return nullptr;
            }
            p = r.ptr;
            std::memcpy(out + slot.rows * 8, &v, 8);
        } else {
            const bool negative = *p == '-';
            if (negative) {
                ++p;
            }
            const char* const digits = p;
            std::uint64_t v = 0;
            while (p < end && static_cast<unsigned char>(*p - '0') < 10) {
                v = v * 10 + static_cast<unsigned>(*p - '0');
                ++p;
            }
            if (p == digits || p - digits > 18 ||
                (p < end && (*p == '.' || *p == 'e' || *p == 'E'))) {
                return nullptr;
            }
            const std::int64_t value =
                negative ? -static_cast<std::int64_t>(v) : static_cast<std::int64_t>(v);
            if (types_[k] == ValueType::Int32) {
                if (value < std::numeric_limits<std::int32_t>::min() ||
                    value > std::numeric_limits<std::int32_t>::max()) {
                    return nullptr;
                }
                const auto i = static_cast<std::int32_t>(value);
                std::memcpy(out + slot.rows * 4, &i, 4);
            } else {
                std::memcpy(out + slot.rows * 8, &value, 8);
            }
        }
        const char* const after = p;
        while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) {
            ++p;
        }
        if (p == end) {
            return nullptr;
        }
        if (k + 1 < width_) {
            if (blankDelimited_) {
                if (p == after || *p == '\n') {
                    return nullptr;
                }
            } else if (*p == delimiter_) {
                ++p;
            } else {
                return nullptr;
            }
        } else if (*p != '\n') {
            return nullptr;
        }
    }
    return p + 1;
}

} // namespace imutester::store
