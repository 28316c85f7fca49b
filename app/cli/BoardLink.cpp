#include "BoardLink.h"

#include "io/InputError.h"
#include "recording/RecordingError.h"

#include <chrono>
#include <csignal>
#include <cstdint>
#include <ostream>

namespace imutester::cli {
namespace {

volatile std::sig_atomic_t g_interrupted = 0;

void onInterrupt(int) {
    g_interrupted = 1;
}

} // namespace

void rejectPositional(const ArgParser& args) {
    if (!args.positional().empty()) {
        throw io::InputError("unexpected argument '" + args.positional().front() + "'");
    }
}

std::string requiredValue(const ArgParser& args, const std::string& name, const std::string& what) {
    const auto value = args.value(name);
    if (!value) {
        throw io::InputError("--" + name + " is required (" + what + ")");
    }
    return *value;
}

void readBoardLink(const ArgParser& args, acquisition::SessionSettings& settings) {
    settings.port.port = requiredValue(args, "port", "imutester-cli ports lists them");
    const std::int64_t baud = args.integerOr("baud", 115200);
    if (baud < 50 || baud > 20'000'000) {
        throw io::InputError("--baud: " + std::to_string(baud) + " is not a baud rate");
    }
    settings.port.baud = static_cast<int>(baud);
    const double giveUp = args.positiveNumberOr("give-up", 30.0);
    settings.reconnect.giveUpAfter =
        std::chrono::milliseconds(static_cast<std::int64_t>(giveUp * 1000.0));
}

void catchInterrupts() {
    std::signal(SIGINT, onInterrupt);
    std::signal(SIGTERM, onInterrupt);
}

bool interrupted() {
    return g_interrupted != 0;
}

bool startSession(acquisition::AcquisitionSession& session, const std::string& command,
                  std::ostream& err) {
    try {
        session.start();
    } catch (const recording::RecordingError& e) {
        err << "imutester-cli " << command << ": " << e.what() << '\n';
        return false;
    }
    return true;
}

} // namespace imutester::cli
