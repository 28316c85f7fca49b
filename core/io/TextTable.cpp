#include "io/TextTable.h"

#include "io/InputError.h"
#include "io/RowScanner.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>

namespace imutester::io {
namespace {

constexpr std::size_t kChunkBytes = 1 << 22;

// Parses a whole cell as a double; nullopt when it is not a number.
std::optional<double> parseNumber(std::string_view cell) noexcept {
    if (!cell.empty() && cell.front() == '+') {
        cell.remove_prefix(1);
    }
    if (cell.empty()) {
        return std::nullopt;
    }
    double value = 0.0;
    const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
    if (end != cell.data() + cell.size()) {
        return std::nullopt;
    }
    if (ec == std::errc::result_out_of_range) {
        // from_chars leaves the value untouched here; strtod tells overflow (+-HUGE_VAL, not a
        // finite number) from a harmless underflow to zero.
        const std::string copy(cell);
        return std::strtod(copy.c_str(), nullptr);
    }
    if (ec != std::errc()) {
        return std::nullopt;
    }
    return value;
}

std::string unquote(std::string_view s) {
    s = trimBlanks(s);
    if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front()) {
        s = s.substr(1, s.size() - 2);
    }
    return std::string(s);
}

// Incremental parser shared by the file and in-memory entry points.
class TableBuilder {
public:
    TableBuilder(std::string source, const TextTableOptions& options)
        : options_(options) {
        table_.source = std::move(source);
    }

    void line(std::string_view text, bool terminated) {
        ++lineNumber_;
        if (text.size() > kMaxLineBytes) {
            throw InputError(table_.source, lineNumber_, 1, lineTooLong(kMaxLineBytes));
        }
        const std::string_view content = trimBlanks(text);
        if (content.empty()) {
            return;
        }
        if (content.front() == '#') {
            std::string comment(trimBlanks(content.substr(1)));
            if (!started_) {
                table_.header.push_back(std::move(comment));
            } else {
                table_.annotations.push_back({table_.rows, std::move(comment)});
            }
            return;
        }
        if (!started_) {
            begin(text);
            if (!firstLineIsData_) {
                return;
            }
        }
        dataRow(text, terminated);
    }

    TextTable finish() {
        if (!started_) {
            throw InputError(table_.source, 0, 0,
                             "no numeric data (the file is empty or only comments)");
        }
        if (table_.rows == 0) {
            throw InputError(table_.source, lineNumber_, 0,
                             "no numeric data rows after the header");
        }
        return std::move(table_);
    }

private:
    void begin(std::string_view text) {
        started_ = true;
        recording_ =
            std::any_of(table_.header.begin(), table_.header.end(), [](const std::string& h) {
                return std::string_view(h).starts_with("format: imutester-recording");
            });
        table_.delimiter = detectDelimiter(text);
        splitCells(text, table_.delimiter, CellRules::Table, cells_);
        width_ = cells_.size();
        firstLineIsData_ = std::all_of(cells_.begin(), cells_.end(), [](const Cell& c) {
            return parseNumber(c.text).has_value();
        });
        for (std::size_t k = 0; k < width_; ++k) {
            table_.fileColumns.push_back(firstLineIsData_ ? std::to_string(k + 1)
                                                          : unquote(cells_[k].text));
        }
        selectColumns();
    }

    void selectColumns() {
        if (options_.columns.empty() && options_.firstMeasurementOnly) {
            std::size_t k = 0;
            while (k < width_ && isCounterOrClock(table_.fileColumns[k])) {
                ++k;
            }
            selected_.push_back(k < width_ ? k : 0);
        } else if (options_.columns.empty()) {
            for (std::size_t k = 0; k < width_; ++k) {
                selected_.push_back(k);
            }
        }
        for (const std::string& selector : options_.columns) {
            selected_.push_back(resolve(selector));
        }
        for (const std::size_t k : selected_) {
            table_.names.push_back(table_.fileColumns[k]);
        }
        table_.columns.resize(selected_.size());
    }

    std::size_t resolve(const std::string& selector) const {
        const auto named =
            std::find(table_.fileColumns.begin(), table_.fileColumns.end(), selector);
        if (named != table_.fileColumns.end()) {
            return static_cast<std::size_t>(named - table_.fileColumns.begin());
        }
        std::size_t number = 0;
        const auto [end, ec] =
            std::from_chars(selector.data(), selector.data() + selector.size(), number);
        if (ec == std::errc() && end == selector.data() + selector.size()) {
            if (number >= 1 && number <= width_) {
                return number - 1;
            }
            throw InputError(table_.source, 0, 0,
                             "column " + selector + " does not exist (the file has " +
                                 std::to_string(width_) + " columns, numbered from 1)");
        }
        std::string known;
        for (const std::string& name : table_.fileColumns) {
            known += (known.empty() ? "" : ", ") + name;
        }
        throw InputError(table_.source, 0, 0,
                         "no column named '" + selector + "' (columns: " + known + ")");
    }

    void dataRow(std::string_view text, bool terminated) {
        // The recorder writes whole lines only, so a recording's unterminated last row was cut
        // by a truncation even when its cells still parse ("-476" cut to "-47"; issue #8).
        if (!terminated && recording_) {
            truncated(text);
            return;
        }
        splitCells(text, table_.delimiter, CellRules::Table, cells_);
        if (cells_.size() != width_) {
            if (!terminated && cells_.size() < width_) {
                truncated(text);
                return;
            }
            throw InputError(table_.source, lineNumber_, 1, wrongCellCount(width_, cells_.size()));
        }
        values_.resize(selected_.size());
        for (std::size_t s = 0; s < selected_.size(); ++s) {
            const Cell& cell = cells_[selected_[s]];
            const std::optional<double> value = parseNumber(cell.text);
            if (!value) {
                if (!terminated && selected_[s] + 1 == width_) {
                    truncated(text);
                    return;
                }
                throw InputError(table_.source, lineNumber_, cell.column,
                                 notANumber(cell.text, table_.fileColumns[selected_[s]]));
            }
            if (!std::isfinite(*value)) {
                throw InputError(table_.source, lineNumber_, cell.column,
                                 notAFiniteNumber(cell.text, table_.fileColumns[selected_[s]]));
            }
            values_[s] = *value;
        }
        for (std::size_t s = 0; s < selected_.size(); ++s) {
            table_.columns[s].push_back(values_[s]);
        }
        ++table_.rows;
    }

    void truncated(std::string_view) {
        table_.warnings.push_back(truncatedRowWarning(table_.source, lineNumber_));
    }

    const TextTableOptions& options_;
    TextTable table_;
    std::vector<Cell> cells_;
    std::vector<std::size_t> selected_;
    std::vector<double> values_;
    std::size_t width_ = 0;
    std::size_t lineNumber_ = 0;
    bool started_ = false;
    bool firstLineIsData_ = false;
    bool recording_ = false; // written by recording::Recorder (its "# format:" header line)
};

} // namespace

std::string_view trimBlanks(std::string_view s) noexcept {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) {
        s.remove_prefix(1);
    }
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
        s.remove_suffix(1);
    }
    return s;
}

std::size_t TextTable::indexOf(std::string_view selector) const {
    const auto named = std::find(names.begin(), names.end(), selector);
    if (named != names.end()) {
        return static_cast<std::size_t>(named - names.begin());
    }
    std::size_t number = 0;
    const auto [end, ec] =
        std::from_chars(selector.data(), selector.data() + selector.size(), number);
    if (ec == std::errc() && end == selector.data() + selector.size() && number >= 1 &&
        number <= names.size()) {
        return number - 1;
    }
    throw InputError(source, 0, 0, "no column '" + std::string(selector) + "'");
}

std::string TextTable::headerValue(std::string_view key) const {
    for (const std::string& line : header) {
        const std::size_t sep = line.find_first_of(":=");
        if (sep == std::string::npos) {
            continue;
        }
        if (trimBlanks(std::string_view(line).substr(0, sep)) == key) {
            return std::string(trimBlanks(std::string_view(line).substr(sep + 1)));
        }
    }
    return {};
}

TextTable parseTextTable(std::string_view text, const std::string& sourceName,
                         const TextTableOptions& options) {
    TableBuilder builder(sourceName, options);
    while (!text.empty()) {
        const std::size_t end = text.find('\n');
        if (end == std::string_view::npos) {
            builder.line(text, false);
            break;
        }
        builder.line(text.substr(0, end), true);
        text.remove_prefix(end + 1);
    }
    return builder.finish();
}

bool isCounterOrClock(std::string_view name) noexcept {
    return name == "seq" || name == "t_us";
}

TextTable loadTextTable(const std::string& path, const TextTableOptions& options) {
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                         &std::fclose);
    if (!file) {
        throw InputError(path, 0, 0, std::string("cannot open: ") + std::strerror(errno));
    }
    TableBuilder builder(path, options);
    std::vector<char> buffer(kChunkBytes);
    std::string carry;
    while (true) {
        const std::size_t got = std::fread(buffer.data(), 1, buffer.size(), file.get());
        if (got == 0) {
            if (std::ferror(file.get())) {
                throw InputError(path, 0, 0, std::string("read error: ") + std::strerror(errno));
            }
            break;
        }
        std::string_view chunk(buffer.data(), got);
        if (!carry.empty()) {
            const std::size_t end = chunk.find('\n');
            if (end == std::string_view::npos) {
                carry.append(chunk);
                if (carry.size() > kMaxLineBytes + 1) {
                    builder.line(carry, true); // reports the over-long line
                }
                continue;
            }
            carry.append(chunk.substr(0, end));
            builder.line(carry, true);
            carry.clear();
            chunk.remove_prefix(end + 1);
        }
        while (true) {
            const std::size_t end = chunk.find('\n');
            if (end == std::string_view::npos) {
                carry.assign(chunk);
                break;
            }
            builder.line(chunk.substr(0, end), true);
            chunk.remove_prefix(end + 1);
        }
    }
    if (!carry.empty()) {
        builder.line(carry, false);
    }
    return builder.finish();
}

} // namespace imutester::io
