#pragma once

#include "cli/ArgParser.h"
#include "io/TextTable.h"

#include <optional>
#include <span>
#include <string>
#include <vector>

namespace imutester::cli {

// The axes of one sensor read from a text file or recording for `repeats` and `dedup`, with the
// device's sample counter and timestamps where the file has them.
struct SensorTable {
    io::TextTable table;               // every column of the file
    std::vector<std::size_t> axes;     // indices into table.columns of the sensor's axes
    std::optional<std::size_t> seq;    // column "seq", if present
    std::optional<std::size_t> timeUs; // column "t_us", if present
    // The board's fresh flags of this sensor (column fresh_a, fresh_g or fresh_m, when every
    // axis is one sensor's: ax.., gx.., mx..), if the file has them.
    std::optional<std::size_t> fresh;
    std::vector<double> timesS; // t_us in seconds, or empty
    double pollingPeriod = 1.0; // tau0, seconds
    std::string periodSource;   // "--rate", "--tau0", "timestamps", "header", "default"

    [[nodiscard]] std::vector<std::span<const double>> axisSpans() const;
    [[nodiscard]] std::vector<std::string> axisNames() const;
};

// Loads FILE with the axes of --columns (default: every column except seq, t_us and the fresh
// flags) and the
// polling period from --rate / --tau0, else the device timestamps, else the header, else 1 s.
// Throws io::InputError naming the file for a missing column, fewer than two samples, or
// timestamps that do not increase.
[[nodiscard]] SensorTable loadSensorTable(const std::string& path, const ArgParser& args);

} // namespace imutester::cli
