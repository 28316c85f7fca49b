// The board bench in the window (issue 24 item 2): imutester-sim processes on pseudo-terminals,
// each board's recording equal row for row to what its simulator logged, a board that drops out
// and comes back leaving the others whole, Stop All closing every file, and the bench's bad
// inputs (the same port twice, a port gone at connect, a board that sends nothing, a full disk).
#include "AddBoardDialog.h"
#include "AllanView.h"
#include "Banner.h"
#include "BenchBoard.h"
#include "BenchThermal.h"
#include "BenchViewController.h"
#include "BoardBench.h"
#include "BoardBenchPanel.h"
#include "BoardListModel.h"
#include "LiveMotion.h"
#include "MainWindow.h"
#include "NoiseTermsTable.h"
#include "TemperatureTrace.h"
#include "ThermalController.h"
#include "ThermalView.h"

#include "io/TextTable.h"
#include "serial/SimulatedTransport.h"
#include "store/SampleStore.h"
#include "support/RecordingLog.h"
#include "support/WindowFiles.h"

#include <QComboBox>
#include <QDir>
#include <QDockWidget>
#include <QFile>
#include <QFileInfo>
#include <QProcess>
#include <QRegularExpression>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTableView>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>

#include <algorithm>
#include <array>
#include <cmath>
#include <csignal>
#include <memory>
#include <vector>

#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

using namespace imutester;
using ui::BenchBoard;

class TestBoardBench : public QObject {
    Q_OBJECT

private slots:
    void initTestCase();
    void init();
    void cleanup();
    void boardsRecordWhatTheySent_data();
    void boardsRecordWhatTheySent();
    void unpluggedBoardLeavesTheOthersWhole();
    void anotherBoardOnThePortIsShown();
    void stopAllClosesEveryFile();
    void settingsRememberedByUnit();
    void samePortTwiceIsRefused();
    void portGoneAtConnectFailsAlone();
    void silentBoardIsMarked();
    void boardWithoutBannerRecordsWithDefaults();
    void diskFillingStopsOneBoardOnce();
    void shownBoardShowsItsTemperature();
    void shownBoardIsWhatTheWindowExports();
    void thermalTabFollowsTheShownBoard();
    void shownBoardIsSearchedForMotion();

private:
    // Starts imutester-sim on a pseudo-terminal linked at dir/<link>, logging to dir/<link>.log.
    QString startSim(const QString& link, const QStringList& extra);
    // Starts several at once, each {link, arguments...}; their links ("" for one that failed).
    QStringList startSims(const std::vector<QStringList>& sims);
    static ui::BenchBoardSettings port(const QString& path) {
        ui::BenchBoardSettings s;
        s.port = path;
        return s;
    }
    // The window's Board Bench as the shown-board tests use it: recording into `folder`, its
    // rows taken every 50 ms, the window at the screenshots' size.
    static ui::BoardBench& arrangeBench(ui::MainWindow& window, const QString& folder) {
        window.setRecordingFolder(folder);
        ui::BoardBench& bench = window.boardBench()->bench();
        bench.setTickInterval(50);
        window.resize(test::shotSize());
        return bench;
    }
    // The recording's rows equal the log's from the recording's first row on, seq without hole.
    static void compareWithLog(const QString& recording, const QString& log);
    // The list's cell text.
    static QString cell(const ui::BoardBenchPanel& panel, int row, int column) {
        return panel.list()->model()->index(row, column).data().toString();
    }

    std::unique_ptr<QTemporaryDir> dir_;
    std::vector<std::unique_ptr<QProcess>> sims_;
};

void TestBoardBench::initTestCase() {
    QStandardPaths::setTestModeEnabled(true);
}

void TestBoardBench::init() {
    dir_ = std::make_unique<QTemporaryDir>();
    QVERIFY(dir_->isValid());
    QVERIFY(QDir(dir_->path()).mkdir("out"));
}

void TestBoardBench::cleanup() {
    for (auto& sim : sims_) {
        sim->terminate();
        sim->waitForFinished(5000);
    }
    sims_.clear();
}

QString TestBoardBench::startSim(const QString& link, const QStringList& extra) {
    return startSims({QStringList{link} + extra}).front();
}

QStringList TestBoardBench::startSims(const std::vector<QStringList>& sims) {
    // All started, then each waited for: eight simulators start in the time of one.
    std::vector<std::unique_ptr<QProcess>> started;
    QStringList paths;
    for (const QStringList& args : sims) {
        auto sim = std::make_unique<QProcess>();
        sim->setProgram(QStringLiteral(IMUTESTER_BIN_DIR "/imutester-sim"));
        const QString path = dir_->filePath(args[0]);
        sim->setArguments(QStringList{"--link", path, "--log", path + ".log"} + args.mid(1));
        sim->start();
        started.push_back(std::move(sim));
        paths << path;
    }
    for (std::size_t i = 0; i < started.size(); ++i) {
        QProcess& sim = *started[i];
        if (!sim.waitForStarted() || !sim.waitForReadyRead(10000) ||
            !sim.readLine().startsWith("/dev/pts/")) {
            paths[static_cast<qsizetype>(i)].clear();
        }
        sims_.push_back(std::move(started[i]));
    }
    return paths;
}

void TestBoardBench::compareWithLog(const QString& recording, const QString& log) {
    test::compareRecordingWithLog(recording, log, 300);
}

void TestBoardBench::boardsRecordWhatTheySent_data() {
    QTest::addColumn<int>("boards");
    QTest::newRow("two") << 2;
    QTest::newRow("eight") << 8;
}

// Start All with a planned second: each recording ends by itself, named by its unit, equal to
// its board's log; the list shows each board's figures; selecting one shows its rows.
void TestBoardBench::boardsRecordWhatTheySent() {
    QFETCH(int, boards);
    ui::MainWindow window;
    window.setRecordingFolder(dir_->filePath("out"));
    ui::BoardBenchPanel& panel = *window.boardBench();
    ui::BoardBench& bench = panel.bench();
    bench.setTickInterval(50);
    QSignalSpy failures(&panel, &ui::BoardBenchPanel::failed);
    QStringList units;
    std::vector<QStringList> sims;
    for (int b = 0; b < boards; ++b) {
        units << QStringLiteral("GY80-%1").arg(b + 1, 3, 10, QChar('0'));
        sims.push_back({QStringLiteral("bench%1").arg(b), "--name", units.last(), "--seed",
                        QString::number(b)});
    }
    for (const QString& path : startSims(sims)) {
        QVERIFY(!path.isEmpty());
        QCOMPARE(panel.addBoard(port(path)), QString());
    }
    QCOMPARE(panel.list()->model()->rowCount(), boards);
    panel.setPlannedSeconds(1);
    panel.startAll();
    QVERIFY(QTest::qWaitFor([&] { return !bench.anyRunning(); }, 30000));
    QTest::qWait(100); // one more tick of the list
    QCOMPARE(failures.count(), 0);
    for (int b = 0; b < boards; ++b) {
        const BenchBoard& board = *bench.board(b);
        QCOMPARE(board.unit(), units[b]);
        QCOMPARE(board.session()->stopReason(), acquisition::StopReason::Duration);
        QCOMPARE(cell(panel, b, ui::BoardListModel::Name), units[b]);
        QCOMPARE(cell(panel, b, ui::BoardListModel::State),
                 QStringLiteral("Ended (planned duration)"));
        QCOMPARE(cell(panel, b, ui::BoardListModel::Rows),
                 QString::number(board.counters().recordedRows));
        QCOMPARE(cell(panel, b, ui::BoardListModel::Gaps), QStringLiteral("0"));
        QCOMPARE(cell(panel, b, ui::BoardListModel::Malformed), QStringLiteral("0"));
        QVERIFY(qAbs(cell(panel, b, ui::BoardListModel::Rate).toDouble() - 1000.0) < 5.0);
        const QString name = QFileInfo(board.recordingPath()).fileName();
        QVERIFY2(
            QRegularExpression("^" + units[b] + "-\\d{8}-\\d{6}\\.csv$").match(name).hasMatch(),
            qPrintable(name));
        QCOMPARE(QFileInfo(board.recordingPath()).absolutePath(),
                 QFileInfo(dir_->filePath("out")).absoluteFilePath());
        QVERIFY(QFileInfo(board.recordingPath() + ".store").isDir());
        const io::TextTable rec = io::loadTextTable(board.recordingPath().toStdString());
        QCOMPARE(rec.headerValue("unit"), units[b].toStdString());
        QCOMPARE(static_cast<std::uint64_t>(rec.rows), board.counters().recordedRows);
        QCOMPARE(rec.rows, std::size_t{1000}); // one planned second of the board's time
        compareWithLog(board.recordingPath(), dir_->filePath(QStringLiteral("bench%1.log").arg(b)));
    }
    // Selecting a board shows its store in the views, all its rows.
    panel.list()->selectRow(boards - 1);
    QVERIFY(QTest::qWaitFor([&] { return panel.views().buffer().size() == 1000; }, 5000));
    QCOMPARE(panel.views().buffer().store(), bench.board(boards - 1)->session()->history());
    // Remembered by unit: the port and baud of the last board.
    const auto remembered = ui::BoardBench::rememberedSettings(units.last());
    QVERIFY(remembered.has_value());
    QCOMPARE(remembered->port, bench.board(boards - 1)->settings().port);
}

// Board 0 unplugged (its simulator ends) and plugged back (a new one on the same link): its
// drop-out said once and marked in the list, the others' recordings without a gap.
void TestBoardBench::unpluggedBoardLeavesTheOthersWhole() {
    ui::MainWindow window;
    window.setRecordingFolder(dir_->filePath("out"));
    ui::BoardBenchPanel& panel = *window.boardBench();
    ui::BoardBench& bench = panel.bench();
    bench.setTickInterval(50);
    QSignalSpy failures(&bench, &ui::BoardBench::failed);
    for (int b = 0; b < 3; ++b) {
        const QString path = startSim(QStringLiteral("b%1").arg(b),
                                      {"--poll-rate", "500", "--seed", QString::number(b)});
        QVERIFY(!path.isEmpty());
        QCOMPARE(panel.addBoard(port(path)), QString());
    }
    panel.startAll();
    const auto rowsAtLeast = [&](int b, std::uint64_t n) {
        return bench.board(b)->counters().recordedRows >= n;
    };
    QVERIFY(QTest::qWaitFor([&] { return rowsAtLeast(0, 300) && rowsAtLeast(2, 300); }, 20000));
    sims_[0]->terminate(); // unplugged
    QVERIFY(sims_[0]->waitForFinished(5000));
    QVERIFY(QTest::qWaitFor(
        [&] { return bench.board(0)->state() == BenchBoard::State::Reconnecting; }, 10000));
    QCOMPARE(cell(panel, 0, ui::BoardListModel::State), QStringLiteral("Dropped out, retrying"));
    QCOMPARE(failures.count(), 1);
    QCOMPARE(failures[0][0].toInt(), 0);
    QVERIFY2(failures[0][1].toString().contains(dir_->filePath("b0")),
             qPrintable(failures[0][1].toString()));
    QFile::rename(dir_->filePath("b0.log"), dir_->filePath("b0-first.log"));
    sims_.erase(sims_.begin()); // the first board's simulator has ended
    QVERIFY(!startSim("b0", {"--poll-rate", "500", "--seed", "0"}).isEmpty()); // back
    QVERIFY(QTest::qWaitFor([&] { return bench.board(0)->counters().connects == 2; }, 15000));
    const std::uint64_t back = bench.board(0)->counters().recordedRows;
    QVERIFY(QTest::qWaitFor([&] { return rowsAtLeast(0, back + 200); }, 15000));
    QCOMPARE(bench.board(0)->state(), BenchBoard::State::Streaming);
    panel.stopAll();
    QCOMPARE(failures.count(), 1); // said once, nothing from the others
    for (int b = 1; b < 3; ++b) {
        QCOMPARE(bench.board(b)->counters().connects, std::uint64_t{1});
        QCOMPARE(bench.board(b)->counters().decoder.gaps, std::uint64_t{0});
        compareWithLog(bench.board(b)->recordingPath(),
                       dir_->filePath(QStringLiteral("b%1.log").arg(b)));
    }
    const io::TextTable rec = io::loadTextTable(bench.board(0)->recordingPath().toStdString());
    QVERIFY(rec.warnings.empty());
    QVERIFY(rec.rows >= back + 200);
}

// Issue 24: GY80-017 is unplugged and GY80-018 comes up on its link. The list says so for the
// row, the banner says it once, and the recording stays GY80-017's (no row added while the
// other board answers, however often the session retries). About 3 s.
void TestBoardBench::anotherBoardOnThePortIsShown() {
    ui::MainWindow window;
    window.resize(test::shotSize());
    window.show(); // for the screenshot (IMUTESTER_SHOTS); offscreen otherwise
    QVERIFY(window.findChild<QDockWidget*>(QStringLiteral("boardBenchDock")) != nullptr);
    window.findChild<QDockWidget*>(QStringLiteral("boardBenchDock"))->show();
    window.setRecordingFolder(dir_->filePath("out"));
    ui::BoardBenchPanel& panel = *window.boardBench();
    ui::BoardBench& bench = panel.bench();
    bench.setTickInterval(50);
    QSignalSpy failures(&bench, &ui::BoardBench::failed);
    const QString path = startSim("p", {"--poll-rate", "500", "--name", "GY80-017", "--seed", "1"});
    QVERIFY(!path.isEmpty());
    QCOMPARE(panel.addBoard(port(path)), QString());
    panel.startAll();
    BenchBoard& board = *bench.board(0);
    QVERIFY(QTest::qWaitFor([&] { return board.counters().recordedRows >= 300; }, 20000));
    sims_[0]->terminate(); // unplugged
    QVERIFY(sims_[0]->waitForFinished(5000));
    sims_.clear();
    QVERIFY(!startSim("p", {"--poll-rate", "500", "--name", "GY80-018", "--seed", "2"}).isEmpty());
    QVERIFY(
        QTest::qWaitFor([&] { return board.state() == BenchBoard::State::ForeignBoard; }, 10000));
    QCOMPARE(cell(panel, 0, ui::BoardListModel::State),
             QStringLiteral("Another board (GY80-018) on this port: not recording"));
    QCOMPARE(cell(panel, 0, ui::BoardListModel::Name), QStringLiteral("GY80-017"));
    test::shoot(window, QStringLiteral("bench-another-board"));
    const std::uint64_t rows = board.counters().recordedRows;
    // Closed and opened again (with the backoff) while the other board stays: still not ours.
    const std::uint64_t connects = board.counters().connects;
    QVERIFY(QTest::qWaitFor([&] { return board.counters().connects > connects; }, 10000));
    QVERIFY(QTest::qWaitFor([&] { return board.counters().foreignRows > 0; }, 10000));
    QCOMPARE(board.counters().recordedRows, rows);
    panel.stopAll();
    QCOMPARE(board.counters().recordedRows, rows);
    int said = 0;
    for (const QList<QVariant>& failure : failures) {
        const QString text = failure[1].toString();
        said += text.contains("another board answered on " + path +
                              " (unit GY80-018, not GY80-017): its rows are not recorded")
                    ? 1
                    : 0;
    }
    QCOMPARE(said, 1);
    QVERIFY(failures.count() <= 2); // the drop-out before it, when the bench saw it
    const io::TextTable rec = io::loadTextTable(board.recordingPath().toStdString());
    QCOMPARE(rec.rows, std::size_t(rows));
    QCOMPARE(rec.headerValue("unit"), std::string("GY80-017"));
}

// Stop All while every board streams: each file ends at a whole row, holds every row its
// session counted, and equals its board's log.
void TestBoardBench::stopAllClosesEveryFile() {
    ui::MainWindow window;
    window.setRecordingFolder(dir_->filePath("out"));
    ui::BoardBenchPanel& panel = *window.boardBench();
    ui::BoardBench& bench = panel.bench();
    for (int b = 0; b < 2; ++b) {
        const QString path = startSim(QStringLiteral("s%1").arg(b), {"--seed", QString::number(b)});
        QVERIFY(!path.isEmpty());
        QCOMPARE(panel.addBoard(port(path)), QString());
    }
    panel.startAll();
    QVERIFY(QTest::qWaitFor(
        [&] {
            return bench.board(0)->counters().recordedRows > 500 &&
                   bench.board(1)->counters().recordedRows > 500;
        },
        20000));
    panel.stopAll();
    QVERIFY(!bench.anyRunning());
    for (int b = 0; b < 2; ++b) {
        const BenchBoard& board = *bench.board(b);
        QCOMPARE(board.state(), BenchBoard::State::Ended);
        QFile file(board.recordingPath());
        QVERIFY(file.open(QIODevice::ReadOnly));
        QVERIFY(file.readAll().endsWith('\n'));
        const io::TextTable rec = io::loadTextTable(board.recordingPath().toStdString());
        QCOMPARE(static_cast<std::uint64_t>(rec.rows), board.counters().recordedRows);
        compareWithLog(board.recordingPath(), dir_->filePath(QStringLiteral("s%1.log").arg(b)));
    }
}

// A board's baud and startup commands: sent after the connect (the board runs at the rate they
// set), remembered by the unit its banner names, and offered again by Add Board...
void TestBoardBench::settingsRememberedByUnit() {
    ui::MainWindow window;
    window.setRecordingFolder(dir_->filePath("out"));
    ui::BoardBenchPanel& panel = *window.boardBench();
    ui::BoardBench& bench = panel.bench();
    bench.setTickInterval(50);
    const QString path = startSim("mem", {"--name", "MEM-1"});
    QVERIFY(!path.isEmpty());
    ui::BenchBoardSettings settings = port(path);
    settings.baud = 230400;
    settings.startupCommands = QStringList{"RATE 500"};
    QCOMPARE(panel.addBoard(settings), QString());
    panel.setPlannedSeconds(1);
    panel.startAll();
    QVERIFY(QTest::qWaitFor([&] { return !bench.anyRunning(); }, 20000));
    QTest::qWait(100);
    const BenchBoard& board = *bench.board(0);
    QCOMPARE(board.unit(), QStringLiteral("MEM-1"));
    QCOMPARE(board.counters().recordedRows, std::uint64_t{500}); // one second at 500 Hz
    QVERIFY(qAbs(cell(panel, 0, ui::BoardListModel::Rate).toDouble() - 500.0) < 3.0);
    QVERIFY(ui::BoardBench::rememberedUnits().contains(QStringLiteral("MEM-1")));
    const auto remembered = ui::BoardBench::rememberedSettings(QStringLiteral("MEM-1"));
    QVERIFY(remembered.has_value());
    QCOMPARE(remembered->port, path);
    QCOMPARE(remembered->baud, 230400);
    QCOMPARE(remembered->startupCommands, QStringList{"RATE 500"});
    ui::AddBoardDialog dialog;
    auto* units = dialog.findChild<QComboBox*>(QStringLiteral("rememberedUnitCombo"));
    QVERIFY(units != nullptr);
    units->setCurrentIndex(units->findText(QStringLiteral("MEM-1")));
    const ui::BenchBoardSettings offered = dialog.boardSettings();
    QCOMPARE(offered.port, path);
    QCOMPARE(offered.baud, 230400);
    QCOMPARE(offered.startupCommands, QStringList{"RATE 500"});
}

void TestBoardBench::samePortTwiceIsRefused() {
    ui::MainWindow window;
    ui::BoardBench& bench = window.boardBench()->bench();
    const QString path = startSim("twice", {});
    QVERIFY(!path.isEmpty());
    QCOMPARE(bench.addBoard(port(path)), QString());
    QCOMPARE(bench.addBoard(port(path)),
             path + QStringLiteral(" is on the bench already (board 1): each port once."));
    // The link's target is the same board.
    const QString target = QFileInfo(path).symLinkTarget();
    QVERIFY(target.startsWith("/dev/pts/"));
    QCOMPARE(bench.addBoard(port(target)),
             target + QStringLiteral(" is on the bench already (board 1): each port once."));
    // Simulated boards are boards of their own; the ninth is refused.
    ui::BenchBoardSettings simulated = port(QString::fromLatin1(serial::kSimulatedPortName));
    for (int b = 1; b < ui::BoardBench::kMaxBoards; ++b) {
        QCOMPARE(bench.addBoard(simulated), QString());
    }
    QCOMPARE(bench.addBoard(simulated),
             QStringLiteral("The bench holds 8 boards; remove one before adding Simulated "
                            "IMUTester."));
    QCOMPARE(bench.count(), 8);
    QCOMPARE(window.boardBench()->list()->model()->rowCount(), 8);
}

// A port that is there when added and gone when the bench starts: that board fails with one
// line naming its port; the other records.
void TestBoardBench::portGoneAtConnectFailsAlone() {
    ui::MainWindow window;
    window.setRecordingFolder(dir_->filePath("out"));
    ui::BoardBench& bench = window.boardBench()->bench();
    bench.setTickInterval(50);
    QSignalSpy failures(&bench, &ui::BoardBench::failed);
    const QString gone = startSim("gone", {});
    const QString present = startSim("present", {"--name", "PRESENT-1"});
    QVERIFY(!gone.isEmpty() && !present.isEmpty());
    QCOMPARE(bench.addBoard(port(gone)), QString());
    QCOMPARE(bench.addBoard(port(present)), QString());
    sims_[0]->terminate();
    QVERIFY(sims_[0]->waitForFinished(5000));
    QFile::remove(gone); // the link goes with the board
    bench.setPlannedSeconds(1);
    bench.startAll();
    QVERIFY(QTest::qWaitFor([&] { return !bench.anyRunning(); }, 20000));
    QTest::qWait(100);
    QCOMPARE(bench.board(0)->state(), BenchBoard::State::Failed);
    QCOMPARE(failures.count(), 1);
    QCOMPARE(failures[0][0].toInt(), 0);
    const QString message = failures[0][1].toString();
    QVERIFY2(message.startsWith("gone (" + gone + "): "), qPrintable(message));
    QVERIFY(!message.contains('\n'));
    QCOMPARE(bench.board(1)->state(), BenchBoard::State::Ended);
    compareWithLog(bench.board(1)->recordingPath(), dir_->filePath("present.log"));
    QCOMPARE(QDir(dir_->filePath("out")).entryList(QStringList{"*.csv"}).size(), 1);
}

// A port that opens and sends nothing (no banner, no rows): marked in the list, no recording
// made for it, the other board unaffected; Stop All ends it.
void TestBoardBench::silentBoardIsMarked() {
    const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
    QVERIFY(master >= 0);
    QVERIFY(::grantpt(master) == 0 && ::unlockpt(master) == 0);
    const QString silent = QString::fromLocal8Bit(::ptsname(master));
    ui::MainWindow window;
    window.setRecordingFolder(dir_->filePath("out"));
    ui::BoardBenchPanel& panel = *window.boardBench();
    ui::BoardBench& bench = panel.bench();
    bench.setTickInterval(50);
    QSignalSpy failures(&bench, &ui::BoardBench::failed);
    const QString present = startSim("talks", {"--name", "TALKS-1"});
    QVERIFY(!present.isEmpty());
    QCOMPARE(bench.addBoard(port(silent)), QString());
    QCOMPARE(bench.addBoard(port(present)), QString());
    bench.startAll();
    QVERIFY(QTest::qWaitFor([&] { return bench.board(0)->state() == BenchBoard::State::Silent; },
                            10000));
    QVERIFY2(cell(panel, 0, ui::BoardListModel::State).startsWith("Connected, nothing received"),
             qPrintable(cell(panel, 0, ui::BoardListModel::State)));
    QCOMPARE(cell(panel, 0, ui::BoardListModel::Rows), QStringLiteral("0"));
    QVERIFY(bench.board(1)->counters().recordedRows > 1000);
    panel.stopAll();
    ::close(master);
    QCOMPARE(failures.count(), 0);
    QVERIFY(bench.board(0)->recordingPath().isEmpty());
    QCOMPARE(QDir(dir_->filePath("out")).entryList(QStringList{"*.csv"}).size(), 1);
    compareWithLog(bench.board(1)->recordingPath(), dir_->filePath("talks.log"));
}

// A board that streams data lines and never a banner (nor answers ID): after the header wait
// it records with the default scales, marked so in the list, named by its port; every line it
// sent is a row.
void TestBoardBench::boardWithoutBannerRecordsWithDefaults() {
    const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
    QVERIFY(master >= 0);
    QVERIFY(::grantpt(master) == 0 && ::unlockpt(master) == 0);
    const QString pts = QString::fromLocal8Bit(::ptsname(master));
    ui::MainWindow window;
    window.setRecordingFolder(dir_->filePath("out"));
    ui::BoardBenchPanel& panel = *window.boardBench();
    ui::BoardBench& bench = panel.bench();
    bench.setTickInterval(50);
    QCOMPARE(bench.addBoard(port(pts)), QString());
    bench.startAll();
    QVERIFY(QTest::qWaitFor(
        [&] { return bench.board(0)->state() == BenchBoard::State::Connecting; }, 10000));
    int sent = 0;
    QTimer writer; // 100 lines every 20 ms: about 5 kHz of device time, no banner
    QObject::connect(&writer, &QTimer::timeout, [&] {
        QByteArray lines;
        for (int i = 0; i < 100; ++i, ++sent) {
            const QByteArray body = "D," + QByteArray::number(sent) + "," +
                                    QByteArray::number(sent * 1000) + ",1,2,256,3,4,5,6,7,8";
            char sum = 0;
            for (const char c : body) {
                sum = static_cast<char>(sum ^ c);
            }
            lines += body + "*" +
                     QByteArray::number(static_cast<uchar>(sum), 16).rightJustified(2, '0') + "\n";
        }
        (void)::write(master, lines.constData(), static_cast<size_t>(lines.size()));
    });
    // The port opened and configured (the session says Connected once its transport is made), not
    // a fixed 200 ms: lines written before would meet the port unconfigured.
    QVERIFY(QTest::qWaitFor(
        [&] {
            return bench.board(0)->session() != nullptr &&
                   bench.board(0)->session()->state() == acquisition::SessionState::Connected;
        },
        10000));
    writer.start(20);
    QVERIFY(QTest::qWaitFor([&] { return bench.board(0)->state() == BenchBoard::State::NoBanner; },
                            10000));
    QCOMPARE(cell(panel, 0, ui::BoardListModel::State),
             QStringLiteral("Recording, no banner (default scales)"));
    writer.stop();
    // The last lines read and recorded (a fixed 300 ms could end the session before a loaded
    // machine's reader had them).
    QVERIFY(QTest::qWaitFor(
        [&] { return bench.board(0)->session()->counters().recordedRows == std::uint64_t(sent); },
        10000));
    panel.stopAll();
    ::close(master);
    const BenchBoard& board = *bench.board(0);
    QCOMPARE(board.unit(), QFileInfo(pts).fileName());
    const io::TextTable rec = io::loadTextTable(board.recordingPath().toStdString());
    QVERIFY(rec.warnings.empty());
    QCOMPARE(static_cast<int>(rec.rows), sent); // held during the header wait, none lost
    QCOMPARE(rec.columns[rec.indexOf("seq")][0], 0.0);
    QCOMPARE(rec.columns[rec.indexOf("az")][rec.rows - 1], 256.0);
    QCOMPARE(board.counters().decoder.gaps, std::uint64_t{0});
}

// Eight boards, and the files reach the most the disk takes (a file size limit, RLIMIT_FSIZE:
// the write fails as on a full disk, for any user): the fastest board's recording fails, said
// once with the reason; every other board's file keeps every row it had.
void TestBoardBench::diskFillingStopsOneBoardOnce() {
    constexpr rlim_t kLimit = 512 * 1024;
    ui::MainWindow window;
    window.setRecordingFolder(dir_->filePath("out"));
    ui::BoardBench& bench = window.boardBench()->bench();
    bench.setTickInterval(20);
    QSignalSpy failures(&bench, &ui::BoardBench::failed);
    for (int b = 0; b < 8; ++b) {
        ui::BenchBoardSettings s = port(QString::fromLatin1(serial::kSimulatedPortName));
        s.simulator.pollHz = 1000.0;
        s.simulator.seed = static_cast<std::uint64_t>(b + 1);
        s.simulatorSpeed = b == 0 ? 20.0 : 1.0; // board 0 fills its file first
        QCOMPARE(bench.addBoard(s), QString());
    }
    rlimit saved{};
    QVERIFY(::getrlimit(RLIMIT_FSIZE, &saved) == 0);
    std::signal(SIGXFSZ, SIG_IGN); // the write fails with EFBIG instead of the signal
    rlimit limited = saved;
    limited.rlim_cur = kLimit;
    QVERIFY(::setrlimit(RLIMIT_FSIZE, &limited) == 0);
    bench.startAll();
    const bool failed = QTest::qWaitFor(
        [&] { return bench.board(0)->state() == BenchBoard::State::Failed; }, 20000);
    bench.stopAll(); // before the others reach the limit
    QVERIFY(::setrlimit(RLIMIT_FSIZE, &saved) == 0);
    std::signal(SIGXFSZ, SIG_DFL);
    QVERIFY(failed);
    QTest::qWait(100);
    QCOMPARE(failures.count(), 1);
    QCOMPARE(failures[0][0].toInt(), 0);
    const QString message = failures[0][1].toString();
    QVERIFY2(message.contains("cannot write recording " + bench.board(0)->recordingPath()) &&
                 message.contains("File too large"),
             qPrintable(message));
    QFile cut(bench.board(0)->recordingPath());
    QVERIFY(cut.open(QIODevice::ReadOnly));
    const QByteArray bytes = cut.readAll();
    QVERIFY(bytes.size() <= qsizetype(kLimit) && bytes.endsWith('\n'));
    for (int b = 1; b < 8; ++b) {
        const BenchBoard& board = *bench.board(b);
        QCOMPARE(board.state(), BenchBoard::State::Ended);
        QVERIFY(board.counters().storeError.empty());
        const io::TextTable rec = io::loadTextTable(board.recordingPath().toStdString());
        QVERIFY(rec.warnings.empty());
        QVERIFY(rec.rows > 0);
        QCOMPARE(static_cast<std::uint64_t>(rec.rows), board.counters().recordedRows);
        const auto& seq = rec.columns[rec.indexOf("seq")];
        for (std::size_t i = 1; i < rec.rows; ++i) {
            QCOMPARE(seq[i] - seq[i - 1], 1.0);
        }
    }
}

// Issue 26: the bench board shown has its temperature strip under the time series, as the
// window's own connection has. A board warming up (imutester-sim --thermal warmup) records
// temp_c; selecting it shows the strip over its store's column, its block means within the
// column's range; selecting a board without a thermometer hides the strip again.
void TestBoardBench::shownBoardShowsItsTemperature() {
    ui::MainWindow window;
    window.resize(test::shotSize());
    window.show(); // the strip's visibility is asked; the screenshot (IMUTESTER_SHOTS)
    window.findChild<QDockWidget*>(QStringLiteral("boardBenchDock"))->show();
    window.setRecordingFolder(dir_->filePath("out"));
    ui::BoardBenchPanel& panel = *window.boardBench();
    ui::BoardBench& bench = panel.bench();
    bench.setTickInterval(50);
    const QStringList paths = startSims(
        {{"warm", "--poll-rate", "100", "--name", "GY80-021", "--seed", "3", "--thermal", "warmup"},
         {"cold", "--poll-rate", "100", "--name", "GY80-022", "--seed", "4"}});
    for (const QString& path : paths) {
        QVERIFY(!path.isEmpty());
        QCOMPARE(panel.addBoard(port(path)), QString());
    }
    panel.startAll();
    BenchBoard& warm = *bench.board(0);
    BenchBoard& cold = *bench.board(1);
    QVERIFY(QTest::qWaitFor([&] { return warm.counters().temperatureReadings >= 2; }, 15000));
    QVERIFY(QTest::qWaitFor([&] { return cold.counters().recordedRows >= 100; }, 15000));
    ui::TemperatureTrace* strip = window.temperatureTrace();
    panel.list()->selectRow(0);
    QVERIFY(QTest::qWaitFor(
        [&] { return strip->isVisible() && !strip->busy() && strip->graph()->dataCount() >= 2; },
        10000));
    const std::shared_ptr<const store::SampleStore> store = warm.session()->history();
    QVERIFY(store != nullptr);
    const auto* thermal = window.findChild<ui::BenchThermal*>();
    QVERIFY(thermal != nullptr);
    QCOMPARE(thermal->traced(), store.get());
    test::shoot(window, QStringLiteral("bench-temperature-strip"));
    const int column = store->columnIndex("temp_c");
    QVERIFY(column >= 0);
    std::vector<double> temp(store->rows());
    store->read(static_cast<std::size_t>(column), 0, std::span<double>(temp));
    const auto [low, high] = std::minmax_element(temp.begin(), temp.end());
    QVERIFY2(*low >= 20.0 && *high <= 30.0, qPrintable(QString("%1 to %2").arg(*low).arg(*high)));
    const auto [drawnLow, drawnHigh] = strip->span();
    QVERIFY2(drawnLow >= *low - 1e-9 && drawnHigh <= *high + 1e-9 && drawnHigh >= drawnLow,
             qPrintable(QString("drawn %1 to %2 of %3 to %4")
                            .arg(drawnLow)
                            .arg(drawnHigh)
                            .arg(*low)
                            .arg(*high)));
    // A board without a temperature: no strip, not the other board's.
    QCOMPARE(cold.session()->history()->columnIndex("temp_c"), -1);
    panel.list()->selectRow(1);
    QVERIFY(QTest::qWaitFor([&] { return !strip->isVisible(); }, 5000));
    QTest::qWait(300); // display ticks of the cold board: the strip stays hidden
    QVERIFY(!strip->isVisible());
    QCOMPARE(thermal->traced(), nullptr);
    panel.stopAll();
}

// Issue 24 item 2: the bench board shown is the window's subject: the title names its unit,
// and the exports (image, Allan table, time series) are its data, proposed under its
// recording's name. Two in-process boards, GY80-101 at 250 Hz and GY80-102 at 500 Hz; about 1.5 s.
void TestBoardBench::shownBoardIsWhatTheWindowExports() {
    ui::MainWindow window;
    ui::BoardBenchPanel& panel = *window.boardBench();
    ui::BoardBench& bench = arrangeBench(window, dir_->filePath("out"));
    const QStringList units{QStringLiteral("GY80-101"), QStringLiteral("GY80-102")};
    for (int b = 0; b < 2; ++b) {
        ui::BenchBoardSettings s = port(QString::fromLatin1(serial::kSimulatedPortName));
        s.simulator.pollHz = b == 0 ? 250.0 : 500.0;
        s.simulator.seed = static_cast<std::uint64_t>(b + 1);
        s.simulator.name = units[b].toStdString();
        QCOMPARE(bench.addBoard(s), QString());
    }
    window.show();
    QCOMPARE(window.windowTitle(), QStringLiteral("IMUTester"));
    panel.startAll();
    const BenchBoard& second = *bench.board(1);
    QVERIFY(QTest::qWaitFor(
        [&] {
            return second.counters().recordedRows >= 300 && !second.recordingPath().isEmpty() &&
                   second.unit() == units[1];
        },
        10000));
    panel.list()->selectRow(1);
    QCOMPARE(window.windowTitle(),
             QStringLiteral("IMUTester \u2014 GY80-102 (bench board 2 of 2)"));
    QVERIFY(QTest::qWaitFor([&] { return !window.allanView()->result().channels.empty(); }, 10000));
    window.findChild<QDockWidget*>(QStringLiteral("boardBenchDock"))->show();
    test::shoot(window, QStringLiteral("bench-board-2-shown"));
    panel.stopAll();
    QVERIFY(QTest::qWaitFor(
        [&] { return panel.views().buffer().size() == second.counters().recordedRows; }, 5000));
    const QString stem = QFileInfo(second.recordingPath()).completeBaseName();
    QVERIFY2(stem.startsWith(units[1] + QLatin1Char('-')), qPrintable(stem));
    const QString proposed = window.proposedExportName(QStringLiteral("svg"));
    QVERIFY2(proposed.startsWith(stem + QLatin1Char('_')), qPrintable(proposed));
    const QString image = dir_->filePath(proposed);
    QCOMPARE(
        window.exportImage(image, ui::ImageExportDialog::Target::WholeView, QSize(800, 500), 96.0),
        QString());
    QVERIFY(QFileInfo(image).size() > 1000);
    const QString table = dir_->filePath(window.proposedExportName(QStringLiteral("csv")));
    QCOMPARE(window.exportAllanTable(table), QString());
    QFile tableFile(table);
    QVERIFY(tableFile.open(QIODevice::ReadOnly));
    QVERIFY(QString::fromUtf8(tableFile.readAll())
                .contains(QStringLiteral("# source: ") + second.recordingPath()));
    // The time series written is board 2's: its rows, 2 ms apart.
    QSignalSpy exported(&window, &ui::MainWindow::timeSeriesExported);
    const QString series = dir_->filePath(QStringLiteral("series.csv"));
    window.exportTimeSeries(series, false);
    QVERIFY(exported.count() == 1 || exported.wait(5000));
    QCOMPARE(exported.last().at(1).toString(), QString());
    const io::TextTable written = io::loadTextTable(series.toStdString());
    QCOMPARE(static_cast<std::uint64_t>(written.rows), second.counters().recordedRows);
    const auto& t = written.columns[0];
    QVERIFY(std::abs((t.back() - t.front()) / double(written.rows - 1) - 0.002) < 1e-6);
    // The other board selected: the title follows.
    panel.list()->selectRow(0);
    QCOMPARE(window.windowTitle(),
             QStringLiteral("IMUTester \u2014 GY80-101 (bench board 1 of 2)"));
    // A file opened once the boards ended replaces the board shown: its name, its rows.
    const QString file = test::writeNineAxes(*dir_);
    QVERIFY(test::openAndAnalyse(window, file));
    QCOMPARE(window.windowTitle(), QStringLiteral("IMUTester \u2014 nine_axes.csv"));
    QVERIFY(window.proposedExportName(QStringLiteral("png")).startsWith("nine_axes_"));
    QCOMPARE(panel.views().shown(), -1);
}

// Issue 26 item 2: the Thermal tab analyses the bench board shown, not the window's own
// session: two in-process boards of the same seed at 10 Hz in a room cycling by +-2 degC every
// 5 minutes (no bias walk) whose gyro temperature coefficients differ by a factor of 4; the
// tab's fitted coefficient of each gyro axis is its board's within four sigmas, and follows
// the board shown there and back; a board without a thermometer gets the tab's empty state.
// 660 s of device time (the fit needs 20 blocks of 30 s) at 300x, about 3 s.
void TestBoardBench::thermalTabFollowsTheShownBoard() {
    ui::MainWindow window;
    ui::BoardBenchPanel& panel = *window.boardBench();
    ui::BoardBench& bench = arrangeBench(window, dir_->filePath("out"));
    window.show();
    window.findChild<QDockWidget*>(QStringLiteral("boardBenchDock"))->show();
    std::vector<std::array<double, 3>> truth;
    for (int b = 0; b < 3; ++b) {
        ui::BenchBoardSettings s = port(QString::fromLatin1(serial::kSimulatedPortName));
        s.simulator.pollHz = 10.0;
        s.simulator.accelOdrHz = 100.0;
        s.simulator.gyroOdrHz = 100.0;
        s.simulator.seed = 5;
        s.simulator.name = "GY80-20" + std::to_string(b + 1);
        s.simulator.biasWalk = false;
        s.simulator.thermal.ambient = b < 2; // the third has no thermometer read
        s.simulator.thermal.ambientAmplitudeC = 2.0;
        s.simulator.thermal.ambientPeriodS = 300.0;
        s.simulator.thermal.coefficientScale = b == 0 ? 1.0 : 4.0;
        s.simulatorSpeed = 300.0;
        truth.push_back(sim::Board(s.simulator).thermal().gyroCoefficient());
        QCOMPARE(bench.addBoard(s), QString());
    }
    panel.startAll();
    QVERIFY(QTest::qWaitFor(
        [&] {
            for (int b = 0; b < 3; ++b) {
                if (bench.board(b)->counters().recordedRows < 6600) {
                    return false;
                }
            }
            return true;
        },
        20000));
    auto* tables = window.allanView()->findChild<ui::NoiseTermsTable*>();
    QVERIFY(tables != nullptr);
    QSignalSpy analysed(window.thermal(), &ui::ThermalController::analysed);
    const auto fitted = [&](int board) {
        const analysis::ThermalReport& report = window.thermal()->report();
        QVERIFY(report.hasTemperature);
        int checked = 0;
        for (const analysis::ThermalAxis& axis : report.axes) {
            const int k = axis.column == "gx"   ? 0
                          : axis.column == "gy" ? 1
                          : axis.column == "gz" ? 2
                                                : -1;
            if (k < 0) {
                continue;
            }
            const QString said = QString("board %1 %2: %3 +- %4, truth %5 (the other's %6)")
                                     .arg(board + 1)
                                     .arg(QString::fromStdString(axis.column))
                                     .arg(axis.coefficient.value)
                                     .arg(axis.coefficient.sigma)
                                     .arg(truth[board][k])
                                     .arg(truth[1 - board][k]);
            qInfo("%s", qPrintable(said));
            QVERIFY2(axis.coefficient.valid, axis.coefficient.why.c_str());
            QVERIFY2(std::abs(axis.coefficient.value - truth[board][k]) <
                         4.0 * axis.coefficient.sigma,
                     qPrintable(said));
            QVERIFY2(std::abs(axis.coefficient.value - truth[1 - board][k]) >
                         4.0 * axis.coefficient.sigma,
                     qPrintable(said));
            ++checked;
        }
        QCOMPARE(checked, 3);
    };
    // The tab chosen with board 1 shown, then board 2 shown, then board 1 again.
    panel.list()->selectRow(0);
    tables->setCurrentWidget(window.thermalView());
    QVERIFY(analysed.wait(20000) || analysed.count() > 0);
    fitted(0);
    if (QTest::currentTestFailed()) {
        return;
    }
    const auto* thermal = window.findChild<ui::BenchThermal*>();
    QCOMPARE(thermal->analysed(), bench.board(0)->session()->history().get());
    for (const int b : {1, 0}) {
        analysed.clear();
        panel.list()->selectRow(b);
        QVERIFY(analysed.wait(20000));
        QCOMPARE(thermal->analysed(), bench.board(b)->session()->history().get());
        fitted(b);
        if (QTest::currentTestFailed()) {
            return;
        }
    }
    test::shoot(window, QStringLiteral("bench-thermal-tab"));
    // The board without a thermometer: the tab's empty state, not board 1's figures.
    QSignalSpy handed(thermal, &ui::BenchThermal::analysing);
    panel.list()->selectRow(2);
    QVERIFY(handed.count() > 0 || handed.wait(5000));
    QCOMPARE(thermal->analysed(), nullptr);
    QVERIFY(!window.thermal()->report().hasTemperature);
    QVERIFY(window.thermal()->report().axes.empty());
    QCOMPARE(window.thermalView()->cellText(0, 0), QString());
    panel.stopAll();
}

// Issue 26 item 0, live: the bench board shown is searched for motion. Two in-process boards
// at 200 Hz, 20 times faster than real time: the first turned twice (3-4.5 s, 7.5-8.5 s of its
// time), the second still. Shown, the first has its two segments within 0.5 s of the turns and
// the banner; the second shown clears them and shows none of its own; the first shown again
// has its segments back (its tracker kept). About 1.5 s.
void TestBoardBench::shownBoardIsSearchedForMotion() {
    ui::MainWindow window;
    ui::BoardBenchPanel& panel = *window.boardBench();
    ui::BoardBench& bench = arrangeBench(window, dir_->filePath("out"));
    window.show();
    ui::LiveMotion& motion = *window.liveMotion();
    motion.setSearchInterval(150);
    motion.setSearchSpan(4.0);
    const std::vector<analysis::TimeSegment> turns{{3.0, 4.5}, {7.5, 8.5}};
    for (int b = 0; b < 2; ++b) {
        ui::BenchBoardSettings s = port(QString::fromLatin1(serial::kSimulatedPortName));
        s.simulator.pollHz = 200.0;
        s.simulator.seed = static_cast<std::uint64_t>(40 + b);
        s.simulator.name = "GY80-30" + std::to_string(b + 1);
        if (b == 0) {
            s.simulator.handling = {
                {turns[0].startS, turns[0].seconds(), sim::Pose{10.0, 35.0, 30.0}},
                {turns[1].startS, turns[1].seconds(), sim::Pose{10.0, -20.0, 30.0}}};
        }
        s.simulatorSpeed = 20.0;
        QCOMPARE(bench.addBoard(s), QString());
    }
    panel.startAll();
    QVERIFY(
        QTest::qWaitFor([&] { return bench.board(0)->session()->history() != nullptr; }, 10000));
    const std::shared_ptr<const store::SampleStore> handled = bench.board(0)->session()->history();
    QVERIFY(QTest::qWaitFor([&] { return handled->rows() > 0; }, 10000));
    double firstUs = 0.0;
    handled->read(static_cast<std::size_t>(handled->columnIndex("t_us")), 0,
                  std::span<double>(&firstUs, 1));
    const double first = firstUs * 1e-6;
    QVERIFY(first < turns[0].startS - 1.0);
    panel.list()->selectRow(0);
    QVERIFY(QTest::qWaitFor([&] { return first + motion.motion().durationS >= 11.0; }, 15000));
    const auto check = [&] {
        const analysis::MotionReport& found = motion.motion();
        QCOMPARE(found.moving.size(), turns.size());
        for (std::size_t i = 0; i < turns.size(); ++i) {
            const QString said = QString("turn %1: found %2-%3 s, true %4-%5 s")
                                     .arg(i)
                                     .arg(found.moving[i].startS)
                                     .arg(found.moving[i].endS)
                                     .arg(turns[i].startS - first)
                                     .arg(turns[i].endS - first);
            qInfo("%s", qPrintable(said));
            QVERIFY2(std::abs(found.moving[i].startS - (turns[i].startS - first)) <= 0.5 &&
                         std::abs(found.moving[i].endS - (turns[i].endS - first)) <= 0.5,
                     qPrintable(said));
        }
        QVERIFY(motion.banner()->isVisible());
        QVERIFY(!motion.shadedSpans().empty());
    };
    check();
    if (QTest::currentTestFailed()) {
        return;
    }
    test::shoot(window, QStringLiteral("bench-live-motion"));
    // The still board: nothing of the first, nothing of its own.
    panel.list()->selectRow(1);
    QVERIFY(motion.motion().moving.empty());
    QVERIFY(motion.shadedSpans().empty());
    QVERIFY(!motion.banner()->isVisible());
    const std::uint64_t searches = motion.searches();
    QVERIFY(QTest::qWaitFor([&] { return motion.searches() >= searches + 3; }, 10000));
    QVERIFY(QTest::qWaitFor([&] { return motion.motion().examined; }, 5000));
    QVERIFY2(motion.motion().moving.empty(),
             qPrintable(QString::fromStdString(motion.motion().summary())));
    QVERIFY(motion.shadedSpans().empty());
    QVERIFY(!motion.banner()->isVisible());
    // The first again: its segments, though they lie before the span its next search reads.
    panel.list()->selectRow(0);
    check();
    panel.stopAll();
}

QTEST_MAIN(TestBoardBench)
#include "tst_board_bench.moc"
