// imutester-sim: a simulated IMUTester board (GY-80) on a pseudo-terminal, speaking protocol v1.
#include "Version.h"

#include "cli/ArgParser.h"
#include "io/InputError.h"
#include "io/ShortestNumber.h"
#include "protocol/UnitName.h"
#include "sim/Board.h"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

namespace {

using namespace imutester;
using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_stop = 0;

void onSignal(int) {
    g_stop = 1;
}

constexpr std::size_t kMaxPendingBytes = 1 << 20; // the board's output buffer

cli::ArgParser makeParser() {
    return cli::ArgParser(
        "imutester-sim",
        {{"link", true, "PATH", "also make PATH a symbolic link to the pseudo-terminal"},
         {"poll-rate", true, "HZ", "polling rate of the three sensors (default 1000)"},
         {"accel-odr", true, "HZ", "ADXL345 output data rate (default 800)"},
         {"gyro-odr", true, "HZ", "L3G4200D output data rate (default 800)"},
         {"mag-odr", true, "HZ", "HMC5883L output data rate, 0.75 to 75 (default 15)"},
         {"seed", true, "K", "noise seed (default 1)"},
         {"name", true, "UNIT", "the unit name announced in the banner (NAME command)"},
         {"duration", true, "S", "stop after S seconds of simulated time (default: run on)"},
         {"speed", true, "FACTOR", "run simulated time FACTOR times faster (default 1)"},
         {"corrupt", true, "FRACTION", "damage this fraction of data lines (default 0)"},
         {"move-seconds", true, "S", "duration of the moving phase of a pose change (0.5)"},
         {"log", true, "FILE", "write every data line sent, as CSV, to FILE"},
         {"thermal", true, "ITEMS",
          "temperature model: warmup,ambient (or on, off) and key=value settings "
          "(docs/thermal.md); sends T lines"},
         {"no-bias-walk", false, "", "no bias random walk (the only walk is thermal)"},
         {"handle", true, "START:END,...",
          "handle the board from START to END s of device time (a turn to another pose over "
          "the segment, as a hand does; several segments in order, comma-separated)"},
         {"stall-mid-line-after", true, "N",
          "after N data lines send half a line and hang (for crash tests)"},
         {"help", false, "", "show this help"}});
}

// Writes the simulator's own record of what it sent.
class SentLog {
public:
    explicit SentLog(const std::string& path) {
        if (path.empty()) {
            return;
        }
        file_ = std::fopen(path.c_str(), "w");
        if (file_ == nullptr) {
            throw io::InputError(path, 0, 0, std::string("cannot create: ") + std::strerror(errno));
        }
        std::fputs("# imutester-sim log: every data line as sent (before corruption)\n"
                   "seq,t_us,ax,ay,az,gx,gy,gz,mx,my,mz,corrupted\n",
                   file_);
    }
    ~SentLog() {
        if (file_ != nullptr) {
            std::fclose(file_);
        }
    }
    void write(const std::vector<sim::SentSample>& samples) {
        if (file_ == nullptr) {
            return;
        }
        for (const sim::SentSample& s : samples) {
            std::fprintf(file_, "%llu,%llu", static_cast<unsigned long long>(s.seq),
                         static_cast<unsigned long long>(s.tUs));
            for (const std::int32_t c : s.data.counts) {
                std::fprintf(file_, ",%d", c);
            }
            std::fprintf(file_, ",%d\n", s.corrupted ? 1 : 0);
        }
        std::fflush(file_);
    }

private:
    std::FILE* file_ = nullptr;
};

int openMaster(std::string& slavePath) {
    const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) {
        throw std::runtime_error(std::string("cannot create a pseudo-terminal: ") +
                                 std::strerror(errno));
    }
    slavePath = ::ptsname(master);
    // Raw from the start, so nothing the host writes is echoed back before it configures the
    // port; opening and closing the slave once makes the master report POLLHUP until a host
    // opens it.
    const int slave = ::open(slavePath.c_str(), O_RDWR | O_NOCTTY);
    if (slave >= 0) {
        termios tio{};
        if (::tcgetattr(slave, &tio) == 0) {
            ::cfmakeraw(&tio);
            ::tcsetattr(slave, TCSANOW, &tio);
        }
        ::close(slave);
    }
    ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
    return master;
}

// Writes as much of pending as the pseudo-terminal takes now.
void writeSome(int master, std::string& pending) {
    while (!pending.empty()) {
        const ssize_t n = ::write(master, pending.data(), pending.size());
        if (n <= 0) {
            return;
        }
        pending.erase(0, static_cast<std::size_t>(n));
    }
}

// A stretch of device time in which the board is handled (--handle START:END).
struct Handling {
    double startS = 0.0;
    double endS = 0.0;
};

// "START:END[,START:END...]" in seconds of device time: ascending, not overlapping.
std::vector<Handling> parseHandling(const std::vector<std::string>& items, double durationS) {
    std::vector<Handling> out;
    for (const std::string& item : items) {
        const std::size_t colon = item.find(':');
        Handling h;
        std::size_t usedStart = 0;
        std::size_t usedEnd = 0;
        try {
            if (colon == std::string::npos) {
                throw std::invalid_argument(item);
            }
            h.startS = std::stod(item.substr(0, colon), &usedStart);
            h.endS = std::stod(item.substr(colon + 1), &usedEnd);
        } catch (const std::exception&) {
            throw io::InputError("--handle '" + item +
                                 "': expected START:END in seconds of device time, e.g. 10:12.5");
        }
        if (usedStart != colon || usedEnd != item.size() - colon - 1 || !std::isfinite(h.startS) ||
            !std::isfinite(h.endS)) {
            throw io::InputError("--handle '" + item +
                                 "': expected START:END in seconds of device time, e.g. 10:12.5");
        }
        if (h.startS < 0.0 || !(h.endS > h.startS)) {
            throw io::InputError("--handle '" + item +
                                 "': the end must come after the start, both at least 0 s");
        }
        if (!out.empty() && h.startS < out.back().endS) {
            throw io::InputError("--handle '" + item +
                                 "': segments must be in order and not overlap (the one before "
                                 "ends at " +
                                 io::shortestNumber(out.back().endS) + " s)");
        }
        if (durationS > 0.0 && h.startS >= durationS) {
            throw io::InputError("--handle '" + item + "': starts after the end of --duration " +
                                 io::shortestNumber(durationS) + " s");
        }
        out.push_back(h);
    }
    return out;
}

// What the command line asks of the simulator.
struct SimOptions {
    sim::BoardConfig config;
    double speed = 1.0;
    double duration = 0.0;        // s of simulated time; 0: run on
    std::int64_t stallAfter = -1; // data lines before the stall; -1: none
    std::vector<Handling> handling;
    std::string link;
    std::string logPath;
};

SimOptions readOptions(const cli::ArgParser& args) {
    SimOptions o;
    sim::BoardConfig& config = o.config;
    config.pollHz = args.positiveNumberOr("poll-rate", config.pollHz);
    config.accelOdrHz = args.positiveNumberOr("accel-odr", config.accelOdrHz);
    config.gyroOdrHz = args.positiveNumberOr("gyro-odr", config.gyroOdrHz);
    config.magOdrHz = args.positiveNumberOr("mag-odr", config.magOdrHz);
    config.seed = static_cast<std::uint64_t>(args.integerOr("seed", 1));
    config.corruptFraction = args.numberOr("corrupt", 0.0);
    config.moveSeconds = args.numberOr("move-seconds", config.moveSeconds);
    if (args.has("thermal")) {
        if (const std::string problem =
                sim::parseThermalOption(args.valueOr("thermal", ""), config.thermal);
            !problem.empty()) {
            throw io::InputError(problem);
        }
    }
    config.biasWalk = !args.has("no-bias-walk");
    if (config.corruptFraction < 0.0 || config.corruptFraction > 1.0) {
        throw io::InputError("--corrupt must be between 0 and 1");
    }
    if (config.pollHz > 10000.0) {
        throw io::InputError("--poll-rate must be at most 10000 Hz");
    }
    config.name = args.valueOr("name", "");
    if (const std::string problem = protocol::unitNameProblem(config.name);
        !config.name.empty() && !problem.empty()) {
        throw io::InputError("--name '" + config.name + "': " + problem);
    }
    o.speed = args.positiveNumberOr("speed", 1.0);
    o.duration = args.numberOr("duration", 0.0);
    o.stallAfter = args.integerOr("stall-mid-line-after", -1);
    o.handling = parseHandling(args.listOr("handle", {}), o.duration);
    o.link = args.valueOr("link", "");
    o.logPath = args.valueOr("log", "");
    return o;
}

// What the board sends: queued for the host as it takes it, and counted.
struct Output {
    std::string pending;
    std::uint64_t dataLines = 0;
    std::uint64_t dropped = 0; // not sent: no host, or its output buffer full
    bool stalled = false;      // --stall-mid-line-after reached: nothing more is sent
    bool hostOpen = false;
    bool dropping = false; // in an episode of lines not sent (each one's start is told)
};

// Reads what the host wrote and hands each command line to the board.
void readCommands(int master, sim::Board& board, std::string& command, std::string& pending) {
    char input[512];
    const ssize_t n = ::read(master, input, sizeof input);
    for (ssize_t i = 0; i < n; ++i) {
        if (input[i] == '\n' || input[i] == '\r') {
            if (!command.empty()) {
                board.command(command, pending);
            }
            command.clear();
        } else if (command.size() < 256) {
            command += input[i];
        }
    }
}

// Queues the data lines of one step (sent, their samples) for the host, or counts them as
// dropped; at the stall point, the lines up to it and half of the next one.
void queueLines(const std::string& lines, std::vector<sim::SentSample>& sent,
                std::int64_t stallAfter, SentLog& log, Output& out) {
    if (!out.hostOpen || out.pending.size() >= kMaxPendingBytes) {
        if (!out.dropping && !sent.empty()) {
            std::cerr << "imutester-sim: not sending from seq " << sent.front().seq << " (t "
                      << static_cast<double>(sent.front().tUs) * 1e-6
                      << " s): " << (out.hostOpen ? "the host does not read" : "no host") << '\n';
        }
        out.dropping = out.dropping || !sent.empty();
        out.dropped += sent.size();
        return;
    }
    out.dropping = false;
    if (stallAfter >= 0 && out.dataLines + sent.size() > static_cast<std::uint64_t>(stallAfter)) {
        // Keep the first lines up to the stall point, then half of the next one.
        std::size_t keep = 0;
        std::size_t offset = 0;
        const std::size_t wanted = static_cast<std::size_t>(stallAfter) - out.dataLines;
        while (keep < wanted) {
            const std::size_t nl = lines.find('\n', offset);
            offset = nl + 1;
            ++keep;
        }
        const std::size_t nl = lines.find('\n', offset);
        const std::size_t half = offset + (nl - offset) / 2;
        sent.resize(keep);
        out.pending += lines.substr(0, half);
        out.dataLines += keep;
        out.stalled = true;
    } else {
        out.pending += lines;
        out.dataLines += sent.size();
    }
    log.write(sent);
}

// The board on the pseudo-terminal until the duration, a signal or the end of its lines:
// powered up when a host first opens the port, greeting each opening with its banner.
Output serve(int master, sim::Board& board, const SimOptions& o, SentLog& log) {
    const std::uint64_t durationUs =
        o.duration > 0.0 ? static_cast<std::uint64_t>(o.duration * 1e6) : ~std::uint64_t{0};
    Output out;
    bool poweredUp = false;
    Clock::time_point start;
    std::string lines;
    std::string command;
    std::vector<sim::SentSample> sent;
    std::size_t nextHandling = 0; // the next --handle segment
    double pitch = 0.0;           // the pose's pitch of the last handling
    while (g_stop == 0) {
        pollfd p{master, POLLIN, 0};
        ::poll(&p, 1, 1);
        const bool open = (p.revents & POLLHUP) == 0;
        if (open && !out.hostOpen) {
            if (!poweredUp) {
                poweredUp = true;
                start = Clock::now();
            }
            // Like a board that resets when the port opens, it greets with its banner.
            board.appendBanner(out.pending);
        }
        out.hostOpen = open;
        if (out.hostOpen && (p.revents & POLLIN) != 0) {
            readCommands(master, board, command, out.pending);
        }
        if (!poweredUp || out.stalled) {
            if (!out.pending.empty() && out.hostOpen) {
                writeSome(master, out.pending);
            }
            continue;
        }
        const double elapsedUs =
            std::chrono::duration<double, std::micro>(Clock::now() - start).count() * o.speed;
        const std::uint64_t nowUs = static_cast<std::uint64_t>(elapsedUs);
        lines.clear();
        sent.clear();
        const std::uint64_t targetUs = std::min(nowUs, durationUs - 1);
        // A handling due by now begins at its start's poll: the polls before it first.
        while (nextHandling < o.handling.size() &&
               o.handling[nextHandling].startS * 1e6 <= static_cast<double>(targetUs)) {
            const Handling& h = o.handling[nextHandling++];
            const auto startUs = static_cast<std::uint64_t>(std::llround(h.startS * 1e6));
            if (startUs > 0) {
                board.advanceTo(startUs - 1, lines, &sent);
            }
            // Turns to and fro, as tst_motion's handled board does.
            pitch = pitch > 0.0 ? -20.0 : 35.0;
            board.handle({10.0, pitch, 30.0}, h.endS - h.startS);
        }
        board.advanceTo(targetUs, lines, &sent);
        queueLines(lines, sent, o.stallAfter, log, out);
        if (out.hostOpen) {
            writeSome(master, out.pending);
        }
        if (board.nextPollUs() >= durationUs) {
            break;
        }
    }
    return out;
}

// Waits, for at most `limit`, until the host has read what the pseudo-terminal still holds for
// it (the slave's input queue, seen empty for 200 ms; a queue that has not moved for 2 s ends
// the wait): closing the master discards those bytes, which a real board's last lines on the
// wire never are (2913 of 30000 lines were lost so in a CI run whose recorder lagged behind a
// board at 10x). The queue counts only what the kernel's worker has moved from the master's
// side to the slave's: a loaded machine delays that work, and 30 ms of an empty queue were
// probably too short once (110 malformed lines for 111 damaged in a CI run at 10x; not
// reproduced, so the cause is not shown).
void waitForHostToRead(const std::string& slavePath, std::chrono::milliseconds limit) {
    const int slave = ::open(slavePath.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (slave < 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        return;
    }
    const auto until = Clock::now() + limit;
    int emptyChecks = 0;
    int last = -1;
    auto progressAt = Clock::now();
    while (emptyChecks < 20 && Clock::now() < until) {
        int queued = 0;
        if (::ioctl(slave, FIONREAD, &queued) != 0) {
            break;
        }
        if (queued != last) {
            last = queued;
            progressAt = Clock::now();
        } else if (queued > 0 && Clock::now() - progressAt > std::chrono::seconds(2)) {
            // A host that no longer reads (or has gone: our own descriptor hides that). 500 ms
            // was shorter than a loaded sanitizer build's recorder could pause.
            break;
        }
        emptyChecks = queued > 0 ? 0 : emptyChecks + 1;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ::close(slave);
}

int run(int argc, char** argv) {
    cli::ArgParser args = makeParser();
    args.parse(std::vector<std::string>(argv + 1, argv + argc));
    if (args.has("help")) {
        std::cout << "Usage: imutester-sim [OPTIONS]\n\nA simulated IMUTester board "
                     "(GY-80: ADXL345, L3G4200D, HMC5883L) on a pseudo-terminal,\nspeaking "
                     "IMUTester line protocol v1 (docs/protocol.md). Simulated time starts when "
                     "a\nhost first opens the port.\n\n"
                  << args.usage();
        return 0;
    }
    if (!args.positional().empty()) {
        throw io::InputError("unexpected argument '" + args.positional().front() + "'");
    }
    const SimOptions o = readOptions(args);
    SentLog log(o.logPath);
    sim::Board board(o.config);

    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    std::signal(SIGPIPE, SIG_IGN);
    std::string slavePath;
    const int master = openMaster(slavePath);
    if (!o.link.empty()) {
        ::unlink(o.link.c_str());
        if (::symlink(slavePath.c_str(), o.link.c_str()) != 0) {
            throw std::runtime_error("cannot create link " + o.link + ": " + std::strerror(errno));
        }
    }
    std::cout << slavePath << std::endl;

    Output out = serve(master, board, o, log);
    // Let the host read what is still queued (up to the output buffer's 1 MiB: two seconds of a
    // 1 kHz board at 10x), for at most ten seconds of a host that lags.
    const auto drainUntil = Clock::now() + std::chrono::seconds(10);
    while (!out.pending.empty() && out.hostOpen && Clock::now() < drainUntil) {
        writeSome(master, out.pending);
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        pollfd p{master, POLLIN, 0};
        ::poll(&p, 1, 0);
        out.hostOpen = (p.revents & POLLHUP) == 0; // the host gone: nobody to drain for
    }
    pollfd p{master, POLLIN, 0};
    ::poll(&p, 1, 0);
    out.hostOpen = out.hostOpen && (p.revents & POLLHUP) == 0;
    if (out.hostOpen) {
        waitForHostToRead(slavePath, std::chrono::seconds(10));
    }
    std::cerr << "imutester-sim: " << out.dataLines << " data lines sent, " << out.dropped
              << " not sent (no host or output buffer full)\n";
    if (!o.link.empty()) {
        ::unlink(o.link.c_str());
    }
    ::close(master);
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    try {
        return run(argc, argv);
    } catch (const io::InputError& e) {
        std::cerr << "imutester-sim: " << e.what() << '\n';
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "imutester-sim: " << e.what() << '\n';
        return 1;
    }
}
