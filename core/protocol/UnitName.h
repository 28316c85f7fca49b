#pragma once
// A board's unit name (issue 24): what a bench of boards knows each board by, in the banner
// (`name=<unit>`), the recording's header (`# unit: <unit>`) and its file name.

#include <string>
#include <string_view>

namespace imutester::protocol {

// The longest name the board keeps (docs/protocol.md, "Unit name").
inline constexpr std::size_t kMaxUnitNameLength = 16;

// Why name is not a unit name (empty, too long, a character outside [A-Za-z0-9._-]), in words
// for an ERR reply or an error line; empty when it is one.
[[nodiscard]] std::string unitNameProblem(std::string_view name);

// A name for a board that announces none, stable across sessions: the port's base name
// ("/dev/ttyUSB0" -> "ttyUSB0") and, where the OS gives one, its USB serial number
// ("ttyUSB0-A50285BI"); characters outside [A-Za-z0-9._-] become '_'. Not limited to 16.
[[nodiscard]] std::string fallbackUnitName(std::string_view port, std::string_view usbSerial);

// The recording's file name for a unit and a start time stamp: "<unit>-<yyyyMMdd-HHmmss>.csv".
[[nodiscard]] std::string recordingFileName(std::string_view unit, std::string_view stamp);

} // namespace imutester::protocol
