#pragma once

#include "io/InputError.h"
#include "io/TextTable.h"
#include "store/SampleStore.h"

#include <cstddef>
#include <cstdint>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace imutester::store {

class InputFile;

// Thrown inside the import when a recording's integer column meets a value that is not an
// integer of its width: the import starts again with every column float64.
struct NeedsFloat {};

// The start of the file up to the end of its second content line (a line that is neither
// blank nor a comment), parsed with io::parseTextTable (TableImport.cpp's readHead): it fixes
// the header, the delimiter and the columns exactly as the loader does, and gives the body
// parser's general path its context.
struct Head {
    std::uint64_t end = 0;  // byte offset where the body starts
    std::size_t lines = 0;  // lines in the head
    io::TextTable table;    // the head's rows are table.columns
    bool recording = false; // a "# format: imutester-recording" header
    // The text that puts io::parseTextTable in the state the body is read in: the recording
    // marker, the first content line, and with a header row the first data row.
    std::string context;
    std::size_t contextLines = 0;
    bool tooLong = false; // the head is too long: the caller falls back to loadTextTable
};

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

// Parses the body of a delimited file (everything after the head) piece by piece into columns
// of the store's types, with io::loadTextTable's rules: a fast path for plain rows (SSE2 masks
// for a recording's integer rows), and io::parseTextTable itself, after the head's context,
// for every other line (comments, blanks, errors, a truncated last row). Pieces are
// independent: any thread may parse any piece.
class CsvBodyParser {
public:
    CsvBodyParser(const std::string& path, const InputFile& file, const Head& head,
                  std::vector<ValueType> types, std::size_t pieceBytes, std::size_t readBytes);

    [[nodiscard]] std::size_t pieces() const noexcept;

    // Parses the piece into slot; its errors are kept in slot, never thrown.
    // Hazard: slot.piece and slot.done belong to the pipeline (under its mutex), not to this.
    void parse(std::size_t piece, Slot& slot) const;

private:
    void reserve(Slot& slot, std::size_t rows) const;
    void parseLines(std::size_t piece, Slot& slot) const;
    bool generalLine(std::string_view line, bool terminated, Slot& slot) const;
    void store(Slot& slot, std::size_t k, double v) const;
    bool storeIntegers(const std::int64_t* values, Slot& slot) const;
    const char* integerRow(const char* p, const char* end, Slot& slot) const;
    const char* integerRowScalar(const char* p, const char* end, Slot& slot) const;
    const char* fastRow(const char* p, const char* end, Slot& slot) const;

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

} // namespace imutester::store
