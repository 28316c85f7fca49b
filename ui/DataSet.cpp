#include "DataSet.h"

#include "io/InputError.h"

#include <charconv>
#include <cmath>

namespace imutester::ui {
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

} // namespace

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

DataSet makeDataSet(const io::TextTable& table, const ColumnMapping& mapping) {
    if (!(mapping.sampleRateHz > 0.0) || !std::isfinite(mapping.sampleRateHz)) {
        throw io::InputError(table.source + ": the sample rate must be a positive number of Hz");
    }
    DataSet set;
    set.source = table.source;
    set.sampleRateHz = mapping.sampleRateHz;
    set.header = table.header;
    set.isRecording = isImutesterRecording(table);
    set.rows = table.rows;
    for (const std::string& selector : mapping.columns) {
        const std::size_t k = table.indexOf(selector); // throws InputError for unknown names
        Channel c;
        c.name = table.names[k];
        c.sensor = sensorOf(c.name);
        const double scale = set.isRecording ? recordingScale(table, c.sensor) : 0.0;
        if (scale > 0.0 && mapping.physicalUnits) {
            auto values = std::make_shared<std::vector<double>>(table.columns[k]);
            for (double& v : *values) {
                v *= scale;
            }
            c.values = std::move(values);
            c.unit = physicalUnit(c.sensor);
        } else {
            c.values = std::make_shared<const std::vector<double>>(table.columns[k]);
            c.unit = scale > 0.0 ? "counts" : "";
        }
        set.channels.push_back(std::move(c));
    }
    return set;
}

} // namespace imutester::ui
