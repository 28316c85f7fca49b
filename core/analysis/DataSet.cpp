#include "DataSet.h"

#include "io/InputError.h"

#include <algorithm>
#include <charconv>
#include <cmath>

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

// Physical value of one raw count of column, from a recording's header (0 when not a sensor).
double recordingScale(const io::TextTable& table, Sensor sensor) {
    const char* key = nullptr;
    switch (sensor) {
    case Sensor::Accelerometer:
        key = "accel_scale_g_per_lsb";
        break;
    case Sensor::Gyroscope:
        key = "gyro_scale_dps_per_lsb";
        break;
    case Sensor::Magnetometer:
        key = "mag_scale_gauss_per_lsb";
        break;
    case Sensor::Other:
        return 0.0;
    }
    const std::optional<double> scale = parseNumber(table.headerValue(key));
    return scale && *scale > 0.0 ? *scale : 0.0;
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

} // namespace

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

const Channel* DataSet::channel(const std::string& name) const noexcept {
    for (const Channel& c : channels) {
        if (c.name == name) {
            return &c;
        }
    }
    return nullptr;
}

bool isImutesterRecording(const io::TextTable& table) {
    return !table.header.empty() &&
           table.header.front().find("IMUTester recording") != std::string::npos;
}

std::optional<double> headerSampleRate(const io::TextTable& table) {
    for (const char* key : {"poll_hz", "rate_hz", "poll_rate_hz", "sample_rate_hz"}) {
        const std::optional<double> rate = parseNumber(table.headerValue(key));
        if (rate && *rate > 0.0) {
            return rate;
        }
    }
    return std::nullopt;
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

ColumnMapping defaultMapping(const io::TextTable& table) {
    ColumnMapping mapping;
    mapping.sampleRateHz = headerSampleRate(table).value_or(1.0);
    // The device's counter and clock are not measurements (kept when there is nothing else).
    for (const std::string& name : table.fileColumns) {
        if (!io::isCounterOrClock(name)) {
            mapping.columns.push_back(name);
        }
    }
    if (mapping.columns.empty()) {
        mapping.columns = table.fileColumns;
    }
    return mapping;
}

namespace {

// Names and describes the channel of the table's loaded column k under mapping; returns the
// factor from stored values to the channel's unit (1 when the values are that unit already).
double describeChannel(const io::TextTable& table, const ColumnMapping& mapping, bool isRecording,
                       std::size_t k, Channel& c) {
    c.name = table.names[k];
    c.sensor = sensorOf(c.name);
    const double scale = isRecording ? recordingScale(table, c.sensor) : 0.0;
    if (scale <= 0.0) {
        // Not a board's raw counts: what the user said, else what the name and header say.
        const auto given = std::find_if(mapping.kinds.begin(), mapping.kinds.end(),
                                        [&](const auto& kind) { return kind.column == c.name; });
        if (given != mapping.kinds.end()) {
            c.unit = given->unit;
            c.sensor = given->sensor;
        } else {
            const auto file = std::find(table.fileColumns.begin(), table.fileColumns.end(), c.name);
            c.unit = columnUnit(table.header, table.fileColumns,
                                static_cast<std::size_t>(file - table.fileColumns.begin()));
            c.sensor = columnSensor(c.name, c.unit);
        }
        return 1.0;
    }
    if (mapping.physicalUnits) {
        c.unit = physicalUnit(c.sensor);
        return scale;
    }
    c.unit = "counts";
    return 1.0;
}

DataSet dataSetFrame(const io::TextTable& table, const ColumnMapping& mapping) {
    if (!(mapping.sampleRateHz > 0.0) || !std::isfinite(mapping.sampleRateHz)) {
        throw io::InputError(table.source + ": the sample rate must be a positive number of Hz");
    }
    DataSet set;
    set.source = table.source;
    set.sampleRateHz = mapping.sampleRateHz;
    set.header = table.header;
    set.isRecording = isImutesterRecording(table);
    set.rows = table.rows;
    return set;
}

} // namespace

DataSet makeDataSet(const io::TextTable& table, const ColumnMapping& mapping) {
    DataSet set = dataSetFrame(table, mapping);
    for (const std::string& selector : mapping.columns) {
        const std::size_t k = table.indexOf(selector); // throws InputError for unknown names
        Channel c;
        const double scale = describeChannel(table, mapping, set.isRecording, k, c);
        if (scale != 1.0) {
            auto values = std::make_shared<std::vector<double>>(table.columns[k]);
            for (double& v : *values) {
                v *= scale;
            }
            c.values = std::move(values);
        } else {
            c.values = std::make_shared<const std::vector<double>>(table.columns[k]);
        }
        set.channels.push_back(std::move(c));
    }
    return set;
}

DataSet makeDataSet(const store::ImportedTable& imported, const ColumnMapping& mapping) {
    const io::TextTable& table = imported.table;
    DataSet set = dataSetFrame(table, mapping);
    for (const std::string& selector : mapping.columns) {
        const std::size_t k = table.indexOf(selector); // throws InputError for unknown names
        Channel c;
        c.scale = describeChannel(table, mapping, set.isRecording, k, c);
        c.store = imported.store;
        c.column = imported.store->columnIndex(table.names[k]);
        if (c.column < 0) {
            throw io::InputError(table.source + ": column '" + table.names[k] +
                                 "' is not in its store");
        }
        set.channels.push_back(std::move(c));
    }
    return set;
}

} // namespace imutester::analysis
