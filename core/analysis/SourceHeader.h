#pragma once

#include "io/TextTable.h"
#include "noise/NoiseUnits.h"
#include "protocol/ScaleFactors.h"
#include "store/SampleStore.h"

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

// What a source's header and columns say about its channels: the one place that reads a file's
// '#' lines and column names for rates, scales, units and sensors (the window, every command
// and the procedure ask here).
namespace imutester::analysis {

using noise::Sensor;

// A sample rate and where it came from ("header poll_hz", "time column t", "--rate", ...).
struct SourceRate {
    double hz = 0.0;
    std::string origin;
};

// Samples missing between rows that the analysis treats as consecutive (docs/formats.md,
// "Timing quality"): a recording's and a log's gap lines, or the gaps of a time column.
struct SourceGaps {
    std::size_t gaps = 0;
    double missingSamples = 0.0;
};

// A column that holds each row's time, and the factor from its values to seconds.
struct TimeColumn {
    std::size_t column = 0; // among the table's loaded columns (names)
    double toSeconds = 1.0;
    std::string unit = "s";       // "s", "ms", "us" or "ns"
    bool unitFromSpacing = false; // a header-less column: its unit guessed from its spacing
};

// The factor to seconds of a time unit ("s", "ms", "us", "ns"); 0 for another text.
[[nodiscard]] double timeUnitToSeconds(std::string_view unit) noexcept;
// The unit of an unnamed time column from its first value and median interval: the first of
// the unit its first value suggests for an epoch time (s from 1e8, ms from 1e11, us from 1e14,
// ns from 1e17), s, ms, us and ns that puts the rate between 2 Hz and 10 kHz (an IMU's); "s"
// when none does.
[[nodiscard]] std::string timeUnitFromSpacing(double first, double medianInterval);

// True when the table is an IMUTester recording (its first header line says so).
[[nodiscard]] bool isImutesterRecording(const io::TextTable& table);
// The rate a file's header states: the first of poll_hz, rate_hz, poll_rate_hz and
// sample_rate_hz that it has. Throws io::InputError naming the file and key for a value that is
// not a positive number.
[[nodiscard]] std::optional<SourceRate> headerRate(const io::TextTable& table);
// The column that times the rows: a column named as a time (t, time, timestamp, t_s, t_us,
// time_ms, ...), or the first of a header-less file of two or more columns when its values
// increase; its unit from its name (seconds when the name gives none), for the header-less
// file's from its spacing (timeUnitFromSpacing).
[[nodiscard]] std::optional<TimeColumn> timeColumn(const io::TextTable& table,
                                                   const store::SampleStore& store);
// The rate of a time column (one over its median interval, as logs::analyseTiming) and its gaps
// (intervals over 1.5 median). Nullopt when the column does not increase.
struct TimeColumnTiming {
    SourceRate rate;
    SourceGaps gaps;
};
[[nodiscard]] std::optional<TimeColumnTiming>
timeColumnTiming(const io::TextTable& table, const store::SampleStore& store, TimeColumn time);
// The gaps a source's annotations mark ("gap: after seq 499, 10 samples missing ...").
[[nodiscard]] SourceGaps annotatedGaps(const io::TextTable& table);

// Physical value of one raw count of a column (per-column scale_<name>, else the sensor's LSB
// size for a board axis, from the header); 0 when the header gives none.
[[nodiscard]] double headerScale(const io::TextTable& table, const std::string& column);
// The header key that headerScale reads for a column: scale_<name> when the header has it, else
// the sensor's (gyro_scale_dps_per_lsb, ...); "" for a column of no board sensor.
[[nodiscard]] std::string headerScaleKey(const io::TextTable& table, const std::string& column);
// The sensor and physical unit a recording column name stands for (ax..mz).
[[nodiscard]] Sensor sensorOf(const std::string& column) noexcept;
// A unit as written in files ("rad s^-1", "°/s", "m/s^2", "µT", "dps") in the noise module's
// names where it is one of them ("rad/s", "deg/s", "m/s2", "uT", "g", "gauss"), "counts" for
// raw counts, else the text itself (trimmed).
[[nodiscard]] std::string normaliseUnit(std::string_view text);
// A unit the noise module does not name as the one it does and the factor to it: "mg" is
// (g, 1e-3), "mG" (gauss, 1e-3), "nT" (uT, 1e-3), "mT" (uT, 1e3), "T" (uT, 1e6), "mrad/s"
// (rad/s, 1e-3), "mdeg/s" (deg/s, 1e-3); any other unit is itself with factor 1.
struct UnitConversion {
    std::string unit;
    double factor = 1.0;
};
[[nodiscard]] UnitConversion knownUnit(const std::string& unit);
// The unit of column index of a file (columns: its names from the header row, header: its '#'
// lines without the '#'): from the name ("w_RS_S_x [rad s^-1]", "gx (deg/s)"), else from a
// header line ("units: deg/s" for every column or one per column, comma-separated;
// "<name>_unit: g", "unit_<name>: g"); "" when nothing says.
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
