#pragma once

#include "cli/ArgParser.h"
#include "io/TextTable.h"
#include "logs/LogImport.h"
#include "store/TableImport.h"

#include <string>

namespace imutester::cli {

// Options every command that reads a log (core/logs) accepts.
[[nodiscard]] std::vector<OptionSpec> logOptions();

// A log's topic as the analysis commands see a file (logs::loadLog): --topic (default: the
// proposed IMU topic), the columns of --column/--columns/--accel-column by field or axis name
// (default: the topic's axes), --time-unit for a CSV log.
using logs::LogImport;

// withTimeUs adds the timestamps as a last column t_us (microseconds since the first sample),
// for the commands that read a recording's device clock (repeats, dedup).
[[nodiscard]] LogImport loadLog(const std::string& path, const ArgParser& args,
                                bool withTimeUs = false);

// The selection those options make.
[[nodiscard]] logs::ReadOptions readOptions(const ArgParser& args);

// The same in a store (logstore::importLog: one streaming pass, cached as options say), for the
// commands that read through store::ImportedTable.
[[nodiscard]] store::ImportedTable importLog(const std::string& path, const ArgParser& args,
                                             const store::ImportOptions& options);

} // namespace imutester::cli
