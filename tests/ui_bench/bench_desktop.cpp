// bench_desktop: the desktop app's figures for docs/benchmarks.md ("Desktop app").
//  1. replot time of the stacked time series with one hour of 1 kHz data in view (and 10 s);
//  2. end-to-end latency from a line written to a pseudo-terminal to the replot that shows it;
//  3. rows lost while the window is resized continuously and the GUI thread stalls.
// Runs on the offscreen platform unless QT_QPA_PLATFORM says otherwise. Arguments name the parts
// to run (replot, latency, resize); none runs all three.
#include "ConnectionBar.h"
#include "MainWindow.h"
#include "TimeSeriesBuffer.h"
#include "TimeSeriesView.h"

#include "protocol/LineProtocol.h"
#include "serial/SimulatedTransport.h"
#include "store/SampleStore.h"

#include <QApplication>
#include <QElapsedTimer>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QTest>
#include <QThread>

#include <qcustomplot.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fcntl.h>
#include <random>
#include <thread>
#include <unistd.h>
#include <vector>

using namespace imutester;
using Clock = std::chrono::steady_clock;

namespace {

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}
double percentile(std::vector<double> v, double p) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

void benchReplot() {
    // An hour at 1 kHz as a session's store holds it; the buffer reads it from there.
    QTemporaryDir dir;
    std::vector<store::ColumnSpec> columns{{"seq", store::ValueType::Int64},
                                           {"t_us", store::ValueType::Int64}};
    for (const std::string_view name : protocol::kAxisNames) {
        columns.push_back({std::string(name), store::ValueType::Int32});
    }
    store::StoreWriter writer(dir.filePath("s").toStdString(), columns, 65536);
    std::mt19937 rng(1);
    std::normal_distribution<double> n(0.0, 30.0);
    for (std::size_t i = 0; i < 3'600'000; ++i) {
        writer.put(0, static_cast<std::int64_t>(i));
        writer.put(1, static_cast<std::int64_t>(i * 1000));
        for (std::size_t k = 0; k < protocol::kAxisCount; ++k) {
            writer.put(2 + k, std::round(n(rng)));
        }
        writer.endRow();
    }
    writer.flush();
    ui::TimeSeriesBuffer buffer;
    buffer.resetForBoard(writer.store(), {});
    QElapsedTimer fill;
    fill.start();
    while (buffer.update() > 0) {
    }
    const double appendMs = static_cast<double>(fill.nsecsElapsed()) * 1e-6;
    ui::TimeSeriesView view;
    view.resize(1600, 1000);
    view.show();
    view.setBuffer(&buffer);
    for (const double window : {0.0, 10.0}) {
        view.setWindowSeconds(window);
        std::vector<double> ms;
        for (int i = 0; i < 40; ++i) {
            QElapsedTimer t;
            t.start();
            view.refresh();
            view.plot()->replot(QCustomPlot::rpImmediateRefresh);
            ms.push_back(static_cast<double>(t.nsecsElapsed()) * 1e-6);
        }
        std::printf("replot, %s in view (3.6e6 rows x 10 columns, 1600x1000): median %.2f ms, "
                    "max %.2f ms (decimation alone %.2f ms)\n",
                    window == 0.0 ? "one hour at 1 kHz" : "10 s at 1 kHz", median(ms),
                    *std::max_element(ms.begin(), ms.end()), view.lastRefreshMs());
    }
    std::printf("appending one hour (3.6e6 samples) to the buffer and its pyramids: %.0f ms\n",
                appendMs);
}

// A board on a pseudo-terminal: writes protocol v1 lines at 1 kHz and notes when each went out.
struct PtyBoard {
    int master = -1;
    std::string slave;
    std::vector<Clock::time_point> sent = std::vector<Clock::time_point>(200000);
    std::atomic<std::uint64_t> count{0};
    std::atomic<bool> stop{false};
    std::thread thread;

    bool open() {
        master = posix_openpt(O_RDWR | O_NOCTTY);
        if (master < 0 || grantpt(master) != 0 || unlockpt(master) != 0) {
            return false;
        }
        slave = ptsname(master);
        return true;
    }
    void run() {
        thread = std::thread([this] {
            std::string out;
            protocol::appendBanner(out, "1,board=bench,poll_hz=1000,accel_odr_hz=800,"
                                        "gyro_odr_hz=800,mag_odr_hz=75");
            (void)!::write(master, out.data(), out.size());
            const Clock::time_point start = Clock::now();
            std::uint32_t seq = 0;
            while (!stop && seq < sent.size()) {
                const Clock::time_point due = start + std::chrono::microseconds(seq * 1000ull);
                std::this_thread::sleep_until(due);
                protocol::DataLine line;
                line.seq = seq;
                line.tUs = seq * 1000u;
                line.counts = {1, 2, 256, 3, 4, 5, 200, -50, 400};
                out.clear();
                protocol::appendDataLine(out, line);
                sent[seq] = Clock::now();
                (void)!::write(master, out.data(), out.size());
                count = ++seq;
            }
        });
    }
    ~PtyBoard() {
        stop = true;
        if (thread.joinable()) {
            thread.join();
        }
        if (master >= 0) {
            ::close(master);
        }
    }
};

void benchLatency(const QString& folder) {
    PtyBoard board;
    if (!board.open()) {
        std::printf("latency: no pseudo-terminal available\n");
        return;
    }
    ui::MainWindow window;
    window.setRecordingFolder(folder);
    window.resize(1600, 1000);
    window.show();
    window.connectToPort(QString::fromStdString(board.slave), 115200);
    board.run();
    std::vector<double> latencies;
    QObject::connect(&window, &ui::MainWindow::samplesDisplayed, &window, [&] {
        const std::uint64_t last = window.timeSeriesBuffer().sequence().back();
        // Queued after the plot's queued replot: runs when the pixels are drawn.
        QTimer::singleShot(0, &window, [&, last] {
            if (last < board.sent.size()) {
                latencies.push_back(
                    std::chrono::duration<double, std::milli>(Clock::now() - board.sent[last])
                        .count());
            }
        });
    });
    QTest::qWait(6000);
    window.disconnectFromPort();
    board.stop = true;
    // The first second includes connecting: leave it out.
    if (latencies.size() > 40) {
        latencies.erase(latencies.begin(), latencies.begin() + 30);
    }
    std::printf("latency line on the port -> replot showing it (pty, 1 kHz, 30 Hz tick): median "
                "%.1f ms, 95th percentile %.1f ms, max %.1f ms over %zu ticks\n",
                median(latencies), percentile(latencies, 0.95),
                latencies.empty() ? 0.0 : *std::max_element(latencies.begin(), latencies.end()),
                latencies.size());
}

void benchResize(const QString& folder) {
    ui::MainWindow window;
    window.setRecordingFolder(folder);
    sim::BoardConfig config; // 1 kHz polling, the board's defaults
    window.setSimulatorConfig(config, 1.0);
    window.resize(1200, 800);
    window.show();
    window.connectToPort(QString::fromLatin1(serial::kSimulatedPortName), 115200);
    QTest::qWait(500);
    // 10 s: a resize every 16 ms (a drag), and every second a 400 ms stall of the GUI thread (a
    // modal move loop, a slow paint) during which nothing is taken from the session.
    const Clock::time_point end = Clock::now() + std::chrono::seconds(10);
    int step = 0;
    while (Clock::now() < end) {
        window.resize(900 + (step * 37) % 700, 600 + (step * 23) % 400);
        QApplication::processEvents();
        if (step % 60 == 59) {
            QThread::msleep(400);
        } else {
            QThread::msleep(16);
        }
        ++step;
    }
    window.disconnectFromPort();
    const std::vector<std::uint64_t>& seq = window.timeSeriesBuffer().sequence();
    std::size_t holes = 0;
    for (std::size_t i = 1; i < seq.size(); ++i) {
        holes += seq[i] != seq[i - 1] + 1;
    }
    std::printf("resizing for 10 s with 400 ms GUI stalls at 1 kHz: %zu rows shown, %zu holes in "
                "the sequence, %d resizes\n",
                seq.size(), holes, step);
}

} // namespace

int main(int argc, char* argv[]) {
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) {
        qputenv("QT_QPA_PLATFORM", "offscreen");
    }
    QApplication app(argc, argv);
    QStandardPaths::setTestModeEnabled(true);
    QTemporaryDir dir;
    // bench_desktop [replot] [latency] [resize]: the parts named, or all of them.
    const QStringList parts = QCoreApplication::arguments().mid(1);
    const auto wanted = [&](const char* part) {
        return parts.isEmpty() || parts.contains(QLatin1String(part));
    };
    if (wanted("replot")) {
        benchReplot();
    }
    if (wanted("latency")) {
        benchLatency(dir.path());
    }
    if (wanted("resize")) {
        benchResize(dir.path());
    }
    return 0;
}
