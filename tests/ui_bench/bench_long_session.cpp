// Benchmark of long sessions (issue 12), on the real window offscreen; never a test.
//   bench_long_session live [--hours H] [--speed S] [--rate HZ] [--folder DIR] [--format json]
//     The in-process simulated board (nine axes at HZ, S times real time) into MainWindow for H
//     simulated hours: resident memory, store and CSV size every simulated hour, the worst gap
//     of a 10 ms timer on the GUI thread (how long it was blocked), and at the end whether every
//     row arrived (the device sequence in the store, the session's counters).
//   bench_long_session open FILE [--cache DIR] [--format json]
//     Opens FILE in the window with its nine axes: time until the file is opened, until all nine
//     Allan curves are on screen, peak resident memory (VmHWM, mapped file pages included), then
//     the same again from the cache.
//   bench_long_session export FILE OUT [--cache DIR] [--format json]
//     Opens FILE with its nine axes, then exports the whole time series to OUT as the window's
//     File > Export Time Series does: wall time, MB/s, resident memory before and at the end
//     (VmRSS, VmHWM) and the worst gap of the GUI thread's 10 ms timer while it runs.
//   bench_long_session bench [--boards N] [--hours H] [--speed S] [--rate HZ] [--sims]
//                            [--folder DIR] [--shot PNG]
//     N boards on the window's board bench (issue 24 item 2), board 1 shown in the views, for H
//     hours of the boards' time: resident memory every tenth of the run, the worst gap of the GUI
//     thread's 10 ms timer, the process's CPU time over the wall time (percent of one core), and
//     at the end, for every board, whether every row is in its CSV and its store (the device
//     sequence in the store without a hole, the CSV's rows as the session counted them, no
//     gap). --sims: the boards are imutester-sim processes on pseudo-terminals at real time
//     (their simulation is not this process's CPU); else in-process simulated boards, S times
//     real time.
//   The GUI thread's gaps are given twice: wall time, and the GUI thread's own CPU time over the
//   same gap (CLOCK_THREAD_CPUTIME_ID): on a shared machine the first measures the load as well,
//   the second only the window's work.
//   IMUTESTER_SLOW_EVENTS_MS=T prints each GUI-thread event that took more than T ms of the GUI
//   thread's CPU (or 4 T of wall time), with both, and at the end the events' CPU by receiver and
//   type (count, total, worst).
#include "AllanView.h"
#include "BenchBoard.h"
#include "BoardBench.h"
#include "BoardBenchPanel.h"
#include "MainWindow.h"

#include "serial/SimulatedTransport.h"
#include "store/SampleStore.h"
#include "store/TableImport.h"

#include <QApplication>
#include <QDockWidget>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QProcess>
#include <QStandardPaths>
#include <QTableView>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <sys/resource.h>

using namespace imutester;

namespace {

// A /proc/self/status field in MiB ("VmRSS", "VmHWM").
double statusMiB(const char* key) {
    std::ifstream in("/proc/self/status");
    std::string line;
    const std::string prefix = std::string(key) + ":";
    while (std::getline(in, line)) {
        if (line.rfind(prefix, 0) == 0) {
            return std::stod(line.substr(prefix.size())) / 1024.0;
        }
    }
    return -1.0;
}

double fileMiB(const std::string& path) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    return ec ? 0.0 : static_cast<double>(size) / (1024.0 * 1024.0);
}

QString option(const QStringList& args, const QString& name, const QString& fallback) {
    const int i = args.indexOf(name);
    return i >= 0 && i + 1 < args.size() ? args[i + 1] : fallback;
}

// CPU time the calling thread has used, in nanoseconds (not the wall time: on a shared machine a
// thread that waits for a core does not count).
qint64 threadCpuNs() {
    timespec ts{};
    ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<qint64>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// IMUTESTER_SLOW_EVENTS_MS (0: off) and the clock of its lines.
double traceMs() {
    static const double ms = qEnvironmentVariable("IMUTESTER_SLOW_EVENTS_MS").toDouble();
    return ms;
}
QElapsedTimer& traceClock() {
    static QElapsedTimer clock = [] {
        QElapsedTimer c;
        c.start();
        return c;
    }();
    return clock;
}

// Runs the GUI thread's event loop for ms milliseconds, as QApplication::exec() does. Not
// QTest::qWait: it sleeps 10 ms between its rounds of events, which a 10 ms timer would count
// as the window's own stalls.
void pump(int ms) {
    QEventLoop loop;
    QTimer::singleShot(ms, Qt::PreciseTimer, &loop, &QEventLoop::quit);
    loop.exec();
}

// A gap of the GUI thread's 10 ms timer: wall time, and the GUI thread's CPU time within it.
struct Gap {
    double wallMs = 0.0;
    double cpuMs = 0.0;
};

// The worst time the GUI thread did not run a 10 ms timer, since the last take(): the worst wall
// gap and, apart, the most GUI-thread CPU time spent between two runs of the timer.
class StallMeter {
public:
    StallMeter() {
        clock_.start();
        QObject::connect(&timer_, &QTimer::timeout, [this] {
            const qint64 now = clock_.nsecsElapsed();
            const qint64 cpu = threadCpuNs();
            if (last_ > 0) {
                const Gap gap{static_cast<double>(now - last_) * 1e-6,
                              static_cast<double>(cpu - lastCpu_) * 1e-6};
                if (traceMs() > 0.0 && (gap.wallMs > 3.0 * traceMs() || gap.cpuMs > traceMs())) {
                    std::fprintf(stderr, "gap: %.1f ms (GUI thread CPU %.1f ms) ending at %.3f s\n",
                                 gap.wallMs, gap.cpuMs,
                                 static_cast<double>(traceClock().nsecsElapsed()) * 1e-9);
                }
                for (Gap* g : {&window_, &worst_}) {
                    g->wallMs = std::max(g->wallMs, gap.wallMs);
                    g->cpuMs = std::max(g->cpuMs, gap.cpuMs);
                }
            }
            last_ = now;
            lastCpu_ = cpu;
        });
        timer_.setTimerType(Qt::PreciseTimer);
        timer_.start(10);
    }
    Gap take() {
        const Gap w = window_;
        window_ = {};
        return w;
    }
    [[nodiscard]] Gap worst() const { return worst_; }

private:
    QTimer timer_;
    QElapsedTimer clock_;
    qint64 last_ = 0;
    qint64 lastCpu_ = 0;
    Gap window_;
    Gap worst_;
};

// Shows the window and lets it lay out and paint itself before anything is measured, as a user
// sees the window before connecting: its first paint is the window's opening, not the
// recording's start. Prints that opening's wall and GUI-thread CPU time apart (stderr).
void showAndPaint(QWidget& window) {
    QElapsedTimer wall;
    wall.start();
    const qint64 cpu0 = threadCpuNs();
    window.show();
    (void)QTest::qWaitForWindowExposed(&window);
    pump(300);
    std::fprintf(stderr,
                 "window shown and painted: %.1f ms wall, %.1f ms of the GUI thread's CPU (not "
                 "counted in the gaps)\n",
                 static_cast<double>(wall.nsecsElapsed()) * 1e-6,
                 static_cast<double>(threadCpuNs() - cpu0) * 1e-6);
}

struct HourRow {
    double hours = 0.0;
    double rssMiB = 0.0;
    double storeMiB = 0.0;
    double csvMiB = 0.0;
    double worstGapMs = 0.0;
    double worstGapCpuMs = 0.0; // the GUI thread's CPU in its worst gap
    double wallSeconds = 0.0;
    std::size_t rows = 0;
};

// Holes in a store's device sequence, reading it in slices. fromZero: counted from 0 (the device
// counts from 0: a row lost at the start is a hole too); else from the store's first row.
// The holes in a history's device sequence; the first few described in `where` ("after seq S:
// N missing") when it is given.
std::size_t sequenceHoles(const store::SampleStore& history, bool fromZero,
                          std::string* where = nullptr) {
    std::vector<std::int64_t> seq(1 << 20);
    std::int64_t expected = fromZero ? 0 : -1; // -1: the first row sets it
    std::size_t holes = 0;
    const std::size_t rows = history.rows();
    for (std::size_t at = 0; at < rows; at += seq.size()) {
        const std::size_t n = std::min(seq.size(), rows - at);
        history.read(0, at, std::span<std::int64_t>(seq.data(), n));
        for (std::size_t i = 0; i < n; ++i) {
            if (expected >= 0 && seq[i] != expected) {
                ++holes;
                if (where != nullptr && holes <= 6) {
                    *where += " after seq " + std::to_string(expected - 1) + ": " +
                              std::to_string(seq[i] - expected) + " missing;";
                }
            }
            expected = seq[i] + 1;
        }
    }
    return holes;
}

int runLive(const QStringList& args, bool json) {
    const double hours = option(args, "--hours", "8").toDouble();
    const double speed = option(args, "--speed", "100").toDouble();
    const double rate = option(args, "--rate", "1000").toDouble();
    QTemporaryDir temp;
    const QString folder = option(args, "--folder", temp.path());

    ui::MainWindow window;
    window.resize(1600, 1000);
    showAndPaint(window);
    sim::BoardConfig config;
    config.pollHz = rate;
    config.accelOdrHz = 800.0;
    config.gyroOdrHz = 800.0;
    config.magOdrHz = 75.0;
    window.setSimulatorConfig(config, speed);
    window.setRecordingFolder(folder);
    window.setAnalysisInterval(3000);
    const double rssStart = statusMiB("VmRSS");
    StallMeter stalls;
    QElapsedTimer wall;
    wall.start();
    window.connectToPort(QString::fromLatin1(serial::kSimulatedPortName), 115200);
    std::vector<HourRow> table;
    double nextReport = 0.25;
    const auto sample = [&](double h) {
        HourRow row;
        row.hours = h;
        row.rssMiB = statusMiB("VmRSS");
        const auto history = window.session() ? window.session()->history() : nullptr;
        row.storeMiB = history ? static_cast<double>(history->bytesOnDisk()) / 1048576.0 : 0.0;
        row.csvMiB = fileMiB(window.recordingPath().toStdString());
        const Gap gap = stalls.take();
        row.worstGapMs = gap.wallMs;
        row.worstGapCpuMs = gap.cpuMs;
        row.wallSeconds = static_cast<double>(wall.elapsed()) / 1000.0;
        row.rows = window.timeSeriesBuffer().size();
        table.push_back(row);
        if (!json) {
            std::printf("%6.2f h  rss %7.1f MiB  store %8.1f MiB  csv %8.1f MiB  worst GUI gap "
                        "%6.1f ms (GUI thread CPU %5.1f ms)  rows %zu  wall %.0f s\n",
                        row.hours, row.rssMiB, row.storeMiB, row.csvMiB, row.worstGapMs,
                        row.worstGapCpuMs, row.rows, row.wallSeconds);
            std::fflush(stdout);
        }
    };
    while (true) {
        pump(200);
        const double h = window.timeSeriesBuffer().lastTime() / 3600.0;
        if (h >= nextReport) {
            sample(h);
            nextReport = nextReport < 1.0 ? nextReport * 2.0 : nextReport + 1.0;
        }
        if (h >= hours || !window.session() || window.session()->finished()) {
            break;
        }
    }
    sample(window.timeSeriesBuffer().lastTime() / 3600.0);
    const acquisition::SessionCounters counters =
        window.session() ? window.session()->counters() : acquisition::SessionCounters{};
    const auto history = window.session() ? window.session()->history() : nullptr;
    window.disconnectFromPort();
    // Every row: the device sequence in the store without a hole, and the counters agree.
    const std::size_t holes = history ? sequenceHoles(*history, true) : 0;
    const std::size_t rows = history ? history->rows() : 0;
    const double growthPerHour =
        table.size() >= 2 && table.back().hours > 1.0
            ? (table.back().rssMiB - table[1].rssMiB) / (table.back().hours - table[1].hours)
            : 0.0;
    double worstAfterStart = 0.0;
    double worstCpuAfterStart = 0.0;
    for (std::size_t i = 1; i < table.size(); ++i) {
        worstAfterStart = std::max(worstAfterStart, table[i].worstGapMs);
        worstCpuAfterStart = std::max(worstCpuAfterStart, table[i].worstGapCpuMs);
    }
    if (json) {
        std::printf("{\"benchmark\":\"live\",\"hours\":%.3f,\"speed\":%g,\"rate_hz\":%g,"
                    "\"rss_start_mib\":%.1f,\"rss_end_mib\":%.1f,\"rss_growth_mib_per_hour\":%.2f,"
                    "\"worst_gui_gap_ms\":%.1f,\"worst_gui_gap_cpu_ms\":%.1f,"
                    "\"store_mib\":%.1f,\"csv_mib\":%.1f,"
                    "\"rows\":%zu,\"recorded_rows\":%llu,\"sequence_holes\":%zu,"
                    "\"decoder_gaps\":%llu,\"overflow_bytes\":%llu,\"store_error\":\"%s\","
                    "\"wall_s\":%.1f,\"hourly\":[",
                    table.back().hours, speed, rate, rssStart, table.back().rssMiB, growthPerHour,
                    stalls.worst().wallMs, stalls.worst().cpuMs, table.back().storeMiB,
                    table.back().csvMiB, rows,
                    static_cast<unsigned long long>(counters.recordedRows), holes,
                    static_cast<unsigned long long>(counters.decoder.gaps),
                    static_cast<unsigned long long>(counters.overflowBytes),
                    counters.storeError.c_str(), table.back().wallSeconds);
        for (std::size_t i = 0; i < table.size(); ++i) {
            std::printf("%s{\"hours\":%.3f,\"rss_mib\":%.1f,\"store_mib\":%.1f,\"csv_mib\":%.1f,"
                        "\"worst_gui_gap_ms\":%.1f,\"worst_gui_gap_cpu_ms\":%.1f,\"wall_s\":%.1f}",
                        i == 0 ? "" : ",", table[i].hours, table[i].rssMiB, table[i].storeMiB,
                        table[i].csvMiB, table[i].worstGapMs, table[i].worstGapCpuMs,
                        table[i].wallSeconds);
        }
        std::printf("]}\n");
    } else {
        std::printf(
            "live: %.2f simulated hours at %g Hz (speed %g) in %.0f s: rss %.1f -> %.1f MiB "
            "(%.2f MiB per hour after the first), worst GUI gap %.1f ms (%.1f ms after the "
            "first quarter hour), worst GUI thread CPU in a gap %.1f ms (%.1f ms after the first "
            "quarter hour), store %.0f MiB, csv %.0f MiB, %zu rows (recorded %llu), "
            "%zu holes in the sequence, %llu decoder gaps, %llu bytes dropped (overflow)%s%s\n",
            table.back().hours, rate, speed, table.back().wallSeconds, rssStart,
            table.back().rssMiB, growthPerHour, stalls.worst().wallMs, worstAfterStart,
            stalls.worst().cpuMs, worstCpuAfterStart, table.back().storeMiB, table.back().csvMiB,
            rows, static_cast<unsigned long long>(counters.recordedRows), holes,
            static_cast<unsigned long long>(counters.decoder.gaps),
            static_cast<unsigned long long>(counters.overflowBytes),
            counters.storeError.empty() ? "" : ", store error: ", counters.storeError.c_str());
    }
    return holes == 0 && counters.decoder.gaps == 0 && counters.overflowBytes == 0 &&
                   counters.storeError.empty()
               ? 0
               : 1;
}

// Seconds of CPU this process used (user and system, all threads).
double cpuSeconds() {
    rusage u{};
    ::getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

// The benchmark's boards: imutester-sim processes (pseudo-terminals linked in dir), or
// in-process simulated boards.
std::vector<std::unique_ptr<QProcess>> addBenchBoards(ui::BoardBenchPanel& panel, int boards,
                                                      bool sims, double rate, double speed,
                                                      const QString& dir) {
    std::vector<std::unique_ptr<QProcess>> processes;
    for (int b = 0; b < boards; ++b) {
        ui::BenchBoardSettings s;
        const QString unit = QStringLiteral("BENCH-%1").arg(b + 1);
        if (sims) {
            auto sim = std::make_unique<QProcess>();
            s.port = dir + QStringLiteral("/board%1").arg(b);
            // What each simulator says at its end (lines sent, lines not sent) is kept beside
            // its link and printed after the run.
            sim->setStandardErrorFile(s.port + QStringLiteral(".err"));
            sim->start(QStringLiteral(IMUTESTER_BIN_DIR "/imutester-sim"),
                       {"--link", s.port, "--poll-rate", QString::number(rate), "--accel-odr",
                        "800", "--gyro-odr", "800", "--mag-odr", "75", "--seed",
                        QString::number(b + 1), "--name", unit});
            if (!sim->waitForReadyRead(10000)) {
                std::fprintf(stderr, "imutester-sim %d did not start\n", b);
            }
            processes.push_back(std::move(sim));
        } else {
            s.port = QString::fromLatin1(serial::kSimulatedPortName);
            s.simulator.pollHz = rate;
            s.simulator.accelOdrHz = 800.0;
            s.simulator.gyroOdrHz = 800.0;
            s.simulator.magOdrHz = 75.0;
            s.simulator.seed = static_cast<std::uint64_t>(b + 1);
            s.simulator.name = unit.toStdString();
            s.simulatorSpeed = speed;
        }
        const QString error = panel.addBoard(s);
        if (!error.isEmpty()) {
            std::fprintf(stderr, "%s\n", qPrintable(error));
        }
    }
    return processes;
}

// Every row of every board in its CSV and its store: one line per board; true when all are.
bool reportBoards(const ui::BoardBench& bench) {
    bool whole = true;
    for (int b = 0; b < bench.count(); ++b) {
        const ui::BenchBoard& board = *bench.board(b);
        const acquisition::SessionCounters& c = board.counters();
        const auto history = board.session() ? board.session()->history() : nullptr;
        std::string where;
        const std::size_t holes = history ? sequenceHoles(*history, false, &where) : 0;
        const bool ok = history && holes == 0 && c.decoder.gaps == 0 && c.decoder.missing == 0 &&
                        c.overflowBytes == 0 && c.storeError.empty() &&
                        c.recordedRows == c.storedRows && history->rows() == c.recordedRows &&
                        c.recordedRows > 0;
        whole = whole && ok;
        std::printf("  board %d %s: %llu rows in the CSV, %llu in the store, %zu holes, %llu "
                    "gaps, %llu malformed, %llu bytes dropped (overflow), csv %.0f MiB%s%s\n",
                    b + 1, qPrintable(board.unit()),
                    static_cast<unsigned long long>(c.recordedRows),
                    static_cast<unsigned long long>(c.storedRows), holes,
                    static_cast<unsigned long long>(c.decoder.gaps),
                    static_cast<unsigned long long>(c.decoder.malformed.total()),
                    static_cast<unsigned long long>(c.overflowBytes),
                    fileMiB(board.recordingPath().toStdString()), ok ? "" : "  NOT WHOLE",
                    c.storeError.empty() ? "" : c.storeError.c_str());
        if (!where.empty()) {
            std::printf("   holes:%s\n", where.c_str());
        }
    }
    return whole;
}

int runBench(const QStringList& args) {
    const int boards = option(args, "--boards", "8").toInt();
    const double hours = option(args, "--hours", "8").toDouble();
    const bool sims = args.contains("--sims");
    const double speed = sims ? 1.0 : option(args, "--speed", "10").toDouble();
    const double rate = option(args, "--rate", "1000").toDouble();
    QTemporaryDir temp;
    const QString folder = option(args, "--folder", temp.path());

    ui::MainWindow window;
    window.resize(1600, 1000);
    showAndPaint(window);
    window.setRecordingFolder(folder);
    ui::BoardBenchPanel& panel = *window.boardBench();
    auto processes = addBenchBoards(panel, boards, sims, rate, speed, temp.path());
    ui::BoardBench& bench = panel.bench();
    panel.setPlannedSeconds(static_cast<int>(hours * 3600.0)); // Start All reads the box
    const double rssStart = statusMiB("VmRSS");
    StallMeter stalls;
    QElapsedTimer wall;
    wall.start();
    const double cpuStart = cpuSeconds();
    if (auto* dock = window.findChild<QDockWidget*>(QStringLiteral("boardBenchDock"))) {
        dock->show(); // as Acquisition > Board Bench shows it
    }
    panel.startAll();
    panel.list()->selectRow(0);
    const QString shot = option(args, "--shot", QString());
    std::vector<std::pair<double, double>> rss; // (board hours, MiB)
    double nextReport = hours / 10.0;
    double boardHours = 0.0;
    while (bench.anyRunning()) {
        pump(200);
        boardHours = static_cast<double>(bench.board(0)->counters().recordedRows) / rate / 3600.0;
        if (boardHours >= nextReport) {
            rss.emplace_back(boardHours, statusMiB("VmRSS"));
            const Gap gap = stalls.take();
            std::printf("%6.2f h  rss %7.1f MiB  worst GUI gap %6.1f ms (GUI thread CPU %5.1f ms)  "
                        "wall %.0f s  cpu %.1f %%\n",
                        boardHours, rss.back().second, gap.wallMs, gap.cpuMs,
                        static_cast<double>(wall.elapsed()) / 1000.0,
                        100.0 * (cpuSeconds() - cpuStart) /
                            (static_cast<double>(wall.elapsed()) / 1000.0));
            std::fflush(stdout);
            nextReport += hours / 10.0;
            if (!shot.isEmpty() && rss.size() == 1) {
                window.grab().save(shot); // the window as it records, once
            }
        }
    }
    const double wallSeconds = static_cast<double>(wall.elapsed()) / 1000.0;
    const double cpu = 100.0 * (cpuSeconds() - cpuStart) / wallSeconds;
    const double rssEnd = statusMiB("VmRSS");
    panel.stopAll();
    // Growth over the second half, per hour and per board.
    double growth = 0.0;
    const auto mid =
        std::find_if(rss.begin(), rss.end(), [&](const auto& r) { return r.first >= hours / 2.0; });
    if (mid != rss.end() && boardHours > mid->first) {
        growth = (rssEnd - mid->second) / (boardHours - mid->first) / boards;
    }
    std::printf(
        "bench: %d boards at %g Hz, %s, %.2f board hours in %.0f s: rss %.1f -> %.1f MiB "
        "(%.2f MiB per hour per board over the second half), worst GUI gap %.1f ms (most GUI "
        "thread CPU in a gap %.1f ms), "
        "cpu %.1f %% of one core on average%s\n",
        boards, rate,
        sims ? "imutester-sim processes at real time"
             : qPrintable(QStringLiteral("in-process simulated boards at %1x").arg(speed)),
        boardHours, wallSeconds, rssStart, rssEnd, growth, stalls.worst().wallMs,
        stalls.worst().cpuMs, cpu,
        sims ? " (the simulators not counted)" : " (the simulation included)");
    const bool whole = reportBoards(bench);
    for (std::size_t b = 0; b < processes.size(); ++b) {
        processes[b]->terminate();
        processes[b]->waitForFinished(5000);
        QFile err(temp.path() + QStringLiteral("/board%1.err").arg(b));
        if (err.open(QIODevice::ReadOnly)) {
            std::printf("  simulator %zu: %s", b + 1, err.readAll().constData());
        }
    }
    return whole ? 0 : 1;
}

// Waits for the window to show a result with n channels that have points; seconds, or -1.
double waitForCurves(ui::MainWindow& window, std::size_t n, const QElapsedTimer& clock,
                     double limitSeconds) {
    while (static_cast<double>(clock.elapsed()) / 1000.0 < limitSeconds) {
        const analysis::AllanJobResult& r = window.allanView()->result();
        std::size_t withPoints = 0;
        for (const analysis::AllanChannelResult& c : r.channels) {
            withPoints += c.deviation.points.empty() ? 0 : 1;
        }
        if (withPoints >= n) {
            return static_cast<double>(clock.elapsed()) / 1000.0;
        }
        pump(5);
    }
    return -1.0;
}

// The board's nine axes at the rate the file's header says.
analysis::ColumnMapping nineAxes() {
    analysis::ColumnMapping mapping;
    for (const std::string_view axis : protocol::kAxisNames) {
        mapping.columns.emplace_back(axis);
    }
    mapping.sampleRateHz = 0.0;
    return mapping;
}

// Opens file in the window with the nine axes, clock started as it is asked; the seconds until
// fileOpened, or -1 when the window reports openFailed (its message on stderr) or 10 minutes
// pass.
double openInWindow(ui::MainWindow& window, const QString& file, QElapsedTimer& clock) {
    double opened = -1.0;
    bool failed = false;
    const QMetaObject::Connection done =
        QObject::connect(&window, &ui::MainWindow::fileOpened,
                         [&] { opened = static_cast<double>(clock.elapsed()) / 1000.0; });
    const QMetaObject::Connection failure =
        QObject::connect(&window, &ui::MainWindow::openFailed, [&](const QString& m) {
            std::fprintf(stderr, "open failed: %s\n", qPrintable(m));
            failed = true;
        });
    clock.start();
    window.openFile(file, nineAxes());
    while (opened < 0.0 && !failed && clock.elapsed() < 600000) {
        pump(2);
    }
    QObject::disconnect(done);
    QObject::disconnect(failure);
    return opened;
}

int runOpen(const QStringList& args, bool json) {
    if (args.size() < 2) {
        std::fprintf(stderr, "bench_long_session open FILE\n");
        return 2;
    }
    const QString file = args[1];
    QTemporaryDir temp;
    store::ImportOptions options;
    options.cacheFolder = option(args, "--cache", temp.path()).toStdString();
    struct Run {
        double opened = -1.0;
        double curves = -1.0;
    };
    std::vector<Run> runs;
    double hwmAfterFirst = 0.0;
    for (int pass = 0; pass < 2; ++pass) {
        ui::MainWindow window;
        window.setImportOptions(options);
        window.resize(1600, 1000);
        window.show();
        QTest::qWait(50);
        Run run;
        QElapsedTimer clock;
        run.opened = openInWindow(window, file, clock);
        if (run.opened < 0.0) {
            return 1;
        }
        run.curves = waitForCurves(window, protocol::kAxisCount, clock, 600.0);
        if (pass == 0) {
            hwmAfterFirst = statusMiB("VmHWM");
        }
        runs.push_back(run);
    }
    if (json) {
        std::printf("{\"benchmark\":\"open\",\"file\":\"%s\",\"file_mib\":%.1f,"
                    "\"opened_s\":%.2f,\"nine_curves_s\":%.2f,\"peak_rss_mib\":%.1f,"
                    "\"reopened_s\":%.2f,\"reopen_nine_curves_s\":%.2f}\n",
                    qPrintable(file), fileMiB(file.toStdString()), runs[0].opened, runs[0].curves,
                    hwmAfterFirst, runs[1].opened, runs[1].curves);
    } else {
        std::printf("open %s (%.0f MiB): opened after %.2f s, nine Allan curves after %.2f s, peak "
                    "resident %.0f MiB (VmHWM); from the cache: opened after %.2f s, curves after "
                    "%.2f s\n",
                    qPrintable(file), fileMiB(file.toStdString()), runs[0].opened, runs[0].curves,
                    hwmAfterFirst, runs[1].opened, runs[1].curves);
    }
    return 0;
}

int runExport(const QStringList& args, bool json) {
    if (args.size() < 3) {
        std::fprintf(stderr, "usage: bench_long_session export FILE OUT [--cache DIR]\n");
        return 2;
    }
    const QString file = args[1];
    const QString out = args[2];
    QTemporaryDir temp;
    store::ImportOptions options;
    options.cacheFolder = option(args, "--cache", temp.path()).toStdString();
    ui::MainWindow window;
    window.setImportOptions(options);
    window.resize(1600, 1000);
    window.show();
    QElapsedTimer clock;
    if (openInWindow(window, file, clock) < 0.0) {
        return 1;
    }
    (void)waitForCurves(window, protocol::kAxisCount, clock, 600.0);
    pump(500);
    const double rssBefore = statusMiB("VmRSS");
    const double hwmBefore = statusMiB("VmHWM");
    QString error = QStringLiteral("not finished");
    bool done = false;
    QObject::connect(&window, &ui::MainWindow::timeSeriesExported,
                     [&](const QString&, const QString& e) {
                         error = e;
                         done = true;
                     });
    StallMeter stalls;
    QElapsedTimer wall;
    wall.start();
    window.exportTimeSeries(out, false);
    while (!done && wall.elapsed() < 3600000) {
        pump(20);
    }
    const double seconds = static_cast<double>(wall.elapsed()) / 1000.0;
    const double mib = fileMiB(out.toStdString());
    if (json) {
        std::printf("{\"benchmark\":\"export\",\"file\":\"%s\",\"rows\":%zu,\"out_mib\":%.1f,"
                    "\"seconds\":%.2f,\"mib_per_s\":%.1f,\"rss_before_mib\":%.1f,"
                    "\"rss_end_mib\":%.1f,\"hwm_before_mib\":%.1f,\"hwm_end_mib\":%.1f,"
                    "\"worst_gui_gap_ms\":%.1f,\"error\":\"%s\"}\n",
                    qPrintable(file), window.timeSeriesBuffer().size(), mib, seconds, mib / seconds,
                    rssBefore, statusMiB("VmRSS"), hwmBefore, statusMiB("VmHWM"),
                    stalls.worst().wallMs, qPrintable(error));
    } else {
        std::printf("export of %zu rows: %.0f MiB in %.1f s (%.0f MiB/s), rss %.0f -> %.0f MiB, "
                    "hwm %.0f -> %.0f MiB, worst GUI gap %.1f ms%s%s\n",
                    window.timeSeriesBuffer().size(), mib, seconds, mib / seconds, rssBefore,
                    statusMiB("VmRSS"), hwmBefore, statusMiB("VmHWM"), stalls.worst().wallMs,
                    error.isEmpty() ? "" : ", error: ", qPrintable(error));
    }
    return error.isEmpty() ? 0 : 1;
}

} // namespace

// With IMUTESTER_SLOW_EVENTS_MS=T, every event the GUI thread spends more than T ms of its CPU
// on (or 4 T of wall time) is printed to stderr (receiver class and name, event type, wall and
// GUI-thread CPU ms), and every gap of the 10 ms timer longer than 3 T of wall time or T of CPU:
// where a long gap comes from. At exit, the GUI thread's CPU per receiver class and event type.
class TracingApplication : public QApplication {
public:
    using QApplication::QApplication;
    ~TracingApplication() override {
        if (thresholdMs_ <= 0.0) {
            return;
        }
        std::vector<std::pair<std::string, Cost>> sorted(costs_.begin(), costs_.end());
        std::sort(sorted.begin(), sorted.end(),
                  [](const auto& x, const auto& y) { return x.second.totalMs > y.second.totalMs; });
        std::fprintf(stderr, "GUI thread CPU by receiver and event type (the 15 largest):\n");
        for (std::size_t i = 0; i < std::min<std::size_t>(15, sorted.size()); ++i) {
            const Cost& c = sorted[i].second;
            std::fprintf(stderr, "  %-48s %8zu events  %9.1f ms  mean %6.2f ms  worst %6.1f ms\n",
                         sorted[i].first.c_str(), c.count, c.totalMs,
                         c.totalMs / static_cast<double>(c.count), c.worstMs);
        }
    }
    bool notify(QObject* receiver, QEvent* event) override {
        if (thresholdMs_ <= 0.0 || depth_ > 0) {
            return QApplication::notify(receiver, event);
        }
        ++depth_;
        QElapsedTimer t;
        t.start();
        const qint64 cpu0 = threadCpuNs();
        const int type = event->type();
        // Named before the event: its handler may delete the receiver.
        const char* const className = receiver->metaObject()->className();
        const QString objectName = receiver->objectName();
        const bool done = QApplication::notify(receiver, event);
        const double cpuMs = static_cast<double>(threadCpuNs() - cpu0) * 1e-6;
        const double ms = static_cast<double>(t.nsecsElapsed()) * 1e-6;
        --depth_;
        Cost& cost = costs_[std::string(className) + " type " + std::to_string(type)];
        ++cost.count;
        cost.totalMs += cpuMs;
        cost.worstMs = std::max(cost.worstMs, cpuMs);
        if (cpuMs > thresholdMs_ || ms > 4.0 * thresholdMs_) {
            std::fprintf(stderr,
                         "slow event: %.1f ms (GUI thread CPU %.1f ms) ending at %.3f s, %s '%s', "
                         "type %d\n",
                         ms, cpuMs, static_cast<double>(traceClock().nsecsElapsed()) * 1e-9,
                         className, qPrintable(objectName), type);
        }
        return done;
    }

private:
    struct Cost {
        std::size_t count = 0;
        double totalMs = 0.0;
        double worstMs = 0.0;
    };
    double thresholdMs_ = traceMs();
    int depth_ = 0;
    std::map<std::string, Cost> costs_;
};

int main(int argc, char* argv[]) {
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) {
        qputenv("QT_QPA_PLATFORM", "offscreen");
    }
    TracingApplication app(argc, argv);
    QStandardPaths::setTestModeEnabled(true);
    const QStringList args = QCoreApplication::arguments().mid(1);
    const bool json = option(args, "--format", "text") == QLatin1String("json");
    if (!args.isEmpty() && args[0] == QLatin1String("live")) {
        return runLive(args, json);
    }
    if (!args.isEmpty() && args[0] == QLatin1String("bench")) {
        return runBench(args);
    }
    if (!args.isEmpty() && args[0] == QLatin1String("open")) {
        return runOpen(args, json);
    }
    if (!args.isEmpty() && args[0] == QLatin1String("export")) {
        return runExport(args, json);
    }
    std::fprintf(stderr,
                 "usage: bench_long_session live [--hours H] [--speed S] [--rate HZ] "
                 "[--folder DIR] [--format json]\n"
                 "       bench_long_session bench [--boards N] [--hours H] [--speed S] "
                 "[--rate HZ] [--sims] [--folder DIR]\n"
                 "       bench_long_session open FILE [--cache DIR] [--format json]\n"
                 "       bench_long_session export FILE OUT [--cache DIR] [--format json]\n");
    return 2;
}
