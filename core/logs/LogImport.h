#pragma once

#include "io/TextTable.h"
#include "logs/LogTable.h"
#include "logs/TimingQuality.h"

#include <string>
#include <vector>

namespace imutester::logs {

// A log's topic as the analyses see a file (the CLI's commands and the window alike).
struct LogImport {
    LogTable log;         // the topic as read and repaired; its columns moved into table
    TimingQuality timing; // measured before the repair (repairTiming)
    // Columns filled, one per selected field, named as selected (or by axis name, else field
    // name): sorted by time and duplicated timestamps dropped (said in the warnings, with every
    // other timing finding), gaps as annotations, the format, topic, units (unit_<name>) and the
    // rate of the timestamps (rate_hz) as header lines.
    io::TextTable table;
};

// Reads read.topic (default: the proposed IMU topic) of the log at path, read.columns (default:
// the topic's axes). withTimeUs adds the timestamps as a last column t_us (microseconds since
// the first sample), for the analyses that read a recording's device clock (repeats, dedup).
// Throws io::InputError as readTopic does.
[[nodiscard]] LogImport loadLog(const std::string& path, const ReadOptions& read,
                                bool withTimeUs = false);

// The names loadLog gives the picked columns (one per selected field): as selected, else the
// axis, else the field's name.
[[nodiscard]] std::vector<std::string> columnNames(const std::vector<LogColumn>& picked,
                                                   const ReadOptions& read);

// A number as loadLog's header lines and warnings give it, "%.17g": it reads back exactly.
[[nodiscard]] std::string numberText(double v);

// The table part of loadLog for a topic read (r.log, its columns moved into r.table.columns
// when it has them) and its timing measured (r.timing).
void describeLog(LogImport& r, const std::string& path, const ReadOptions& read,
                 bool withTimeUs = false);

} // namespace imutester::logs
