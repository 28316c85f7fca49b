#include "logs/CsvLogReader.h"

#include "io/InputError.h"
#include "io/RowScanner.h"
#include "io/TextTable.h"
#include "logs/MessageLayout.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

namespace imutester::logs {
namespace {

// A log's longest line ("line longer than 64 KiB"); a table's is io::kMaxLineBytes.
constexpr std::size_t kMaxLine = 1 << 16;

// A cell quoted in a one-line message: control characters become '?'.
std::string printable(std::string_view s) {
    std::string out(s);
    for (char& c : out) {
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) {
            c = '?';
        }
    }
    return out;
}

std::string lower(std::string_view s) {
    std::string out(s);
    std::transform(out.begin(), out.end(), out.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return out;
}

// A decimal time exactly: whole units and billionths of a unit.
struct Decimal {
    std::int64_t whole = 0;
    std::int64_t nano = 0; // 0..999999999, same sign as whole
};

bool parseDecimal(std::string_view s, Decimal& d) noexcept {
    bool negative = false;
    if (!s.empty() && (s.front() == '-' || s.front() == '+')) {
        negative = s.front() == '-';
        s.remove_prefix(1);
    }
    if (s.empty() || s.find_first_of("eE") != std::string_view::npos) {
        // Exponent notation: through a double (a time in s like 1.5e-3).
        double v = 0.0;
        const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
        if (s.empty() || ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v) ||
            std::fabs(v) > 9e18) {
            return false;
        }
        d.whole = static_cast<std::int64_t>(v);
        d.nano = static_cast<std::int64_t>(std::llround((v - static_cast<double>(d.whole)) * 1e9));
    } else {
        const auto dot = s.find('.');
        const std::string_view intPart = s.substr(0, dot);
        std::string_view frac =
            dot == std::string_view::npos ? std::string_view{} : s.substr(dot + 1);
        if (intPart.empty() && frac.empty()) {
            return false;
        }
        if (!intPart.empty()) {
            const auto [p, ec] =
                std::from_chars(intPart.data(), intPart.data() + intPart.size(), d.whole);
            if (ec != std::errc() || p != intPart.data() + intPart.size()) {
                return false;
            }
        }
        std::int64_t scale = 100'000'000;
        for (std::size_t k = 0; k < frac.size(); ++k) {
            if (frac[k] < '0' || frac[k] > '9') {
                return false;
            }
            if (k < 9) {
                d.nano += (frac[k] - '0') * scale;
                scale /= 10;
            }
        }
    }
    if (negative) {
        d.whole = -d.whole;
        d.nano = -d.nano;
    }
    return true;
}

std::int64_t unitNs(TimeUnit u) noexcept {
    switch (u) {
    case TimeUnit::Nanoseconds:
        return 1;
    case TimeUnit::Microseconds:
        return 1000;
    case TimeUnit::Milliseconds:
        return 1'000'000;
    case TimeUnit::Seconds:
        return 1'000'000'000;
    }
    return 1;
}

// "[ns]", "(us)", "_ms", " s" at the end of a header cell.
std::optional<TimeUnit> unitInName(std::string_view name) {
    const std::string n = lower(name);
    for (const auto& [mark, unit] : std::initializer_list<std::pair<const char*, TimeUnit>>{
             {"ns", TimeUnit::Nanoseconds},
             {"us", TimeUnit::Microseconds},
             {"\xC2\xB5s", TimeUnit::Microseconds},
             {"ms", TimeUnit::Milliseconds},
             {"s", TimeUnit::Seconds},
             {"sec", TimeUnit::Seconds}}) {
        const std::string m(mark);
        for (const std::string& form : {"[" + m + "]", "(" + m + ")", "_" + m, " " + m}) {
            if (n.size() >= form.size() && n.ends_with(form)) {
                return unit;
            }
        }
    }
    return std::nullopt;
}

// "w_RS_S_x [rad s^-1]" -> name "w_RS_S_x", unit "rad/s".
std::pair<std::string, std::string> nameAndUnit(std::string_view cell) {
    std::string_view name = cell;
    std::string unit;
    if (const auto b = cell.find('['); b != std::string_view::npos) {
        const auto e = cell.find(']', b);
        unit = std::string(cell.substr(b + 1, e == std::string_view::npos ? e : e - b - 1));
        name = io::trimBlanks(cell.substr(0, b));
    }
    if (unit == "rad s^-1") {
        unit = "rad/s";
    } else if (unit == "m s^-2") {
        unit = "m/s^2";
    }
    return {std::string(name), unit};
}

// Standard axis of a CSV column name: EuRoC's w_RS_S_x and a_RS_S_x, and gx/ax/mx, gyro_x, ...
std::string axisOf(const std::string& name) {
    const std::string n = lower(name);
    if (n.size() < 2) {
        return {};
    }
    const char last = n.back();
    if (last != 'x' && last != 'y' && last != 'z') {
        return {};
    }
    const std::string stem = n.substr(0, n.size() - 1);
    for (const auto& [prefix, letter] :
         std::initializer_list<std::pair<const char*, char>>{{"w_rs_s_", 'g'},
                                                             {"g", 'g'},
                                                             {"gyro_", 'g'},
                                                             {"gyr_", 'g'},
                                                             {"w", 'g'},
                                                             {"a_rs_s_", 'a'},
                                                             {"a", 'a'},
                                                             {"acc_", 'a'},
                                                             {"accel_", 'a'},
                                                             {"m", 'm'},
                                                             {"mag_", 'm'}}) {
        if (stem == prefix) {
            return std::string(1, letter) + last;
        }
    }
    return {};
}

} // namespace

bool looksLikeTimestampCsv(std::string_view head) noexcept {
    const auto eol = head.find('\n');
    std::string_view first = io::trimBlanks(head.substr(0, eol));
    if (first.starts_with("# format: imutester")) {
        return false;
    }
    if (first.starts_with("#")) {
        first.remove_prefix(1);
    }
    const std::string l = lower(io::trimBlanks(first).substr(0, 32));
    return l.starts_with("timestamp") || l.starts_with("time [") || l.starts_with("time(") ||
           l.starts_with("time_") || l.starts_with("time,") || l.starts_with("t [") ||
           l.starts_with("t_ns");
}

LogTable readTimestampCsv(ByteSource& source, std::optional<TimeUnit> unit, CsvTimeUnit* decided,
                          const ReadOptions* stream) {
    RowSink* const sink = stream != nullptr ? stream->rows : nullptr;
    std::vector<std::size_t> picked; // with a selection: the columns kept, in its order
    std::vector<double> all;         // streaming: one row's values
    std::vector<double> out;
    LogTable table;
    table.source = source.name();
    table.format = LogFormat::TimestampCsv;
    table.topic = "csv";
    table.type = "csv";
    std::vector<std::string> names;
    std::size_t timeColumn = 0;
    char delimiter = ',';
    bool header = false;
    std::vector<Decimal> times;
    std::uint64_t pos = 0;
    std::size_t lineNo = 0;
    std::string carry;
    std::optional<TimeUnit> fromHeader;
    std::string timeName;
    std::vector<io::Cell> cells; // the line's, reused
    const std::uint64_t size = source.size();
    while (pos < size) {
        // One line, possibly across windows.
        carry.clear();
        bool terminated = false;
        while (pos < size) {
            const std::size_t n =
                static_cast<std::size_t>(std::min<std::uint64_t>(size - pos, 1 << 16));
            const auto bytes = source.view(pos, n);
            const auto* begin = reinterpret_cast<const char*>(bytes.data());
            const auto* nl = static_cast<const char*>(std::memchr(begin, '\n', n));
            const std::size_t take = nl ? static_cast<std::size_t>(nl - begin) : n;
            carry.append(begin, take);
            pos += take + (nl ? 1 : 0);
            if (carry.size() > kMaxLine) {
                throw io::InputError(source.name(), lineNo + 1, 0, io::lineTooLong(kMaxLine));
            }
            if (nl) {
                terminated = true;
                break;
            }
        }
        ++lineNo;
        std::string_view line = io::trimBlanks(carry);
        if (line.empty()) {
            continue;
        }
        if (names.empty()) {
            std::string_view h = line;
            if (h.starts_with("#")) {
                h.remove_prefix(1);
            }
            delimiter = io::detectDelimiter(h);
            io::splitCells(h, delimiter, io::CellRules::Log, cells);
            if (cells.empty()) {
                continue; // a bare '#' line: no header there
            }
            Decimal probe;
            header = !parseDecimal(cells.front().text, probe);
            for (std::size_t k = 0; k < cells.size(); ++k) {
                names.push_back(header ? std::string(cells[k].text)
                                       : "col" + std::to_string(k + 1));
            }
            for (std::size_t k = 0; header && k < names.size(); ++k) {
                const std::string l = lower(names[k]);
                if (l.find("time") != std::string::npos || l.find("stamp") != std::string::npos) {
                    timeColumn = k;
                    break;
                }
            }
            timeName = names[timeColumn];
            fromHeader = header ? unitInName(timeName) : std::nullopt;
            for (std::size_t k = 0; k < names.size(); ++k) {
                if (k == timeColumn) {
                    continue;
                }
                auto [name, u] = nameAndUnit(names[k]);
                table.info.push_back({name, u, axisOf(name)});
            }
            if (stream != nullptr) {
                LogTable selected;
                selected.info = table.info;
                for (const std::string& selector : stream->columns) {
                    const auto k = selected.find(selector);
                    if (!k) {
                        std::string have;
                        for (const LogColumn& c : table.info) {
                            have += (have.empty() ? "" : ", ") + c.name;
                        }
                        throw io::InputError(source.name(), 0, 0,
                                             "no column or axis '" + selector +
                                                 "'; columns: " + have);
                    }
                    picked.push_back(*k);
                }
                for (std::size_t k = 0; stream->columns.empty() && k < table.info.size(); ++k) {
                    picked.push_back(k);
                }
                std::vector<LogColumn> info;
                for (const std::size_t k : picked) {
                    info.push_back(table.info[k]);
                }
                table.info = std::move(info);
                all.resize(names.size());
                out.resize(picked.size());
                if (sink != nullptr) {
                    sink->columns(table.info);
                } else {
                    table.columns.assign(table.info.size(), {});
                }
            } else {
                table.columns.assign(table.info.size(), {});
            }
            if (header) {
                continue;
            }
        } else if (line.starts_with("#")) {
            continue;
        }
        io::splitCells(line, delimiter, io::CellRules::Log, cells);
        if (cells.size() != names.size()) {
            if (!terminated && pos >= size) {
                table.warnings.push_back("line " + std::to_string(lineNo) +
                                         ": last line cut short (" + std::to_string(cells.size()) +
                                         " of " + std::to_string(names.size()) +
                                         " cells); dropped");
                break;
            }
            throw io::InputError(source.name(), lineNo, 0,
                                 "has " + std::to_string(cells.size()) + " cells, the header " +
                                     std::to_string(names.size()));
        }
        Decimal t;
        if (!parseDecimal(cells[timeColumn].text, t)) {
            throw io::InputError(source.name(), lineNo, timeColumn + 1,
                                 "timestamp '" + printable(cells[timeColumn].text.substr(0, 40)) +
                                     "' is not a number");
        }
        std::size_t c = 0;
        for (std::size_t k = 0; k < cells.size(); ++k) {
            if (k == timeColumn) {
                continue;
            }
            double v = 0.0;
            std::string_view cell = cells[k].text;
            if (!cell.empty() && cell.front() == '+') {
                cell.remove_prefix(1);
            }
            const auto [p, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
            if (cell.empty() || ec != std::errc() || p != cell.data() + cell.size() ||
                !std::isfinite(v)) {
                if (!terminated && pos >= size) {
                    table.warnings.push_back("line " + std::to_string(lineNo) +
                                             ": last line cut short; dropped");
                    goto done;
                }
                throw io::InputError(source.name(), lineNo, k + 1,
                                     "'" + printable(cells[k].text.substr(0, 40)) +
                                         "' is not a finite number");
            }
            if (stream != nullptr) {
                all[c++] = v;
            } else {
                table.columns[c++].push_back(v);
            }
        }
        if (stream != nullptr) {
            for (std::size_t k = 0; k < picked.size(); ++k) {
                out[k] = all[picked[k]];
            }
            if (sink != nullptr) {
                sink->row(0, out);
            } else {
                for (std::size_t k = 0; k < picked.size(); ++k) {
                    table.columns[k].push_back(out[k]);
                }
            }
        }
        times.push_back(t);
    }
done:
    if (times.empty()) {
        throw io::InputError(source.name(), 0, 0, "no data rows");
    }
    for (auto& column : table.columns) {
        column.resize(times.size());
    }
    // The unit: given, else the header's, else the magnitude of epoch times, else the spacing.
    CsvTimeUnit how;
    auto asDouble = [](const Decimal& d) {
        return static_cast<double>(d.whole) + static_cast<double>(d.nano) * 1e-9;
    };
    if (unit) {
        how = {*unit, "given"};
    } else if (fromHeader) {
        how = {*fromHeader, "header '" + timeName + "'"};
    } else {
        const double first = std::fabs(asDouble(times.front()));
        std::vector<double> steps;
        for (std::size_t k = 1; k < times.size() && steps.size() < 10001; ++k) {
            const double d = asDouble(times[k]) - asDouble(times[k - 1]);
            if (d > 0.0) {
                steps.push_back(d);
            }
        }
        double median = 0.0;
        if (!steps.empty()) {
            std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2),
                             steps.end());
            median = steps[steps.size() / 2];
        }
        if (first > 1e17) {
            how = {TimeUnit::Nanoseconds, "magnitude (epoch time in ns)"};
        } else if (first > 1e14) {
            how = {TimeUnit::Microseconds, "magnitude (epoch time in us)"};
        } else if (first > 1e11) {
            how = {TimeUnit::Milliseconds, "magnitude (epoch time in ms)"};
        } else if (first > 1e8) {
            how = {TimeUnit::Seconds, "magnitude (epoch time in s)"};
        } else {
            how = {TimeUnit::Seconds, "default (no spacing between 5 Hz and 5 kHz in any unit)"};
            for (const TimeUnit u : {TimeUnit::Nanoseconds, TimeUnit::Microseconds,
                                     TimeUnit::Milliseconds, TimeUnit::Seconds}) {
                const double rate =
                    median > 0.0 ? 1e9 / (median * static_cast<double>(unitNs(u))) : 0.0;
                if (rate >= 5.0 && rate < 5000.0) {
                    how = {u, "spacing (median step " + std::to_string(median) + " gives " +
                                  std::to_string(rate) + " Hz)"};
                    break;
                }
            }
            if (how.how.starts_with("default")) {
                table.warnings.push_back("timestamp unit not recognised; seconds assumed "
                                         "(give the unit to override)");
            }
        }
    }
    if (decided) {
        *decided = how;
    }
    const std::int64_t scale = unitNs(how.unit);
    std::vector<std::int64_t> ns(times.size());
    for (std::size_t k = 0; k < times.size(); ++k) {
        std::int64_t whole = 0;
        if (__builtin_mul_overflow(times[k].whole, scale, &whole)) {
            throw io::InputError(source.name(), 0, 0,
                                 "timestamp of row " + std::to_string(k + 1) + " overflows in ns");
        }
        if (__builtin_add_overflow(whole, times[k].nano * scale / 1'000'000'000, &ns[k])) {
            throw io::InputError(source.name(), 0, 0,
                                 "timestamp of row " + std::to_string(k + 1) + " overflows in ns");
        }
    }
    table.timeSource = "column '" + timeName + "' in " + std::string(timeUnitName(how.unit)) +
                       " (unit from " + how.how + ")";
    table.originNs = ns.front();
    table.time.resize(ns.size());
    for (std::size_t k = 0; k < ns.size(); ++k) {
        std::int64_t d = 0;
        table.time[k] =
            __builtin_sub_overflow(ns[k], table.originNs, &d)
                ? (static_cast<double>(ns[k]) - static_cast<double>(table.originNs)) * 1e-9
                : static_cast<double>(d) * 1e-9;
    }
    return table;
}

} // namespace imutester::logs
