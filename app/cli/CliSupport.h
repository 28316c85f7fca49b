#pragma once

#include "allan/LargePageAllocator.h"

#include "cli/ArgParser.h"
#include "io/TextTable.h"
#include "store/TableImport.h"

#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

namespace imutester::cli {

// Sample period from --rate HZ or --tau0 S (exclusive), else from a recording's header, else
// fallback. Throws io::InputError for a bad or conflicting value.
[[nodiscard]] double samplePeriod(const ArgParser& args, const io::TextTable* table,
                                  double fallback = 1.0);

// Writes text to --output PATH when given, else to out. Throws std::runtime_error when the file
// cannot be written.
void emit(const ArgParser& args, std::ostream& out, const std::string& text);

// "--help" handling shared by the commands: prints usage and returns true when asked for.
bool printHelpIfAsked(const ArgParser& args, const std::string& synopsis, std::ostream& out);

// Opens a data file through the store importer (store::importTable: parsed once, in parallel,
// with io::loadTextTable's messages). Files from 16 MiB on are cached in the default cache
// folder, so opening them again is immediate; smaller ones leave nothing on disk. A log
// (logs::isLogFile: ULog, ROS bag, MCAP, rosbag2, timestamped CSV) is read by core/logs with
// the command's --topic, --time-unit and column options (LogImport.h).
[[nodiscard]] store::ImportedTable importFile(const std::string& path,
                                              const ArgParser* args = nullptr);

// One column of an imported table, as doubles.
// In large pages and not zeroed first: a 30-million-row column costs its copy, not a memset and
// 60000 page faults before it.
[[nodiscard]] allan::LargeVector readColumn(const store::ImportedTable& table, std::size_t column);

// Prints the loader's warnings (a truncated last row, ...) to err, one line each.
void reportWarnings(const io::TextTable& table, std::ostream& err);

} // namespace imutester::cli
