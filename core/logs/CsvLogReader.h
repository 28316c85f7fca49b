#pragma once

#include "logs/ByteSource.h"
#include "logs/LogTable.h"

#include <optional>
#include <string_view>

namespace imutester::logs {

// How the unit of a CSV log's timestamps was decided, for the user to see.
struct CsvTimeUnit {
    TimeUnit unit = TimeUnit::Seconds;
    std::string how; // "header [ns]", "spacing (median 5e6 -> 200 Hz)", "--time-unit", ...
};

// EuRoC/TUM-VI CSV ("#timestamp [ns],w_RS_S_x [rad s^-1],...") and any delimited text whose
// first column (or the column named timestamp/time) holds times in ns, us, ms or s: the unit
// from the header ("[ns]", "_ns", "(ms)", ...), else from the values (epoch magnitude, else
// the spacing that gives a rate between 5 Hz and 5 kHz), unless unit overrides it. Timestamps are
// parsed exactly (decimal digits, not through a double). Returns one table; contents() of the
// same file lists it as one topic named "csv". Throws io::InputError naming line and column for
// a cell that is not a number; a last line cut short is dropped with a warning.
// stream, when given, picks stream->columns (by field or axis name, in that order; all when
// empty; an unknown one throws, naming the columns) and, when stream->rows is set, hands their
// values to it row by row (the row's time as 0: the unit is decided at the end), the table then
// holding those columns' info and the time but no values.
[[nodiscard]] LogTable readTimestampCsv(ByteSource& source, std::optional<TimeUnit> unit,
                                        CsvTimeUnit* decided = nullptr,
                                        const ReadOptions* stream = nullptr);

// Whether the text begins like a timestamped CSV log (first header cell names a timestamp,
// EuRoC "#timestamp"), and is not an IMUTester recording.
[[nodiscard]] bool looksLikeTimestampCsv(std::string_view head) noexcept;

} // namespace imutester::logs
