#pragma once
// What the commands that talk to a board (record, procedure) share: the link's options, the
// required ones, Ctrl-C, and starting the session.

#include "acquisition/AcquisitionSession.h"
#include "cli/ArgParser.h"

#include <iosfwd>
#include <string>

namespace imutester::cli {

// Throws io::InputError when a positional argument was given to a command that takes none.
void rejectPositional(const ArgParser& args);

// The value of --NAME; throws io::InputError "--NAME is required (what)" when it is missing.
[[nodiscard]] std::string requiredValue(const ArgParser& args, const std::string& name,
                                        const std::string& what);

// Reads --port (required), --baud (default 115200) and --give-up S (default 30) into settings.
// Throws io::InputError when --port is missing or a value is off.
void readBoardLink(const ArgParser& args, acquisition::SessionSettings& settings);

// From here on Ctrl-C and SIGTERM set a flag instead of ending the process, so that the
// recording is closed whole; interrupted() reads the flag.
void catchInterrupts();
[[nodiscard]] bool interrupted();

// Starts the session. When its recording cannot be created, prints "imutester-cli COMMAND: why"
// to err and returns false.
[[nodiscard]] bool startSession(acquisition::AcquisitionSession& session,
                                const std::string& command, std::ostream& err);

} // namespace imutester::cli
