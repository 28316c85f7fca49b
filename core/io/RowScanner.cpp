#include "io/RowScanner.h"

#include "io/TextTable.h"

namespace imutester::io {
namespace {

// A cell quoted in a message: at most 40 characters, anything but printable ASCII as '?'.
std::string printable(std::string_view cell) {
    std::string out;
    for (const char c : cell.substr(0, 40)) {
        out += (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) ? '?'
                                                                                              : c;
    }
    if (cell.size() > 40) {
        out += "...";
    }
    return out;
}

} // namespace

char detectDelimiter(std::string_view line) noexcept {
    for (const char d : {',', ';', '\t'}) {
        if (line.find(d) != std::string_view::npos) {
            return d;
        }
    }
    return ' ';
}

void splitCells(std::string_view line, char delimiter, CellRules rules, std::vector<Cell>& cells) {
    cells.clear();
    const bool table = rules == CellRules::Table;
    if (delimiter == ' ' || (table && delimiter == '\t')) {
        const auto blank = [table](char c) {
            return c == ' ' || c == '\t' || (table && c == '\r');
        };
        std::size_t i = 0;
        while (i < line.size()) {
            while (i < line.size() && blank(line[i])) {
                ++i;
            }
            if (i >= line.size()) {
                break;
            }
            const std::size_t start = i;
            while (i < line.size() && !blank(line[i])) {
                ++i;
            }
            cells.push_back({line.substr(start, i - start), start + 1});
        }
        return;
    }
    std::size_t start = 0;
    while (true) {
        const std::size_t end = line.find(delimiter, start);
        const std::string_view raw = line.substr(
            start, end == std::string_view::npos ? std::string_view::npos : end - start);
        std::size_t lead = 0;
        while (lead < raw.size() && (raw[lead] == ' ' || raw[lead] == '\t')) {
            ++lead;
        }
        cells.push_back({trimBlanks(raw), start + lead + 1});
        if (end == std::string_view::npos) {
            break;
        }
        start = end + 1;
    }
}

std::string lineTooLong(std::size_t limitBytes) {
    std::string size;
    if (limitBytes > 0 && limitBytes % (std::size_t{1} << 20) == 0) {
        size = std::to_string(limitBytes >> 20) + " MiB";
    } else if (limitBytes > 0 && limitBytes % 1024 == 0) {
        size = std::to_string(limitBytes >> 10) + " KiB";
    } else {
        size = std::to_string(limitBytes) + " bytes";
    }
    return "line longer than " + size;
}

std::string wrongCellCount(std::size_t expected, std::size_t found) {
    return "expected " + std::to_string(expected) + " cells, found " + std::to_string(found);
}

std::string notANumber(std::string_view cell, std::string_view column) {
    if (cell.empty()) {
        return "empty cell in column '" + std::string(column) + "'";
    }
    return "not a number: '" + printable(cell) + "' in column '" + std::string(column) + "'";
}

std::string notAFiniteNumber(std::string_view cell, std::string_view column) {
    return "not a finite number: '" + printable(cell) + "' in column '" + std::string(column) + "'";
}

std::string truncatedRowWarning(const std::string& source, std::size_t line) {
    return source + ":" + std::to_string(line) +
           ": last row is incomplete (file cut short?); ignored";
}

} // namespace imutester::io
