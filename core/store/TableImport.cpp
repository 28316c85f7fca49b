#include "store/TableImport.h"

#include "store/Folders.h"

#include "store/Derived.h"

#include "io/InputError.h"

#include <fast_float/fast_float.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>

#include <emmintrin.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace imutester::store {
namespace {

// io::TextTable's limits and words, kept equal to core/io/TextTable.cpp (the tests compare).
constexpr std::size_t kMaxLineBytes = 1 << 20;
// A head (comment lines before the first two rows) longer than this goes to io::loadTextTable.
constexpr std::size_t kMaxHeadBytes = std::size_t{64} << 20;
constexpr const char* kImportVersion = "1";

std::string truncatedWarning(const std::string& source, std::size_t line) {
    return source + ":" + std::to_string(line) +
           ": last row is incomplete (file cut short?); ignored";
}

// The file, open for reading; closes on scope exit.
class InputFile {
public:
    explicit InputFile(const std::string& path)
        : path_(path) {
        fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd_ < 0) {
            throw io::InputError(path, 0, 0, std::string("cannot open: ") + std::strerror(errno));
        }
        struct stat st {};
        if (::fstat(fd_, &st) != 0 || S_ISDIR(st.st_mode)) {
            const int error = S_ISDIR(st.st_mode) ? EISDIR : errno;
            ::close(fd_);
            throw io::InputError(path, 0, 0, std::string("read error: ") + std::strerror(error));
        }
        size_ = static_cast<std::uint64_t>(st.st_size);
    }
    ~InputFile() { ::close(fd_); }
    InputFile(const InputFile&) = delete;
    InputFile& operator=(const InputFile&) = delete;
    [[nodiscard]] std::uint64_t size() const noexcept { return size_; }

    // Up to n bytes at offset into to; 0 at the end of the file. A failure is the loader's
    // "read error".
    std::size_t readAt(char* to, std::size_t n, std::uint64_t offset) const {
        while (true) {
            const ssize_t got = ::pread(fd_, to, n, static_cast<off_t>(offset));
            if (got >= 0) {
                return static_cast<std::size_t>(got);
            }
            if (errno != EINTR) {
                throw io::InputError(path_, 0, 0,
                                     std::string("read error: ") + std::strerror(errno));
            }
        }
    }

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
    TextWindow(const InputFile& file, std::uint64_t from, std::uint64_t limit, std::size_t chunk,
               std::unique_ptr<char[]>& buffer, std::size_t& capacity, const std::string& path)
        : file_(file)
        , path_(path)
        , chunk_(std::max<std::size_t>(1, chunk))
        , base_(from)
        , next_(from)
        , limit_(limit) {
        // Room for a window and a line of the loader's longest: the general path reads a line
        // of up to kMaxLineBytes + 1 bytes into one piece of memory.
        const std::size_t needed = chunk_ + kMaxLineBytes + 2;
        if (capacity < needed) {
            // Not value-initialised: only the bytes read are ever touched.
            buffer.reset(new char[needed]);
            capacity = needed;
        }
        data_ = buffer.get();
        capacity_ = capacity;
    }

    [[nodiscard]] const char* begin() const noexcept { return data_; }
    [[nodiscard]] const char* end() const noexcept { return data_ + size_; }
    // Everything up to the limit has been read.
    [[nodiscard]] bool complete() const noexcept { return next_ == limit_; }
    [[nodiscard]] std::uint64_t offsetOf(const char* p) const noexcept {
        return base_ + static_cast<std::uint64_t>(p - data_);
    }

    // Keeps the bytes from p on and reads on until `want` bytes follow p, or to the limit;
    // returns p's new address (the kept bytes move to the buffer's start).
    const char* fill(const char* p, std::size_t want) {
        const auto kept = static_cast<std::size_t>(end() - p);
        if (kept >= want || complete()) {
            return p;
        }
        want = std::min(want, capacity_);
        std::memmove(data_, p, kept);
        base_ = offsetOf(p);
        size_ = kept;
        while (size_ < want && next_ < limit_) {
            const std::size_t ask =
                static_cast<std::size_t>(std::min<std::uint64_t>(want - size_, limit_ - next_));
            const std::size_t got = file_.readAt(data_ + size_, ask, next_);
            if (got == 0) {
                throw io::InputError(path_, 0, 0, "read error: the file got shorter while read");
            }
            size_ += got;
            next_ += got;
        }
        return data_;
    }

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

// Thrown inside the import when a recording's integer column meets a value that is not an
// integer of its width: the import starts again with every column float64.
struct NeedsFloat {};

// The start of the file up to the end of its second content line (a line that is neither
// blank nor a comment), parsed with io::parseTextTable: it fixes the header, the delimiter and
// the columns exactly as the loader does, and gives the slow path its context.
struct Head {
    std::uint64_t end = 0;  // byte offset where the body starts
    std::size_t lines = 0;  // lines in the head
    io::TextTable table;    // the head's rows are table.columns
    bool recording = false; // a "# format: imutester-recording" header
    // The text that puts io::parseTextTable in the state the body is read in: the recording
    // marker, the first content line, and with a header row the first data row.
    std::string context;
    std::size_t contextLines = 0;
    bool tooLong = false; // kMaxHeadBytes reached: the caller falls back to loadTextTable
};

Head readHead(const InputFile& file, const std::string& path) {
    Head head;
    std::string text;
    std::vector<std::pair<std::size_t, std::size_t>> contentLines; // offset, length in text
    std::size_t scanned = 0; // bytes of text already split into lines
    std::uint64_t offset = 0;
    bool eof = false;
    char block[1 << 16];
    while (contentLines.size() < 2) {
        const std::size_t nl = text.find('\n', scanned);
        if (nl == std::string::npos) {
            if (eof) {
                if (scanned < text.size()) {
                    // The last line, unterminated.
                    ++head.lines;
                    if (!io::trimBlanks(std::string_view(text).substr(scanned)).empty() &&
                        io::trimBlanks(std::string_view(text).substr(scanned)).front() != '#') {
                        contentLines.emplace_back(scanned, text.size() - scanned);
                    }
                    scanned = text.size();
                }
                break;
            }
            if (text.size() > kMaxHeadBytes) {
                head.tooLong = true;
                return head;
            }
            const std::size_t got = file.readAt(block, sizeof block, offset);
            if (got == 0) {
                eof = true;
                continue;
            }
            text.append(block, got);
            offset += got;
            continue;
        }
        ++head.lines;
        const std::string_view line =
            io::trimBlanks(std::string_view(text).substr(scanned, nl - scanned));
        if (!line.empty() && line.front() != '#') {
            contentLines.emplace_back(scanned, nl - scanned);
        }
        scanned = nl + 1;
    }
    text.resize(scanned);
    head.end = scanned;
    // Same messages as the loader for everything in the head (a bad first row, no data, ...).
    head.table = io::parseTextTable(text, path);
    head.recording =
        std::any_of(head.table.header.begin(), head.table.header.end(), [](const std::string& h) {
            return std::string_view(h).starts_with("format: imutester-recording");
        });
    if (head.end < file.size()) {
        // A body follows, so both content lines exist and are terminated.
        const std::string first = text.substr(contentLines[0].first, contentLines[0].second);
        bool firstIsData = true;
        try {
            firstIsData = io::parseTextTable(first + "\n", path).rows == 1;
        } catch (const io::InputError&) {
            firstIsData = false; // a header row alone: "no numeric data rows after the header"
        }
        if (head.recording) {
            head.context = "# format: imutester-recording\n";
            head.contextLines = 1;
        }
        head.context += first + "\n";
        ++head.contextLines;
        if (!firstIsData) {
            head.context += text.substr(contentLines[1].first, contentLines[1].second) + "\n";
            ++head.contextLines;
        }
    }
    return head;
}

// One piece of the body being parsed, or parsed and waiting to be written.
struct Slot {
    std::size_t piece = static_cast<std::size_t>(-1);
    bool done = false;
    std::size_t rows = 0;
    std::size_t capacity = 0;
    std::size_t lines = 0;
    std::uint64_t bytes = 0; // nominal bytes of the piece, for progress
    std::vector<std::unique_ptr<std::byte[]>> columns;
    std::vector<io::TableAnnotation> annotations; // rows counted within the piece
    std::optional<std::size_t> droppedLine;       // local line of a truncated last row
    std::optional<io::InputError> error;          // the piece's first bad line
    std::size_t errorLine = 0;                    // its local line (0: keep error's own)
    bool needsFloat = false;
    std::exception_ptr failure;   // anything else (out of memory, a read error)
    std::unique_ptr<char[]> text; // the piece's text, a window at a time (TextWindow)
    std::size_t textCapacity = 0;
};

class BodyParser {
public:
    BodyParser(const std::string& path, const InputFile& file, const Head& head,
               std::vector<ValueType> types, std::size_t pieceBytes, std::size_t readBytes)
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

    [[nodiscard]] std::size_t pieces() const noexcept {
        const std::uint64_t body = file_.size() - head_.end;
        return static_cast<std::size_t>((body + pieceBytes_ - 1) / pieceBytes_);
    }

    // Hazard: slot.piece and slot.done belong to the pipeline (under its mutex), not to this.
    void parse(std::size_t piece, Slot& slot) const {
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

private:
    void reserve(Slot& slot, std::size_t rows) const {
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

    void parseLines(std::size_t piece, Slot& slot) const {
        const std::uint64_t size = file_.size();
        const std::uint64_t begin = head_.end + static_cast<std::uint64_t>(piece) * pieceBytes_;
        const std::uint64_t end = std::min<std::uint64_t>(size, begin + pieceBytes_);
        slot.bytes = end - begin;
        // Lines that start before `end` are ours; the last may run on for a line's length.
        const std::uint64_t limit = std::min<std::uint64_t>(size, end + kMaxLineBytes + 2);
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
                if (next != nullptr && static_cast<std::size_t>(next - p - 1) <= kMaxLineBytes) {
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
                if (nl != nullptr || text.complete() || held >= kMaxLineBytes + 2) {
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
                line = std::string_view(p, kMaxLineBytes + 1);
                terminated = true;
            }
            if (!generalLine(line, terminated, slot)) {
                return;
            }
            p = nl != nullptr ? nl + 1 : text.end();
        }
    }

    // One line that the fast path did not take; false when the piece stops at it (an error).
    bool generalLine(std::string_view line, bool terminated, Slot& slot) const {
        if (line.size() <= kMaxLineBytes) {
            const std::string_view content = io::trimBlanks(line);
            if (content.empty()) {
                return true;
            }
            if (content.front() == '#') {
                slot.annotations.push_back(
                    {slot.rows, std::string(io::trimBlanks(content.substr(1)))});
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

    void store(Slot& slot, std::size_t k, double v) const {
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

    static constexpr std::size_t kMaxIntegerWidth = 64;

    // A parsed row of integers into the slot's next row; false (nothing stored) when a value
    // does not fit its int32 column.
    bool storeIntegers(const std::int64_t* values, Slot& slot) const {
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

    static constexpr std::uint64_t kPowersOf10[9] = {1,      10,      100,      1000,     10000,
                                                     100000, 1000000, 10000000, 100000000};

    // The value of the first n (1..8) characters of word, all digits.
    static std::uint64_t digitsValue(std::uint64_t word, std::size_t n) noexcept {
        std::uint64_t t = (word ^ 0x3030303030303030ULL) << (8 * (8 - n)); // leading zeros
        t = (t * 10) + (t >> 8);
        t = (((t & 0x000000ff000000ffULL) * 0x000f424000000064ULL) +
             (((t >> 16) & 0x000000ff000000ffULL) * 0x0000271000000001ULL)) >>
            32;
        return t;
    }

    // The recordings' fast path: a terminated row of integers ("-12,345") separated by the
    // delimiter, nothing else; the same contract as fastRow. Cells are read without a bound
    // check per character while the mapping has 64 bytes left (a cell is cut at 18 digits),
    // and stored once the whole row has parsed.
    const char* integerRow(const char* p, const char* end, Slot& slot) const {
        std::int64_t values[kMaxIntegerWidth];
        // The row's delimiters and newline found at once (SSE2, 64 bytes), and every byte up to
        // the newline checked to be a digit, a minus or a separator: each cell's bounds are then
        // known without reading the cell before it, and the cells parse side by side (a
        // digit-by-digit walk made every cell wait for the one before). Longer rows, and the
        // last 128 bytes of a mapping, take the one-cell-at-a-time path.
        if (end - p < 128 || width_ > 32) {
            return integerRowScalar(p, end, slot);
        }
        const RowMasks masks = rowMasks(p);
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

    // Bit i of each mask describes p[i], for the 64 bytes from p: the delimiter or a newline,
    // the newline, a minus, anything that is none of these nor a digit.
    struct RowMasks {
        std::uint64_t separators = 0;
        std::uint64_t newline = 0;
        std::uint64_t minus = 0;
        std::uint64_t other = 0;
    };
    [[nodiscard]] RowMasks rowMasks(const char* p) const noexcept {
        const __m128i delimiter = _mm_set1_epi8(delimiter_);
        const __m128i newline = _mm_set1_epi8('\n');
        const __m128i minus = _mm_set1_epi8('-');
        const __m128i zero = _mm_set1_epi8('0');
        const __m128i nine = _mm_set1_epi8('9');
        RowMasks m;
        for (int i = 0; i < 4; ++i) {
            const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * i));
            const __m128i isNewline = _mm_cmpeq_epi8(b, newline);
            const __m128i isSeparator = _mm_or_si128(_mm_cmpeq_epi8(b, delimiter), isNewline);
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

    const char* integerRowScalar(const char* p, const char* end, Slot& slot) const {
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
    const char* fastRow(const char* p, const char* end, Slot& slot) const {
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

    const std::string& path_;
    const InputFile& file_;
    const Head& head_;
    std::vector<ValueType> types_;
    std::size_t width_;
    std::size_t pieceBytes_;
    std::size_t readBytes_;
    char delimiter_;
    bool blankDelimited_;
    bool integerRows_; // a recording: integerRow instead of fastRow
};

// Runs the body's pieces on worker threads and hands them to the writer in order.
class Pipeline {
public:
    Pipeline(const BodyParser& parser, unsigned threads)
        : parser_(parser)
        , pieces_(parser.pieces())
        , slots_(std::max<std::size_t>(2, std::size_t{threads} * 2)) {
        const unsigned workers = static_cast<unsigned>(
            std::min<std::size_t>(threads, std::max<std::size_t>(1, pieces_)));
        // One thread: the caller parses each piece itself when it takes it (no hand-over).
        for (unsigned w = 0; threads > 1 && pieces_ > 0 && w < workers; ++w) {
            workers_.emplace_back([this] { work(); });
        }
    }
    ~Pipeline() {
        {
            const std::lock_guard<std::mutex> lock(mutex_);
            stop_ = true;
        }
        changed_.notify_all();
        for (std::thread& t : workers_) {
            t.join();
        }
    }
    Pipeline(const Pipeline&) = delete;
    Pipeline& operator=(const Pipeline&) = delete;

    [[nodiscard]] std::size_t pieces() const noexcept { return pieces_; }

    // The parsed piece (pieces are taken in order); wakes every 50 ms to call poll.
    template <class Poll> Slot& take(std::size_t piece, Poll&& poll) {
        Slot& slot = slots_[piece % slots_.size()];
        if (workers_.empty()) {
            poll();
            parser_.parse(piece, slot);
            slot.piece = piece;
            return slot;
        }
        std::unique_lock<std::mutex> lock(mutex_);
        while (!(slot.done && slot.piece == piece)) {
            changed_.wait_for(lock, std::chrono::milliseconds(50));
            lock.unlock();
            poll();
            lock.lock();
        }
        return slot;
    }

    // The piece is written: its slot may take the next one.
    void release(Slot& slot) {
        {
            const std::lock_guard<std::mutex> lock(mutex_);
            slot.done = false;
            ++merged_;
        }
        changed_.notify_all();
    }

private:
    void work() {
        while (true) {
            std::size_t piece = 0;
            {
                std::unique_lock<std::mutex> lock(mutex_);
                // Bounded: at most slots_.size() pieces parsed ahead of the writer.
                changed_.wait(lock, [&] {
                    return stop_ || next_ >= pieces_ || next_ < merged_ + slots_.size();
                });
                if (stop_ || next_ >= pieces_) {
                    return;
                }
                piece = next_++;
            }
            Slot& slot = slots_[piece % slots_.size()];
            parser_.parse(piece, slot);
            {
                const std::lock_guard<std::mutex> lock(mutex_);
                slot.piece = piece;
                slot.done = true;
            }
            changed_.notify_all();
        }
    }

    const BodyParser& parser_;
    std::size_t pieces_;
    std::vector<Slot> slots_;
    std::vector<std::thread> workers_;
    std::mutex mutex_;
    std::condition_variable changed_;
    std::size_t next_ = 0;
    std::size_t merged_ = 0;
    bool stop_ = false;
};

struct Built {
    std::shared_ptr<const SampleStore> store;
    io::TextTable table;
};

std::vector<ColumnSpec> columnSpecs(const io::TextTable& table, bool typed) {
    std::vector<ColumnSpec> specs;
    for (const std::string& name : table.fileColumns) {
        ValueType type = ValueType::Float64;
        if (typed) {
            type = io::isCounterOrClock(name) ? ValueType::Int64 : ValueType::Int32;
        }
        specs.push_back({name, type});
    }
    return specs;
}

// Writes the head's rows (already parsed by io::parseTextTable) as the store's first block.
void writeHeadRows(StoreWriter& writer, const io::TextTable& table,
                   const std::vector<ColumnSpec>& specs) {
    std::vector<std::vector<std::byte>> blocks(specs.size());
    std::vector<std::span<const std::byte>> spans;
    for (std::size_t k = 0; k < specs.size(); ++k) {
        for (const double v : table.columns[k]) {
            std::byte bytes[8];
            if (specs[k].type == ValueType::Float64) {
                std::memcpy(bytes, &v, 8);
            } else {
                const bool narrow = specs[k].type == ValueType::Int32;
                const double bound = narrow ? 2147483647.0 : 9007199254740992.0;
                if (!(v == std::floor(v) && std::fabs(v) <= bound)) {
                    throw NeedsFloat{};
                }
                if (narrow) {
                    const auto i = static_cast<std::int32_t>(v);
                    std::memcpy(bytes, &i, 4);
                } else {
                    const auto i = static_cast<std::int64_t>(v);
                    std::memcpy(bytes, &i, 8);
                }
            }
            blocks[k].insert(blocks[k].end(), bytes, bytes + widthOf(specs[k].type));
        }
        spans.emplace_back(blocks[k]);
    }
    writer.appendBlock(table.rows, spans);
}

StoreSource withAttributes(const StoreSource& source, const io::TextTable& table) {
    StoreSource finished = source;
    const auto attributes = tableAttributes(table);
    finished.attributes.insert(finished.attributes.end(), attributes.begin(), attributes.end());
    return finished;
}

// A file whose head is too long for the fast path: io::loadTextTable, then the store.
Built buildSlowly(const std::string& path, const std::string& folder, const StoreSource& source) {
    io::TextTable table = io::loadTextTable(path);
    const std::vector<ColumnSpec> specs = columnSpecs(table, false);
    StoreWriter writer(folder, specs);
    writeHeadRows(writer, table, specs);
    table.columns.clear();
    writer.setSyncOnFinish(false);
    writer.finish(withAttributes(source, table));
    return {writer.store(), std::move(table)};
}

class Importer {
public:
    Importer(const std::string& path, const ImportOptions& options, const ImportProgress& progress)
        : path_(path)
        , options_(options)
        , progress_(progress)
        , threads_(options.threads > 0 ? options.threads
                                       : std::max(1u, std::thread::hardware_concurrency())) {}

    // Parses into a new store in folder, finished with source.
    Built build(const InputFile& file, const std::string& folder, const StoreSource& source) {
        const Head head = readHead(file, path_);
        if (head.tooLong) {
            return buildSlowly(path_, folder, source);
        }
        if (head.recording) {
            try {
                return buildFast(file, head, folder, source, true);
            } catch (const NeedsFloat&) {
                // A recording with a value that is not a count: every column as float64.
            }
        }
        return buildFast(file, head, folder, source, false);
    }

private:
    void checkCancel() const {
        if (progress_.cancel != nullptr && progress_.cancel->load()) {
            throw ImportCancelled(path_);
        }
    }

    void report(double fraction, bool force = false) {
        if (!progress_.progress) {
            return;
        }
        const auto now = std::chrono::steady_clock::now();
        if (force || now - lastReport_ >= std::chrono::milliseconds(50)) {
            lastReport_ = now;
            progress_.progress(std::clamp(fraction, 0.0, 1.0));
        }
    }

    Built buildFast(const InputFile& file, const Head& head, const std::string& folder,
                    const StoreSource& source, bool typed) {
        io::TextTable table = head.table;
        const std::vector<ColumnSpec> specs = columnSpecs(table, typed);
        auto writer = std::make_unique<StoreWriter>(folder, specs);
        writeHeadRows(*writer, table, specs);
        table.columns.clear();
        std::vector<ValueType> types;
        for (const ColumnSpec& c : specs) {
            types.push_back(c.type);
        }
        const BodyParser parser(path_, file, head, types, options_.pieceBytes, options_.readBytes);
        std::size_t line = head.lines + 1; // the number of the next piece's first line
        std::uint64_t done = head.end;
        const double total = static_cast<double>(std::max<std::uint64_t>(1, file.size()));
        report(static_cast<double>(done) / total, true);
        {
            Pipeline pipeline(parser, threads_);
            std::vector<std::span<const std::byte>> blocks(specs.size());
            for (std::size_t piece = 0; piece < pipeline.pieces(); ++piece) {
                checkCancel();
                Slot& slot = pipeline.take(piece, [&] {
                    checkCancel();
                    report(static_cast<double>(done) / total);
                });
                if (slot.failure) {
                    std::rethrow_exception(slot.failure);
                }
                if (slot.needsFloat) {
                    throw NeedsFloat{};
                }
                for (const io::TableAnnotation& a : slot.annotations) {
                    table.annotations.push_back({table.rows + a.row, a.text});
                }
                for (std::size_t k = 0; k < specs.size(); ++k) {
                    blocks[k] = std::span<const std::byte>(slot.columns[k].get(),
                                                           slot.rows * widthOf(specs[k].type));
                }
                writer->appendBlock(slot.rows, blocks);
                table.rows += slot.rows;
                if (slot.error) {
                    const io::InputError& e = *slot.error;
                    if (slot.errorLine == 0) {
                        throw e;
                    }
                    throw io::InputError(e.source(), line + slot.errorLine - 1, e.column(),
                                         e.reason());
                }
                if (slot.droppedLine) {
                    table.warnings.push_back(truncatedWarning(path_, line + *slot.droppedLine - 1));
                }
                line += slot.lines;
                done += slot.bytes;
                pipeline.release(slot);
                report(static_cast<double>(done) / total);
            }
        }
        checkCancel();
        // A cache: a crash before its pages reach the disk leaves files that do not match
        // the meta file's row count, and the store is rebuilt.
        writer->setSyncOnFinish(false);
        writer->finish(withAttributes(source, table));
        std::shared_ptr<const SampleStore> store = writer->store();
        report(1.0, true);
        return {std::move(store), std::move(table)};
    }

    const std::string& path_;
    const ImportOptions& options_;
    const ImportProgress& progress_;
    unsigned threads_;
    std::chrono::steady_clock::time_point lastReport_{};
};

} // namespace

std::size_t trimCache(const std::string& cacheRoot, const std::string& keep,
                      std::uint64_t limitBytes) {
    namespace fs = std::filesystem;
    struct Entry {
        fs::path folder;
        fs::file_time_type used;
        std::uint64_t bytes = 0;
    };
    std::vector<Entry> entries;
    std::uint64_t total = 0;
    std::error_code ec;
    const fs::path kept = fs::weakly_canonical(keep, ec);
    for (fs::directory_iterator it(cacheRoot, ec), end; !ec && it != end; it.increment(ec)) {
        // Complete entries only: 16 hex digits with a store.meta (never another process's
        // ".part-" folder being written).
        const std::string name = it->path().filename().string();
        std::error_code e;
        if (name.size() != 16 || !it->is_directory(e) ||
            !fs::exists(it->path() / "store.meta", e)) {
            continue;
        }
        Entry entry{it->path(), fs::last_write_time(it->path(), e), 0};
        for (fs::recursive_directory_iterator f(it->path(), e), fend; !e && f != fend;
             f.increment(e)) {
            std::error_code s;
            if (f->is_regular_file(s)) {
                entry.bytes += f->file_size(s);
            }
        }
        total += entry.bytes;
        if (fs::weakly_canonical(entry.folder, e) != kept) {
            entries.push_back(std::move(entry));
        }
    }
    std::sort(entries.begin(), entries.end(),
              [](const Entry& a, const Entry& b) { return a.used < b.used; });
    std::size_t removed = 0;
    for (const Entry& entry : entries) {
        if (total <= limitBytes) {
            break;
        }
        std::error_code e;
        if (fs::remove_all(entry.folder, e) != static_cast<std::uintmax_t>(-1) && !e) {
            total -= std::min(total, entry.bytes);
            ++removed;
        }
    }
    return removed;
}

std::string defaultCacheFolder() {
    const char* xdg = std::getenv("XDG_CACHE_HOME");
    std::string base;
    if (xdg != nullptr && xdg[0] == '/') {
        base = xdg;
    } else if (const char* home = std::getenv("HOME"); home != nullptr && home[0] != '\0') {
        base = std::string(home) + "/.cache";
    } else {
        base = std::filesystem::temp_directory_path().string();
    }
    return base + "/imutester/stores";
}

std::vector<std::pair<std::string, std::string>> tableAttributes(const io::TextTable& table) {
    std::vector<std::pair<std::string, std::string>> a;
    a.emplace_back("import", kImportVersion);
    a.emplace_back("delimiter", std::to_string(static_cast<int>(table.delimiter)));
    for (const std::string& name : table.fileColumns) {
        a.emplace_back("file_column", name);
    }
    for (const std::string& line : table.header) {
        a.emplace_back("header", line);
    }
    for (const io::TableAnnotation& note : table.annotations) {
        a.emplace_back("annotation", std::to_string(note.row) + " " + note.text);
    }
    for (const std::string& w : table.warnings) {
        // Kept without the file's name, which the next reader may spell differently.
        if (!table.source.empty() && std::string_view(w).starts_with(table.source + ":")) {
            a.emplace_back("warning_after_source", w.substr(table.source.size()));
        } else {
            a.emplace_back("warning", w);
        }
    }
    return a;
}

std::optional<io::TextTable> tableFromStore(const SampleStore& store, const std::string& path) {
    io::TextTable t;
    t.source = path;
    bool ours = false;
    for (const auto& [key, value] : store.source().attributes) {
        if (key == "import") {
            ours = value == kImportVersion;
        } else if (key == "delimiter") {
            t.delimiter = static_cast<char>(std::atoi(value.c_str()));
        } else if (key == "file_column") {
            t.fileColumns.push_back(value);
        } else if (key == "header") {
            t.header.push_back(value);
        } else if (key == "annotation") {
            const auto space = value.find(' ');
            std::size_t row = 0;
            const auto [end, ec] =
                std::from_chars(value.data(), value.data() + std::min(space, value.size()), row);
            if (ec != std::errc() || space == std::string::npos) {
                return std::nullopt;
            }
            t.annotations.push_back({row, value.substr(space + 1)});
        } else if (key == "warning_after_source") {
            t.warnings.push_back(path + value);
        } else if (key == "warning") {
            t.warnings.push_back(value);
        }
    }
    if (!ours || t.fileColumns.empty() || t.fileColumns.size() > store.columns().size()) {
        return std::nullopt;
    }
    for (std::size_t k = 0; k < t.fileColumns.size(); ++k) {
        if (store.columns()[k].name != t.fileColumns[k]) {
            return std::nullopt;
        }
    }
    t.names = t.fileColumns;
    t.rows = store.rows();
    return t;
}

std::size_t resolveColumn(const io::TextTable& table, const std::string& selector) {
    const auto named = std::find(table.fileColumns.begin(), table.fileColumns.end(), selector);
    if (named != table.fileColumns.end()) {
        return static_cast<std::size_t>(named - table.fileColumns.begin());
    }
    const std::size_t width = table.fileColumns.size();
    std::size_t number = 0;
    const auto [end, ec] =
        std::from_chars(selector.data(), selector.data() + selector.size(), number);
    if (ec == std::errc() && end == selector.data() + selector.size()) {
        if (number >= 1 && number <= width) {
            return number - 1;
        }
        throw io::InputError(table.source, 0, 0,
                             "column " + selector + " does not exist (the file has " +
                                 std::to_string(width) + " columns, numbered from 1)");
    }
    std::string known;
    for (const std::string& name : table.fileColumns) {
        known += (known.empty() ? "" : ", ") + name;
    }
    throw io::InputError(table.source, 0, 0,
                         "no column named '" + selector + "' (columns: " + known + ")");
}

StoreSource canonicalSource(const std::string& path) {
    StoreSource now = describeSource(path);
    // One cache whatever the path's spelling ("./a.csv", a link to it).
    std::error_code canonical;
    if (const auto c = std::filesystem::weakly_canonical(now.path, canonical); !canonical) {
        now.path = c.string();
    }
    return now;
}

std::optional<ImportedTable> openCachedTable(const std::string& folder, const StoreSource& now,
                                             const std::string& path, bool checkPath) {
    std::error_code ec;
    if (!std::filesystem::exists(folder + "/store.meta", ec)) {
        return std::nullopt;
    }
    try {
        std::shared_ptr<SampleStore> store = SampleStore::open(folder);
        if (!storeMatches(*store, now) || (checkPath && store->source().path != now.path)) {
            return std::nullopt;
        }
        std::optional<io::TextTable> table = tableFromStore(*store, path);
        if (!table) {
            return std::nullopt;
        }
        return ImportedTable{std::move(store), std::move(*table), true};
    } catch (const StoreError&) {
        return std::nullopt; // damaged or unreadable: rebuilt
    } catch (const std::exception&) {
        return std::nullopt; // a meta file whose numbers do not parse
    }
}

std::optional<ImportedTable> openCacheEntry(const std::string& cached, const StoreSource& now,
                                            const std::string& path) {
    std::optional<ImportedTable> hit = openCachedTable(cached, now, path, true);
    if (hit) {
        // Used now: the last entry the bounded cache would remove.
        std::error_code ec;
        std::filesystem::last_write_time(cached, std::filesystem::file_time_type::clock::now(), ec);
    }
    return hit;
}

std::string buildFolder(const ImportOptions& options, const std::string& cached,
                        const std::string& tempPrefix) {
    return options.useCache
               ? cached + ".part-" + uniqueSuffix()
               : (std::filesystem::temp_directory_path() / (tempPrefix + uniqueSuffix())).string();
}

std::shared_ptr<SampleStore> keepInCache(FolderGuard& guard, const std::string& folder,
                                         const std::string& cached, const std::string& cacheRoot,
                                         const ImportOptions& options) {
    std::error_code ec;
    std::filesystem::remove_all(cached, ec);
    std::filesystem::rename(folder, cached, ec);
    if (ec) {
        throw StoreError(StoreError::Kind::Io,
                         cached + ": cannot keep the imported store: " + ec.message());
    }
    guard.release();
    std::shared_ptr<SampleStore> store = SampleStore::open(cached);
    if (options.cacheLimitBytes > 0) {
        (void)trimCache(cacheRoot, cached, options.cacheLimitBytes);
    }
    return store;
}

ImportedTable importTable(const std::string& path, const ImportOptions& options,
                          const ImportProgress& progress) {
    const InputFile file(path);
    const StoreSource now = canonicalSource(path);
    const std::string cacheRoot =
        options.cacheFolder.empty() ? defaultCacheFolder() : options.cacheFolder;
    const std::string cached = cacheRoot + "/" + hashName(now.path);
    if (options.useCache) {
        if (auto beside = openCachedTable(storeFolderBeside(path), now, path, false)) {
            return std::move(*beside);
        }
        if (auto hit = openCacheEntry(cached, now, path)) {
            return std::move(*hit);
        }
    }
    const std::string folder = buildFolder(options, cached, "imutester-import-");
    FolderGuard guard(folder);
    Importer importer(path, options, progress);
    Built built = importer.build(file, folder, now);
    if (!options.useCache) {
        // The store keeps its files open; their names go now, so nothing stays on disk.
        return {std::move(built.store), std::move(built.table), false};
    }
    built.store.reset();
    return {keepInCache(guard, folder, cached, cacheRoot, options), std::move(built.table), false};
}

} // namespace imutester::store
