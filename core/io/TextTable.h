#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace imutester::io {

// Which columns to keep while loading; a selector is a column name from the header row or a
// 1-based column number. Empty: every column.
struct TextTableOptions {
    std::vector<std::string> columns; // names or 1-based numbers; empty: every column
    // With no columns given, load only the first measurement: the first column that is not the
    // device's counter or clock ("seq", "t_us", as IMUTester recordings and simulations name
    // them), or the first column when there is no other.
    bool firstMeasurementOnly = false;
};

// s without its leading and trailing blanks, tabs and carriage returns (the readers' cells).
[[nodiscard]] std::string_view trimBlanks(std::string_view s) noexcept;

// Whether a column name is the device's sample counter or clock rather than a measurement.
[[nodiscard]] bool isCounterOrClock(std::string_view name) noexcept;

// A comment line met after the data began (a recording marks gaps this way), with the number of
// data rows read before it.
struct TableAnnotation {
    std::size_t row = 0;
    std::string text;
};

// Numeric columns read from a delimited text file.
struct TextTable {
    std::string source;                       // file name used in messages
    std::vector<std::string> fileColumns;     // every column of the file, by name
    std::vector<std::string> names;           // the loaded columns, in the order selected
    std::vector<std::vector<double>> columns; // columns[k] holds the values of names[k]
    std::vector<std::string> header;          // '#' lines before the data, without the '#'
    std::vector<TableAnnotation> annotations; // '#' lines between data rows
    std::vector<std::string> warnings;        // recoverable problems, one line each
    std::size_t rows = 0;
    char delimiter = ','; // ' ' stands for runs of blanks

    // Index into names/columns of a selector (name or 1-based number among the loaded columns).
    [[nodiscard]] std::size_t indexOf(std::string_view selector) const;
    // The value of "key" in a "# key: value" or "# key = value" header line, or empty.
    [[nodiscard]] std::string headerValue(std::string_view key) const;
};

// Reads FILE: numbers separated by commas, semicolons, tabs or blanks; '#' comment lines; an
// optional header row naming the columns. Throws InputError naming file, line and column for a
// missing file, a non-numeric or non-finite cell, a row with the wrong number of cells, or no
// data. A last row cut short by a truncated file is dropped with a warning instead; in a
// recording (a "# format: imutester-recording" header) every unterminated last row is, since the
// recorder writes whole lines only and a cut number may still parse.
[[nodiscard]] TextTable loadTextTable(const std::string& path,
                                      const TextTableOptions& options = {});

// The same on text already in memory; sourceName is used in messages.
[[nodiscard]] TextTable parseTextTable(std::string_view text, const std::string& sourceName,
                                       const TextTableOptions& options = {});

} // namespace imutester::io
