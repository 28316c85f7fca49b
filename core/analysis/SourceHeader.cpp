#include "SourceHeader.h"

#include "io/InputError.h"
#include "logs/TimingQuality.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <span>

namespace imutester::analysis {
namespace {

std::optional<double> parseNumber(const std::string& text) {
    double value = 0.0;
    const char* begin = text.data();
    const char* end = text.data() + text.size();
    while (begin < end && *begin == ' ') {
        ++begin;
    }
    const auto [ptr, ec] = std::from_chars(begin, end, value);
    if (ec != std::errc() || ptr == begin || !std::isfinite(value)) {
        return std::nullopt;
    }
    return value;
}

std::string_view trimmed(std::string_view text) {
    while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) {
        text.remove_prefix(1);
    }
    while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) {
        text.remove_suffix(1);
    }
    return text;
}

std::string lowered(std::string_view text) {
    std::string out(text);
    for (char& c : out) {
        if (c >= 'A' && c <= 'Z') {
            c = static_cast<char>(c - 'A' + 'a');
        }
    }
    return out;
}

// The value of "key: value" (or "key = value") among a file's header lines, or "".
std::string_view headerLineValue(const std::vector<std::string>& header, std::string_view key) {
    for (const std::string& line : header) {
        const std::size_t sep = line.find_first_of(":=");
        if (sep != std::string::npos && trimmed(std::string_view(line).substr(0, sep)) == key) {
            return trimmed(std::string_view(line).substr(sep + 1));
        }
    }
    return {};
}

// The unit a column's name carries in brackets at its end: "w_RS_S_x [rad s^-1]", "gx (deg/s)".
std::string_view unitInName(std::string_view name) {
    name = trimmed(name);
    if (name.size() < 3 || (name.back() != ']' && name.back() != ')')) {
        return {};
    }
    const char open = name.back() == ']' ? '[' : '(';
    const std::size_t at = name.rfind(open);
    if (at == std::string_view::npos || at == 0) {
        return {};
    }
    return trimmed(name.substr(at + 1, name.size() - at - 2));
}

// The name without the unit it carries: "w_RS_S_x [rad s^-1]" -> "w_RS_S_x".
std::string_view baseName(std::string_view name) {
    const std::string_view unit = unitInName(name);
    if (unit.empty()) {
        return trimmed(name);
    }
    return trimmed(name.substr(0, name.find_last_of("[(")));
}

// A header value that must be a positive number: nullopt when the key is absent.
std::optional<double> positiveHeaderNumber(const io::TextTable& table, const std::string& key) {
    const std::string text = table.headerValue(key);
    if (text.empty()) {
        return std::nullopt;
    }
    const std::optional<double> value = parseNumber(text);
    if (!value || !(*value > 0.0)) {
        throw io::InputError(table.source, 0, 0,
                             "header " + key + ": expected a positive number, got '" + text + "'");
    }
    return value;
}

// The factor to seconds a time column's name gives ("t_us", "time [ms]"), 1 for seconds; 0 when
// the name is no time's.
double timeUnitOf(std::string_view name) {
    const std::string lower = lowered(baseName(name));
    const std::string unit = lowered(unitInName(name));
    for (const std::string_view stem : {"t", "time", "timestamp", "stamp", "sec", "seconds"}) {
        const struct {
            std::string_view suffix;
            double toSeconds;
        } suffixes[] = {{"", 1.0},     {"_s", 1.0},   {"_sec", 1.0},
                        {"_ms", 1e-3}, {"_us", 1e-6}, {"_ns", 1e-9}};
        for (const auto& s : suffixes) {
            if (lower.size() != stem.size() + s.suffix.size() || !lower.starts_with(stem) ||
                !lower.ends_with(s.suffix)) {
                continue;
            }
            if (s.suffix.empty() && !unit.empty()) {
                for (const auto& u : suffixes) {
                    if (!u.suffix.empty() && unit == u.suffix.substr(1)) {
                        return u.toSeconds;
                    }
                }
            }
            return s.toSeconds;
        }
    }
    return 0.0;
}

// Whether the file had no header row: its columns are named by their 1-based numbers.
bool headerless(const io::TextTable& table) {
    for (std::size_t k = 0; k < table.fileColumns.size(); ++k) {
        if (table.fileColumns[k] != std::to_string(k + 1)) {
            return false;
        }
    }
    return !table.fileColumns.empty();
}

} // namespace

bool isImutesterRecording(const io::TextTable& table) {
    return !table.header.empty() &&
           table.header.front().find("IMUTester recording") != std::string::npos;
}

std::optional<SourceRate> headerRate(const io::TextTable& table) {
    for (const char* key : {"poll_hz", "rate_hz", "poll_rate_hz", "sample_rate_hz"}) {
        if (const std::optional<double> rate = positiveHeaderNumber(table, key)) {
            return SourceRate{*rate, std::string("header ") + key};
        }
    }
    return std::nullopt;
}

std::optional<TimeColumn> timeColumn(const io::TextTable& table, const store::SampleStore& store) {
    for (std::size_t k = 0; k < table.names.size(); ++k) {
        if (const double toSeconds = timeUnitOf(table.names[k]); toSeconds > 0.0) {
            return TimeColumn{k, toSeconds};
        }
    }
    // A header-less file: its first column when it increases over the first rows.
    if (!headerless(table) || table.fileColumns.size() < 2 || table.names.empty() ||
        table.names.front() != table.fileColumns.front() || table.rows < 3) {
        return std::nullopt;
    }
    const int column = store.columnIndex(table.names.front());
    if (column < 0) {
        return std::nullopt;
    }
    std::vector<double> head(std::min<std::size_t>(table.rows, 4096));
    store.read(static_cast<std::size_t>(column), 0, std::span<double>(head));
    std::vector<double> intervals;
    for (std::size_t i = 1; i < head.size(); ++i) {
        if (!(head[i] > head[i - 1])) {
            return std::nullopt;
        }
        intervals.push_back(head[i] - head[i - 1]);
    }
    std::nth_element(intervals.begin(), intervals.begin() + intervals.size() / 2, intervals.end());
    TimeColumn time;
    time.unit = timeUnitFromSpacing(head.front(), intervals[intervals.size() / 2]);
    time.toSeconds = timeUnitToSeconds(time.unit);
    time.unitFromSpacing = true;
    return time;
}

double timeUnitToSeconds(std::string_view unit) noexcept {
    if (unit == "s") {
        return 1.0;
    }
    if (unit == "ms") {
        return 1e-3;
    }
    if (unit == "us") {
        return 1e-6;
    }
    if (unit == "ns") {
        return 1e-9;
    }
    return 0.0;
}

std::string timeUnitFromSpacing(double first, double medianInterval) {
    constexpr std::string_view kUnits[] = {"s", "ms", "us", "ns"};
    std::vector<std::string_view> order;
    // An epoch time's size names its unit (1e9 s is 2001).
    const double magnitude = std::fabs(first);
    if (magnitude >= 1e8) {
        order.push_back(magnitude < 1e11   ? "s"
                        : magnitude < 1e14 ? "ms"
                        : magnitude < 1e17 ? "us"
                                           : "ns");
    }
    order.insert(order.end(), std::begin(kUnits), std::end(kUnits));
    for (const std::string_view unit : order) {
        const double hz = 1.0 / (medianInterval * timeUnitToSeconds(unit));
        if (hz >= 2.0 && hz <= 1e4) {
            return std::string(unit);
        }
    }
    return "s";
}

std::optional<TimeColumnTiming> timeColumnTiming(const io::TextTable& table,
                                                 const store::SampleStore& store, TimeColumn time) {
    const int column = store.columnIndex(table.names.at(time.column));
    if (column < 0 || store.rows() < 2) {
        return std::nullopt;
    }
    std::vector<double> seconds(store.rows());
    store.read(static_cast<std::size_t>(column), 0, std::span<double>(seconds));
    for (double& t : seconds) {
        t *= time.toSeconds;
    }
    const logs::TimingQuality q = logs::analyseTiming(seconds);
    if (!(q.rateHz > 0.0) || !std::isfinite(q.rateHz) || q.outOfOrder > 0) {
        return std::nullopt;
    }
    TimeColumnTiming out;
    out.rate = {q.rateHz, "time column " + table.names[time.column] +
                              (time.unitFromSpacing ? " (" + time.unit + ", by its spacing)" : "")};
    out.gaps = {q.gaps, q.missingSamples};
    return out;
}

SourceGaps annotatedGaps(const io::TextTable& table) {
    SourceGaps out;
    for (const io::TableAnnotation& a : table.annotations) {
        if (!a.text.starts_with("gap:")) {
            continue;
        }
        ++out.gaps;
        // "gap: after seq 499, 10 samples missing (...)": the count before " samples missing".
        const std::size_t at = a.text.find(" samples missing");
        if (at == std::string::npos) {
            continue;
        }
        const std::size_t begin = a.text.find_last_of(' ', at - 1);
        if (begin == std::string::npos) {
            continue;
        }
        if (const std::optional<double> n = parseNumber(a.text.substr(begin + 1, at - begin - 1))) {
            out.missingSamples += *n;
        }
    }
    return out;
}

std::string headerScaleKey(const io::TextTable& table, const std::string& column) {
    if (!table.headerValue("scale_" + column).empty()) {
        return "scale_" + column;
    }
    switch (sensorOf(column)) {
    case Sensor::Accelerometer:
        return "accel_scale_g_per_lsb";
    case Sensor::Gyroscope:
        return "gyro_scale_dps_per_lsb";
    case Sensor::Magnetometer:
        return "mag_scale_gauss_per_lsb";
    case Sensor::Other:
        break;
    }
    return {};
}

double headerScale(const io::TextTable& table, const std::string& column) {
    const std::string key = headerScaleKey(table, column);
    return key.empty() ? 0.0 : positiveHeaderNumber(table, key).value_or(0.0);
}

Sensor sensorOf(const std::string& column) noexcept {
    if (column.size() != 2 || (column[1] != 'x' && column[1] != 'y' && column[1] != 'z')) {
        return Sensor::Other;
    }
    switch (column[0]) {
    case 'a':
        return Sensor::Accelerometer;
    case 'g':
        return Sensor::Gyroscope;
    case 'm':
        return Sensor::Magnetometer;
    default:
        return Sensor::Other;
    }
}

std::string normaliseUnit(std::string_view text) {
    const std::string_view t = trimmed(text);
    // Spaces, '*' and a few spellings of the degree sign and micro prefix removed or replaced.
    std::string key;
    for (std::size_t i = 0; i < t.size(); ++i) {
        const char c = t[i];
        if (c == ' ' || c == '*' || c == '.') {
            continue;
        }
        key += c;
    }
    for (const auto& [from, to] : {std::pair<std::string_view, std::string_view>{"\u00b0", "deg"},
                                   {"\u00b5", "u"},
                                   {"\u03bc", "u"},
                                   {"\u00b2", "^2"}}) {
        for (std::size_t at = key.find(from); at != std::string::npos; at = key.find(from, at)) {
            key.replace(at, from.size(), to);
        }
    }
    const std::string lower = lowered(key);
    struct Spelling {
        std::string_view spelling;
        std::string_view unit;
    };
    static constexpr Spelling kSpellings[] = {
        {"deg/s", "deg/s"},     {"dps", "deg/s"},     {"degs^-1", "deg/s"}, {"deg/sec", "deg/s"},
        {"degrees/s", "deg/s"}, {"rad/s", "rad/s"},   {"rads^-1", "rad/s"}, {"rad/sec", "rad/s"},
        {"m/s2", "m/s2"},       {"m/s^2", "m/s2"},    {"ms^-2", "m/s2"},    {"m/s/s", "m/s2"},
        {"m/sec^2", "m/s2"},    {"gauss", "gauss"},   {"gs", "gauss"},      {"ut", "uT"},
        {"microtesla", "uT"},   {"counts", "counts"}, {"lsb", "counts"},    {"count", "counts"},
    };
    for (const Spelling& s : kSpellings) {
        if (lower == s.spelling) {
            return std::string(s.unit);
        }
    }
    // "g" is standard gravity; a capital G (gauss to some, g to others) is kept as written.
    if (key == "g") {
        return "g";
    }
    return std::string(t);
}

UnitConversion knownUnit(const std::string& unit) {
    static const std::pair<std::string_view, UnitConversion> kConversions[] = {
        {"mg", {"g", 1e-3}},         {"mG", {"gauss", 1e-3}},     {"milligauss", {"gauss", 1e-3}},
        {"nT", {"uT", 1e-3}},        {"mT", {"uT", 1e3}},         {"T", {"uT", 1e6}},
        {"mrad/s", {"rad/s", 1e-3}}, {"mdeg/s", {"deg/s", 1e-3}}, {"mdps", {"deg/s", 1e-3}},
    };
    for (const auto& [spelling, conversion] : kConversions) {
        if (unit == spelling) {
            return conversion;
        }
    }
    return {unit, 1.0};
}

std::string columnUnit(const std::vector<std::string>& header,
                       const std::vector<std::string>& columns, std::size_t index) {
    if (index >= columns.size()) {
        return {};
    }
    const std::string& name = columns[index];
    if (const std::string_view inName = unitInName(name); !inName.empty()) {
        return normaliseUnit(inName);
    }
    const std::string base(baseName(name));
    for (const std::string& key : {base + "_unit", base + "_units", "unit_" + base}) {
        if (const std::string_view v = headerLineValue(header, key); !v.empty()) {
            return normaliseUnit(v);
        }
    }
    for (const std::string_view key : {"units", "unit"}) {
        const std::string_view v = headerLineValue(header, key);
        if (v.empty()) {
            continue;
        }
        if (v.find(',') == std::string_view::npos) {
            return normaliseUnit(v); // one unit for every column
        }
        // One per column, in the order of the header row.
        std::size_t k = 0;
        std::size_t begin = 0;
        for (;;) {
            const std::size_t end = v.find(',', begin);
            if (k == index) {
                return normaliseUnit(v.substr(
                    begin, end == std::string_view::npos ? std::string_view::npos : end - begin));
            }
            if (end == std::string_view::npos) {
                break;
            }
            begin = end + 1;
            ++k;
        }
    }
    return {};
}

Sensor columnSensor(const std::string& column, const std::string& unit) noexcept {
    if (unit == "deg/s" || unit == "rad/s") {
        return Sensor::Gyroscope;
    }
    if (unit == "g" || unit == "m/s2") {
        return Sensor::Accelerometer;
    }
    if (unit == "gauss" || unit == "uT") {
        return Sensor::Magnetometer;
    }
    const std::string base(baseName(column));
    if (const Sensor s = sensorOf(base); s != Sensor::Other) {
        return s;
    }
    const std::string lower = lowered(base);
    const auto starts = [&](std::string_view prefix) { return lower.starts_with(prefix); };
    if (starts("gyr") || starts("w_") || starts("omega")) {
        return Sensor::Gyroscope;
    }
    if (starts("acc") || starts("a_")) {
        return Sensor::Accelerometer;
    }
    if (starts("mag")) {
        return Sensor::Magnetometer;
    }
    return Sensor::Other;
}

const char* physicalUnit(Sensor sensor) noexcept {
    switch (sensor) {
    case Sensor::Accelerometer:
        return "g";
    case Sensor::Gyroscope:
        return "deg/s";
    case Sensor::Magnetometer:
        return "gauss";
    case Sensor::Other:
        break;
    }
    return "";
}

double countScale(Sensor sensor, const protocol::ScaleFactors& scale) noexcept {
    switch (sensor) {
    case Sensor::Accelerometer:
        return scale.accelGPerLsb;
    case Sensor::Gyroscope:
        return scale.gyroDpsPerLsb;
    case Sensor::Magnetometer:
        return scale.magGaussPerLsb;
    case Sensor::Other:
        break;
    }
    return 1.0;
}

} // namespace imutester::analysis
