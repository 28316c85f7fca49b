#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

// The row scanner of the delimited-text readers (io::loadTextTable, store::importTable and the
// timestamped-CSV log reader): how a row is cut into cells, the longest line a table may have,
// and the words of their common errors, kept in one place so that the readers cannot drift apart
// (tests/store/tst_table_import.cpp compares the importer's messages with the loader's).
namespace imutester::io {

// The longest line of a table (io::loadTextTable, store::importTable): "line longer than 1 MiB".
inline constexpr std::size_t kMaxLineBytes = std::size_t{1} << 20;

// One cell of a row: its text without the blanks around it, and where it starts.
struct Cell {
    std::string_view text;
    std::size_t column; // 1-based character column of the cell's start
};

// How a row's cells are separated, by reader (each kept as it was when they were written apart).
enum class CellRules {
    // Tables: a ' ' or a tab delimiter stands for runs of blanks, tabs and carriage returns.
    Table,
    // Logs: only ' ' stands for runs, of blanks and tabs; a tab delimiter is one separator.
    Log,
};

// The delimiter of a row: ',', else ';', else a tab, whichever it holds first in that order,
// else ' ' (runs of blanks).
[[nodiscard]] char detectDelimiter(std::string_view line) noexcept;

// Cuts a row into cells (cells is cleared first). Where the delimiter stands for runs of blanks
// (CellRules), the runs separate the cells and none is empty; otherwise each delimiter ends a
// cell, and a cell loses its blanks, tabs and carriage returns at both ends (trimBlanks).
void splitCells(std::string_view line, char delimiter, CellRules rules, std::vector<Cell>& cells);

// The readers' words for a bad row or cell (without the file:line:column that InputError adds).
// "line longer than 1 MiB" (a limit in whole MiB or KiB is named so, else in bytes).
[[nodiscard]] std::string lineTooLong(std::size_t limitBytes);
// "expected 3 cells, found 2".
[[nodiscard]] std::string wrongCellCount(std::size_t expected, std::size_t found);
// "empty cell in column 'b'", "not a number: 'x7' in column 'b'".
[[nodiscard]] std::string notANumber(std::string_view cell, std::string_view column);
// "not a finite number: 'nan' in column 'b'".
[[nodiscard]] std::string notAFiniteNumber(std::string_view cell, std::string_view column);
// The warning for a last row cut short: "f.csv:6: last row is incomplete (file cut short?);
// ignored".
[[nodiscard]] std::string truncatedRowWarning(const std::string& source, std::size_t line);

} // namespace imutester::io
