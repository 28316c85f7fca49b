#pragma once

#include "io/TextTable.h"
#include "noise/NoiseUnits.h"
#include "protocol/ScaleFactors.h"
#include "store/SampleStore.h"
#include "store/TableImport.h"

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace imutester::analysis {

using noise::Sensor;

// One named column of samples as the views show it.
struct Channel {
    std::string name; // as in the file ("gx"), or "|B|"
    std::string unit; // "deg/s", "g", "gauss", "counts" or empty
    Sensor sensor = Sensor::Other;
    // The samples, in physical units: in memory (values), or in a store column (a big file:
    // store, column, and the scale from stored values to physical units).
    std::shared_ptr<const std::vector<double>> values;
    std::shared_ptr<const store::SampleStore> store;
    int column = -1;
    double scale = 1.0;
};

// How to read a table: which columns are channels, at which rate, in which units.
struct ColumnMapping {
    std::vector<std::string> columns; // names from the file's header row (or 1-based numbers)
    double sampleRateHz = 1.0;
    bool physicalUnits = true; // recordings: scale raw counts by the header's factors
    // What the user said a column is (the mapping dialog), by column name; a column not named
    // here gets what its name and the file's header say (columnUnit, columnSensor).
    struct ColumnKind {
        std::string column;
        std::string unit; // as columnUnit normalises it; "" for none
        Sensor sensor = Sensor::Other;
    };
    std::vector<ColumnKind> kinds{};
};

// Samples loaded from a file (or copied out of a live session), immutable once built.
struct DataSet {
    std::string source;
    double sampleRateHz = 1.0;
    std::vector<Channel> channels;
    std::vector<std::string> header; // the file's '#' lines
    bool isRecording = false;        // an IMUTester recording (raw counts, scale in the header)
    std::size_t rows = 0;

    [[nodiscard]] double tau0() const noexcept { return 1.0 / sampleRateHz; }
    [[nodiscard]] const Channel* channel(const std::string& name) const noexcept;
};

// True when the table is an IMUTester recording (its first header line says so).
[[nodiscard]] bool isImutesterRecording(const io::TextTable& table);
// The rate a file's header states (poll_hz, rate_hz, ...), if any.
[[nodiscard]] std::optional<double> headerSampleRate(const io::TextTable& table);
// What the column-mapping dialog proposes: the sensor axes of a recording at its polling rate,
// or every column of another file at the header's rate (1 Hz when none).
[[nodiscard]] ColumnMapping defaultMapping(const io::TextTable& table);
// The channels of table selected by mapping. Throws io::InputError for an unknown column or a
// rate that is not positive.
[[nodiscard]] DataSet makeDataSet(const io::TextTable& table, const ColumnMapping& mapping);
// The same channels of a file imported into a store: the values stay in the store
// (Channel::store, column and scale), so a file of any size costs no memory here.
[[nodiscard]] DataSet makeDataSet(const store::ImportedTable& imported,
                                  const ColumnMapping& mapping);
// The sensor and physical unit a recording column name stands for.
[[nodiscard]] Sensor sensorOf(const std::string& column) noexcept;
// A unit as written in files ("rad s^-1", "°/s", "m/s^2", "µT", "dps") in the noise module's
// names where it is one of them ("rad/s", "deg/s", "m/s2", "uT", "g", "gauss"), "counts" for
// raw counts, else the text itself (trimmed).
[[nodiscard]] std::string normaliseUnit(std::string_view text);
// The unit of column index of a file (columns: its names from the header row, header: its '#'
// lines without the '#'): from the name ("w_RS_S_x [rad s^-1]", "gx (deg/s)"), else from a
// header line ("units: deg/s" for every column or one per column, comma-separated;
// "<name>_unit: g"); "" when nothing says. Independent of how the table was loaded.
[[nodiscard]] std::string columnUnit(const std::vector<std::string>& header,
                                     const std::vector<std::string>& columns, std::size_t index);
// The sensor a column stands for: by its unit when that is a rate unit of a sensor, else by its
// name (ax..mz, acc_*, gyro_*, mag_*, and EuRoC's a_RS_S_* and w_RS_S_*); Other otherwise.
[[nodiscard]] Sensor columnSensor(const std::string& column, const std::string& unit) noexcept;
// The unit of a sensor's values once scaled: "g", "deg/s", "gauss"; "" for Other.
[[nodiscard]] const char* physicalUnit(Sensor sensor) noexcept;
// The physical value of one raw count of a sensor's axes on the board (1 for Other).
[[nodiscard]] double countScale(Sensor sensor, const protocol::ScaleFactors& scale) noexcept;

} // namespace imutester::analysis
