#include "DataSet.h"

#include "io/InputError.h"

#include <algorithm>
#include <cmath>

namespace imutester::analysis {

const Channel* DataSet::channel(const std::string& name) const noexcept {
    for (const Channel& c : channels) {
        if (c.name == name) {
            return &c;
        }
    }
    return nullptr;
}

namespace {

// The measurement columns of a table: not the device's counter or clock, nor the time column
// (every column when nothing else is left).
std::vector<std::string> measurementColumns(const io::TextTable& table,
                                            const std::optional<TimeColumn>& time) {
    std::vector<std::string> columns;
    for (const std::string& name : table.fileColumns) {
        const bool isTime = time && table.names.at(time->column) == name;
        if (!io::isCounterOrClock(name) && !isTime) {
            columns.push_back(name);
        }
    }
    if (columns.empty()) {
        columns = table.fileColumns;
    }
    return columns;
}

} // namespace

ColumnMapping defaultMapping(const io::TextTable& table) {
    ColumnMapping mapping;
    if (const std::optional<SourceRate> rate = headerRate(table)) {
        mapping.sampleRateHz = rate->hz;
        mapping.rateOrigin = rate->origin;
    }
    mapping.columns = measurementColumns(table, std::nullopt);
    return mapping;
}

ColumnMapping defaultMapping(const store::ImportedTable& imported) {
    const io::TextTable& table = imported.table;
    ColumnMapping mapping = defaultMapping(table);
    const std::optional<TimeColumn> time = timeColumn(table, *imported.store);
    mapping.columns = measurementColumns(table, time);
    if (mapping.sampleRateHz > 0.0 || !time) {
        return mapping;
    }
    if (const std::optional<TimeColumnTiming> timing =
            timeColumnTiming(table, *imported.store, *time)) {
        mapping.sampleRateHz = timing->rate.hz;
        mapping.rateOrigin = timing->rate.origin;
        mapping.timeGaps = timing->gaps;
    }
    return mapping;
}

namespace {

// Names and describes the channel of the table's loaded column k under mapping; returns the
// factor from stored values to the channel's unit (1 when the values are that unit already).
// The user's word (mapping.kinds) wins over the header's, which wins over the column's name.
double describeChannel(const io::TextTable& table, const ColumnMapping& mapping, std::size_t k,
                       Channel& c) {
    c.name = table.names[k];
    c.sensor = sensorOf(c.name);
    const auto given = std::find_if(mapping.kinds.begin(), mapping.kinds.end(),
                                    [&](const auto& kind) { return kind.column == c.name; });
    const double headerFactor = headerScale(table, c.name);
    const std::string headerKey = headerScaleKey(table, c.name);
    if (given != mapping.kinds.end() && (given->scale > 0.0 || headerFactor <= 0.0)) {
        c.unit = given->unit;
        c.sensor = given->sensor;
        c.unitOrigin = given->origin;
        c.scaleOrigin = given->scale > 0.0 ? given->origin : "none";
        return given->scale > 0.0 ? given->scale : 1.0;
    }
    if (headerFactor <= 0.0) {
        // Not a board's raw counts: what the name and header say.
        const auto file = std::find(table.fileColumns.begin(), table.fileColumns.end(), c.name);
        c.unit = columnUnit(table.header, table.fileColumns,
                            static_cast<std::size_t>(file - table.fileColumns.begin()));
        c.sensor = columnSensor(c.name, c.unit);
        c.unitOrigin = c.unit.empty() ? "none" : "file";
        c.scaleOrigin = "none";
        return 1.0;
    }
    if (given != mapping.kinds.end()) {
        // The header scales counts to the sensor's physical unit: another unit needs a scale.
        const noise::Sensor sensor = given->sensor != Sensor::Other ? given->sensor : c.sensor;
        if (!given->unit.empty() && given->unit != physicalUnit(sensor)) {
            throw io::InputError(
                table.source, 0, 0,
                "header " + headerKey + " scales counts to " + physicalUnit(sensor) + ": drop " +
                    (given->origin.empty() ? "the unit" : given->origin) + " or give a scale");
        }
        c.sensor = sensor;
    }
    if (mapping.physicalUnits) {
        c.unit = physicalUnit(c.sensor);
        c.unitOrigin = "header " + headerKey;
        c.scaleOrigin = "header " + headerKey;
        return headerFactor;
    }
    c.unit = "counts";
    c.unitOrigin = "raw counts";
    c.scaleOrigin = "none";
    return 1.0;
}

DataSet dataSetFrame(const io::TextTable& table, const ColumnMapping& mapping) {
    if (!(mapping.sampleRateHz > 0.0) || !std::isfinite(mapping.sampleRateHz)) {
        throw io::InputError(table.source + ": the sample rate must be a positive number of Hz");
    }
    DataSet set;
    set.source = table.source;
    set.sampleRateHz = mapping.sampleRateHz;
    set.rateOrigin = mapping.rateOrigin;
    set.header = table.header;
    set.isRecording = isImutesterRecording(table);
    set.rows = table.rows;
    set.gaps = annotatedGaps(table);
    return set;
}

} // namespace

DataSet makeDataSet(const io::TextTable& table, const ColumnMapping& mapping) {
    DataSet set = dataSetFrame(table, mapping);
    for (const std::string& selector : mapping.columns) {
        const std::size_t k = table.indexOf(selector); // throws InputError for unknown names
        Channel c;
        const double scale = describeChannel(table, mapping, k, c);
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
    if (set.gaps.gaps == 0) {
        set.gaps = mapping.timeGaps; // no gap lines: the time column's, if the rate is its
    }
    for (const std::string& selector : mapping.columns) {
        const std::size_t k = table.indexOf(selector); // throws InputError for unknown names
        Channel c;
        c.scale = describeChannel(table, mapping, k, c);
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
