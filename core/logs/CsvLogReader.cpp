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

// One read of a timestamped CSV (readTimestampCsv): its lines, its header and its rows, with the
// rows' exact times kept for the unit decided at the end.
class TimestampCsv {
public:
    TimestampCsv(ByteSource& source, const ReadOptions* stream)
        : source_(source)
        , stream_(stream)
        , sink_(stream != nullptr ? stream->rows : nullptr)
        , size_(source.size()) {
        table_.source = source.name();
        table_.format = LogFormat::TimestampCsv;
        table_.topic = "csv";
        table_.type = "csv";
    }

    // Reads every line: the header, then the rows, up to the end or a last line cut short.
    void readLines() {
        while (nextLine()) {
            const std::string_view line = io::trimBlanks(carry_);
            if (line.empty()) {
                continue;
            }
            if (names_.empty()) {
                if (!readHeader(line) || header_) {
                    continue;
                }
            } else if (line.starts_with("#")) {
                continue;
            }
            if (!readRow(line)) {
                break; // the last line, cut short, dropped
            }
        }
    }

    [[nodiscard]] LogTable& table() noexcept { return table_; }
    [[nodiscard]] const std::vector<Decimal>& times() const noexcept { return times_; }
    [[nodiscard]] const std::string& timeName() const noexcept { return timeName_; }
    // The unit the time column's name gives ("[ns]", "_ms", ...), if any.
    [[nodiscard]] std::optional<TimeUnit> unitFromHeader() const noexcept { return fromHeader_; }

private:
    // One line, possibly across windows, into carry_; false at the end of the file.
    bool nextLine() {
        if (pos_ >= size_) {
            return false;
        }
        carry_.clear();
        terminated_ = false;
        while (pos_ < size_) {
            const std::size_t n =
                static_cast<std::size_t>(std::min<std::uint64_t>(size_ - pos_, 1 << 16));
            const auto bytes = source_.view(pos_, n);
            const auto* begin = reinterpret_cast<const char*>(bytes.data());
            const auto* nl = static_cast<const char*>(std::memchr(begin, '\n', n));
            const std::size_t take = nl ? static_cast<std::size_t>(nl - begin) : n;
            carry_.append(begin, take);
            pos_ += take + (nl ? 1 : 0);
            if (carry_.size() > kMaxLine) {
                throw io::InputError(source_.name(), lineNo_ + 1, 0, io::lineTooLong(kMaxLine));
            }
            if (nl) {
                terminated_ = true;
                break;
            }
        }
        ++lineNo_;
        return true;
    }

    // The first content line: the delimiter, the column names (col1, col2, ... when it is
    // already a row), the time column and the columns kept. false: a bare '#', no header there.
    bool readHeader(std::string_view line) {
        std::string_view h = line;
        if (h.starts_with("#")) {
            h.remove_prefix(1);
        }
        delimiter_ = io::detectDelimiter(h);
        io::splitCells(h, delimiter_, io::CellRules::Log, cells_);
        if (cells_.empty()) {
            return false;
        }
        Decimal probe;
        header_ = !parseDecimal(cells_.front().text, probe);
        for (std::size_t k = 0; k < cells_.size(); ++k) {
            names_.push_back(header_ ? std::string(cells_[k].text) : "col" + std::to_string(k + 1));
        }
        for (std::size_t k = 0; header_ && k < names_.size(); ++k) {
            const std::string l = lower(names_[k]);
            if (l.find("time") != std::string::npos || l.find("stamp") != std::string::npos) {
                timeColumn_ = k;
                break;
            }
        }
        timeName_ = names_[timeColumn_];
        fromHeader_ = header_ ? unitInName(timeName_) : std::nullopt;
        for (std::size_t k = 0; k < names_.size(); ++k) {
            if (k == timeColumn_) {
                continue;
            }
            auto [name, u] = nameAndUnit(names_[k]);
            table_.info.push_back({name, u, axisOf(name)});
        }
        if (stream_ != nullptr) {
            selectColumns();
        } else {
            table_.columns.assign(table_.info.size(), {});
        }
        return true;
    }

    // A streamed read: the columns stream_ selects, handed to the sink or kept in the table.
    void selectColumns() {
        LogTable selected;
        selected.info = table_.info;
        for (const std::string& selector : stream_->columns) {
            const auto k = selected.find(selector);
            if (!k) {
                std::string have;
                for (const LogColumn& c : table_.info) {
                    have += (have.empty() ? "" : ", ") + c.name;
                }
                throw io::InputError(source_.name(), 0, 0,
                                     "no column or axis '" + selector + "'; columns: " + have);
            }
            picked_.push_back(*k);
        }
        for (std::size_t k = 0; stream_->columns.empty() && k < table_.info.size(); ++k) {
            picked_.push_back(k);
        }
        std::vector<LogColumn> info;
        for (const std::size_t k : picked_) {
            info.push_back(table_.info[k]);
        }
        table_.info = std::move(info);
        all_.resize(names_.size());
        out_.resize(picked_.size());
        if (sink_ != nullptr) {
            sink_->columns(table_.info);
        } else {
            table_.columns.assign(table_.info.size(), {});
        }
    }

    // The last line, unterminated: cut short by a truncated file rather than malformed.
    [[nodiscard]] bool cutShort() const noexcept { return !terminated_ && pos_ >= size_; }

    // One data row: its time and values kept; false when it is the last line, cut short, and
    // dropped with a warning (the values of a cell-by-cell read already kept are cut by the
    // caller to the rows with a time).
    bool readRow(std::string_view line) {
        io::splitCells(line, delimiter_, io::CellRules::Log, cells_);
        if (cells_.size() != names_.size()) {
            if (cutShort()) {
                table_.warnings.push_back("line " + std::to_string(lineNo_) +
                                          ": last line cut short (" +
                                          std::to_string(cells_.size()) + " of " +
                                          std::to_string(names_.size()) + " cells); dropped");
                return false;
            }
            throw io::InputError(source_.name(), lineNo_, 0,
                                 "has " + std::to_string(cells_.size()) + " cells, the header " +
                                     std::to_string(names_.size()));
        }
        Decimal t;
        if (!parseDecimal(cells_[timeColumn_].text, t)) {
            throw io::InputError(source_.name(), lineNo_, timeColumn_ + 1,
                                 "timestamp '" + printable(cells_[timeColumn_].text.substr(0, 40)) +
                                     "' is not a number");
        }
        std::size_t c = 0;
        for (std::size_t k = 0; k < cells_.size(); ++k) {
            if (k == timeColumn_) {
                continue;
            }
            double v = 0.0;
            std::string_view cell = cells_[k].text;
            if (!cell.empty() && cell.front() == '+') {
                cell.remove_prefix(1);
            }
            const auto [p, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
            if (cell.empty() || ec != std::errc() || p != cell.data() + cell.size() ||
                !std::isfinite(v)) {
                if (cutShort()) {
                    table_.warnings.push_back("line " + std::to_string(lineNo_) +
                                              ": last line cut short; dropped");
                    return false;
                }
                throw io::InputError(source_.name(), lineNo_, k + 1,
                                     "'" + printable(cells_[k].text.substr(0, 40)) +
                                         "' is not a finite number");
            }
            if (stream_ != nullptr) {
                all_[c++] = v;
            } else {
                table_.columns[c++].push_back(v);
            }
        }
        if (stream_ != nullptr) {
            for (std::size_t k = 0; k < picked_.size(); ++k) {
                out_[k] = all_[picked_[k]];
            }
            if (sink_ != nullptr) {
                sink_->row(0, out_);
            } else {
                for (std::size_t k = 0; k < picked_.size(); ++k) {
                    table_.columns[k].push_back(out_[k]);
                }
            }
        }
        times_.push_back(t);
        return true;
    }

    ByteSource& source_;
    const ReadOptions* stream_;
    RowSink* sink_;
    std::uint64_t size_;
    LogTable table_;
    std::vector<std::size_t> picked_; // with a selection: the columns kept, in its order
    std::vector<double> all_;         // streaming: one row's values
    std::vector<double> out_;
    std::vector<std::string> names_;
    std::size_t timeColumn_ = 0;
    char delimiter_ = ',';
    bool header_ = false;
    std::vector<Decimal> times_;
    std::uint64_t pos_ = 0;
    std::size_t lineNo_ = 0;
    std::string carry_;
    bool terminated_ = false;
    std::vector<io::Cell> cells_; // the line's, reused
    std::optional<TimeUnit> fromHeader_;
    std::string timeName_;
};

double asDouble(const Decimal& d) {
    return static_cast<double>(d.whole) + static_cast<double>(d.nano) * 1e-9;
}

// The unit: given, else the header's, else the magnitude of epoch times, else the spacing; a
// warning when none of them tells.
CsvTimeUnit decideUnit(std::optional<TimeUnit> unit, const TimestampCsv& csv,
                       std::vector<std::string>& warnings) {
    const std::vector<Decimal>& times = csv.times();
    if (unit) {
        return {*unit, "given"};
    }
    if (const auto fromHeader = csv.unitFromHeader()) {
        return {*fromHeader, "header '" + csv.timeName() + "'"};
    }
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
        return {TimeUnit::Nanoseconds, "magnitude (epoch time in ns)"};
    }
    if (first > 1e14) {
        return {TimeUnit::Microseconds, "magnitude (epoch time in us)"};
    }
    if (first > 1e11) {
        return {TimeUnit::Milliseconds, "magnitude (epoch time in ms)"};
    }
    if (first > 1e8) {
        return {TimeUnit::Seconds, "magnitude (epoch time in s)"};
    }
    for (const TimeUnit u : {TimeUnit::Nanoseconds, TimeUnit::Microseconds, TimeUnit::Milliseconds,
                             TimeUnit::Seconds}) {
        const double rate = median > 0.0 ? 1e9 / (median * static_cast<double>(unitNs(u))) : 0.0;
        if (rate >= 5.0 && rate < 5000.0) {
            return {u, "spacing (median step " + std::to_string(median) + " gives " +
                           std::to_string(rate) + " Hz)"};
        }
    }
    warnings.push_back("timestamp unit not recognised; seconds assumed "
                       "(give the unit to override)");
    return {TimeUnit::Seconds, "default (no spacing between 5 Hz and 5 kHz in any unit)"};
}

// The rows' times in s from the first (table.time, table.originNs), exact in ns; throws when a
// time does not fit int64 ns.
void setTimes(LogTable& table, const std::vector<Decimal>& times, TimeUnit unit,
              const std::string& source) {
    const std::int64_t scale = unitNs(unit);
    std::vector<std::int64_t> ns(times.size());
    for (std::size_t k = 0; k < times.size(); ++k) {
        std::int64_t whole = 0;
        if (__builtin_mul_overflow(times[k].whole, scale, &whole)) {
            throw io::InputError(source, 0, 0,
                                 "timestamp of row " + std::to_string(k + 1) + " overflows in ns");
        }
        if (__builtin_add_overflow(whole, times[k].nano * scale / 1'000'000'000, &ns[k])) {
            throw io::InputError(source, 0, 0,
                                 "timestamp of row " + std::to_string(k + 1) + " overflows in ns");
        }
    }
    table.originNs = ns.front();
    table.time.resize(ns.size());
    for (std::size_t k = 0; k < ns.size(); ++k) {
        std::int64_t d = 0;
        table.time[k] =
            __builtin_sub_overflow(ns[k], table.originNs, &d)
                ? (static_cast<double>(ns[k]) - static_cast<double>(table.originNs)) * 1e-9
                : static_cast<double>(d) * 1e-9;
    }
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
    TimestampCsv csv(source, stream);
    csv.readLines();
    LogTable& table = csv.table();
    const std::vector<Decimal>& times = csv.times();
    if (times.empty()) {
        throw io::InputError(source.name(), 0, 0, "no data rows");
    }
    // A last line cut short leaves the values of the cells before its bad one.
    for (auto& column : table.columns) {
        column.resize(times.size());
    }
    const CsvTimeUnit how = decideUnit(unit, csv, table.warnings);
    if (decided) {
        *decided = how;
    }
    setTimes(table, times, how.unit, source.name());
    table.timeSource = "column '" + csv.timeName() + "' in " + std::string(timeUnitName(how.unit)) +
                       " (unit from " + how.how + ")";
    return std::move(table);
}

} // namespace imutester::logs
