// End-to-end acceptance of issue #5: imutester-sim on a pseudo-terminal, recorded by
// imutester-cli record, checked against the simulator's own log of what it sent.
#include "io/TextTable.h"
#include "store/TableImport.h"

#include <QtTest>

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>

#include <cctype>
#include <csignal>
#include <fcntl.h>
#include <map>
#include <poll.h>
#include <set>
#include <sys/ioctl.h>
#include <unistd.h>

using namespace imutester;

namespace {

const QString kBin = QStringLiteral(IMUTESTER_BIN_DIR);

struct Summary {
    int exitCode = -1;
    QJsonObject json;
    QString stderrText;
};

// The data rows a recording holds so far (its lines that begin with a digit), counted after the
// first line containing `after` if it is given (0 while there is none), read while the recorder
// writes it (whole lines only): what the suite waits for instead of a time.
int rowsIn(const QString& file, const QByteArray& after = {}) {
    QFile f(file);
    if (!f.open(QIODevice::ReadOnly)) {
        return 0;
    }
    const QByteArray text = f.readAll();
    const qsizetype from = after.isEmpty() ? 0 : text.indexOf(after);
    if (from < 0) {
        return 0;
    }
    int rows = 0;
    for (const QByteArray& line : text.mid(from).split('\n')) {
        rows += !line.isEmpty() && std::isdigit(static_cast<unsigned char>(line[0])) ? 1 : 0;
    }
    return rows;
}

// Whether a file (a recording being written) holds `text`.
bool contains(const QString& file, const QByteArray& text) {
    QFile f(file);
    return f.open(QIODevice::ReadOnly) && f.readAll().contains(text);
}

// Whether the host has read all a pseudo-terminal holds (by a slave's descriptor): its input
// queue seen empty ten times 20 ms apart, as more may wait behind a full queue, or in the
// simulator's own buffer for a loaded machine to give it the time to write (three times 10 ms
// apart missed the half line in an asan run at a load of 12).
bool readByTheHost(int slave) {
    for (int k = 0; k < 10; ++k) {
        int queued = -1;
        if (::ioctl(slave, FIONREAD, &queued) != 0 || queued != 0) {
            return false;
        }
        QTest::qSleep(20);
    }
    return true;
}

// How long the suite waits for the recorder or a simulator to get somewhere: the asan build on a
// loaded machine runs several times slower, and a wait returns as soon as its condition holds.
constexpr int kWaitMs = 60000;

} // namespace

class TestBoardLink : public QObject {
    Q_OBJECT
private slots:
    void init();
    void cleanup();
    void everySequenceNumberOnceAt1kHz();
    void corruptedLinesAreExactlyTheRowsLost();
    void simulatorKilledMidLineLeavesALoadableRecording();
    void recorderKilledLosesAtMostOneSecond();
    void magnetometerAt15HzPolledAt75HzRepeatsInRunsOfFive();
    void boardBackAfterUnplugResumesTheSameRecording();
    void anotherBoardOnTheLinkIsNotRecorded();
    void hostCommandsReconfigureTheBoard();
    void genericBoardOnAVirtualPort();
    void portsListsThePorts();
    void badPortsAreOneLineErrors_data();
    void badPortsAreOneLineErrors();

private:
    void startSim(QProcess& sim, const QStringList& args);
    void startRecord(QProcess& record, const QStringList& extra = {});
    Summary finishRecord(QProcess& record, int timeoutMs = 120000);
    QString path(const QString& name) const { return dir_->filePath(name); }

    std::unique_ptr<QTemporaryDir> dir_;
    QString link_;
};

void TestBoardLink::init() {
    dir_ = std::make_unique<QTemporaryDir>();
    QVERIFY(dir_->isValid());
    link_ = path("board");
}

void TestBoardLink::cleanup() {
    dir_.reset();
}

void TestBoardLink::startSim(QProcess& sim, const QStringList& args) {
    sim.setProgram(kBin + "/imutester-sim");
    sim.setArguments(QStringList{"--link", link_, "--log", path("sim.csv")} + args);
    sim.start();
    QVERIFY(sim.waitForStarted());
    // The simulator prints the pseudo-terminal's path once the link exists.
    QVERIFY(sim.waitForReadyRead(kWaitMs));
    QVERIFY(sim.readLine().startsWith("/dev/pts/"));
    QVERIFY(QFileInfo(link_).isSymLink());
}

void TestBoardLink::startRecord(QProcess& record, const QStringList& extra) {
    record.setProgram(kBin + "/imutester-cli");
    record.setArguments(QStringList{"record", "--port", link_, "--output", path("rec.csv"),
                                    "--format", "json", "--give-up", "1"} +
                        extra);
    record.start();
    QVERIFY(record.waitForStarted());
}

Summary TestBoardLink::finishRecord(QProcess& record, int timeoutMs) {
    Summary s;
    if (!record.waitForFinished(timeoutMs)) {
        record.kill();
        record.waitForFinished();
        return s;
    }
    s.exitCode = record.exitCode();
    s.json = QJsonDocument::fromJson(record.readAllStandardOutput()).object();
    s.stderrText = QString::fromLocal8Bit(record.readAllStandardError());
    return s;
}

void TestBoardLink::everySequenceNumberOnceAt1kHz() {
    QProcess sim;
    startSim(sim, {"--poll-rate", "1000", "--speed", "10", "--seed", "5"});
    QProcess record;
    // The recorder ends the run at 30 s of device time, as in the 15 Hz test below: a simulator
    // that ended it would close the pseudo-terminal on lines a loaded recorder had not read
    // (63 and 2913 of 30000 in two CI runs).
    startRecord(record, {"--duration", "30"});
    const Summary s = finishRecord(record);
    sim.terminate();
    QVERIFY(sim.waitForFinished(10000));
    QCOMPARE(s.exitCode, 0);
    QCOMPARE(s.json["rows"].toInt(), 30000);
    QCOMPARE(s.json["gaps"].toInt(), 0);
    QCOMPARE(s.json["rate_hz"].toDouble(), 1000.0);
    for (const QJsonValue v : s.json["malformed"].toObject()) {
        QCOMPARE(v.toInt(), 0);
    }
    const io::TextTable rec = io::loadTextTable(path("rec.csv").toStdString());
    const io::TextTable log = io::loadTextTable(path("sim.csv").toStdString());
    QCOMPARE(rec.rows, std::size_t{30000});
    QVERIFY(log.rows >= 30000); // the simulator ran on until it was stopped
    for (std::size_t i = 0; i < rec.rows; ++i) {
        QCOMPARE(rec.columns[0][i], log.columns[0][i]); // every sequence number, in order
    }
    QVERIFY(rec.warnings.empty());
    QCOMPARE(rec.headerValue("poll_hz"), std::string("1000"));
    QCOMPARE(rec.headerValue("port"), link_.toStdString());
    // The store beside the recording stands for it: opened without a parse, the same rows.
    {
        store::ImportOptions options;
        options.cacheFolder = path("cache").toStdString();
        const store::ImportedTable opened =
            store::importTable(path("rec.csv").toStdString(), options);
        QVERIFY(opened.fromCache);
        QCOMPARE(opened.table.rows, rec.rows);
        QCOMPARE(opened.table.header, rec.header);
        std::vector<double> gz(rec.rows);
        opened.store->read(static_cast<std::size_t>(opened.store->columnIndex("gz")), 0,
                           std::span<double>(gz));
        QVERIFY(gz == rec.columns[rec.indexOf("gz")]);
    }
    // Every sequence number once, in order, with the values the simulator sent.
    for (std::size_t i = 0; i < rec.rows; ++i) {
        QCOMPARE(rec.columns[0][i], double(i));
        for (std::size_t c = 0; c < 11; ++c) {
            if (rec.columns[c][i] != log.columns[c][i]) {
                QFAIL(qPrintable(QString("row %1 column %2: %3 recorded, %4 sent")
                                     .arg(i)
                                     .arg(QString::fromStdString(rec.names[c]))
                                     .arg(rec.columns[c][i])
                                     .arg(log.columns[c][i])));
            }
        }
    }
}

void TestBoardLink::corruptedLinesAreExactlyTheRowsLost() {
    QProcess sim;
    startSim(sim, {"--duration", "10", "--speed", "10", "--corrupt", "0.01", "--seed", "9"});
    QProcess record;
    startRecord(record);
    const Summary s = finishRecord(record);
    QVERIFY(sim.waitForFinished(10000));
    QCOMPARE(s.exitCode, 0);
    const io::TextTable log = io::loadTextTable(path("sim.csv").toStdString());
    const std::size_t corruptedColumn = log.indexOf("corrupted");
    std::set<double> damaged;
    for (std::size_t i = 0; i < log.rows; ++i) {
        if (log.columns[corruptedColumn][i] != 0.0) {
            damaged.insert(log.columns[0][i]);
        }
    }
    QVERIFY(damaged.size() > 50); // 1 % of 10000
    // Lines lost on the way (never read) say where, so that a failure tells a lost end of the
    // stream from a miscounted line.
    const io::TextTable rec = io::loadTextTable(path("rec.csv").toStdString());
    const std::set<double> recorded(rec.columns[0].begin(), rec.columns[0].end());
    QStringList lost;
    for (std::size_t i = 0; i < log.rows; ++i) {
        const double seq = log.columns[0][i];
        if (damaged.count(seq) == 0 && recorded.count(seq) == 0 && lost.size() < 10) {
            lost << QString::number(seq);
        }
    }
    QVERIFY2(lost.isEmpty(), qPrintable(QString("undamaged lines not recorded: seq %1 (of %2 sent)")
                                            .arg(lost.join(' '))
                                            .arg(log.rows)));
    int malformed = 0;
    for (const QJsonValue v : s.json["malformed"].toObject()) {
        malformed += v.toInt();
    }
    QCOMPARE(malformed, int(damaged.size()));
    QCOMPARE(s.json["rows"].toInt(), int(log.rows - damaged.size()));
    QCOMPARE(s.json["missing"].toInt(), int(damaged.size()));
    // Nothing else is lost: every undamaged line is in the recording, unchanged.
    std::size_t r = 0;
    for (std::size_t i = 0; i < log.rows; ++i) {
        if (damaged.count(log.columns[0][i]) != 0) {
            continue;
        }
        QCOMPARE(rec.columns[0][r], log.columns[0][i]);
        QCOMPARE(rec.columns[10][r], log.columns[10][i]);
        ++r;
    }
    QCOMPARE(r, rec.rows);
    // Each hole is marked in the file.
    std::size_t gapNotes = 0;
    for (const io::TableAnnotation& a : rec.annotations) {
        gapNotes += a.text.starts_with("gap: after seq") ? 1 : 0;
    }
    QCOMPARE(int(gapNotes), s.json["gaps"].toInt());
}

void TestBoardLink::simulatorKilledMidLineLeavesALoadableRecording() {
    QProcess sim;
    startSim(sim, {"--stall-mid-line-after", "2000", "--speed", "4"});
    QProcess record;
    startRecord(record);
    // Wait until the board has sent its 2000 lines and half of the next, and the recorder has read
    // them all (its file holds the 2000 rows, the pseudo-terminal nothing more), then kill it: a
    // fixed 300 ms for the reading was too short for a loaded machine, and closing the master
    // discards what the recorder had not read.
    QTRY_VERIFY_WITH_TIMEOUT(QFileInfo(path("sim.csv")).size() > 0 &&
                                 io::loadTextTable(path("sim.csv").toStdString()).rows == 2000,
                             kWaitMs);
    const int slave = ::open(QFile::symLinkTarget(link_).toLocal8Bit().constData(),
                             O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    QVERIFY(slave >= 0);
    QTRY_VERIFY_WITH_TIMEOUT(rowsIn(path("rec.csv")) == 2000 && readByTheHost(slave), kWaitMs);
    ::close(slave);
    ::kill(static_cast<pid_t>(sim.processId()), SIGKILL);
    sim.waitForFinished();
    // A killed simulator leaves its link behind, to a pseudo-terminal number that the next
    // simulator of a suite running beside this one may take: the recorder, retrying for its
    // second, would then record that board. Remove what the simulator would have removed.
    QFile::remove(link_);
    const Summary s = finishRecord(record);
    QCOMPARE(s.exitCode, 0);
    QCOMPARE(s.json["rows"].toInt(), 2000);
    QCOMPARE(s.json["malformed"].toObject()["partial"].toInt(), 1);
    const io::TextTable rec = io::loadTextTable(path("rec.csv").toStdString());
    QCOMPARE(rec.rows, std::size_t{2000});
    QVERIFY(rec.warnings.empty()); // no row cut short: the partial line never reached the file
    QCOMPARE(rec.columns[0].back(), 1999.0);
    QVERIFY(rec.annotations.back().text.starts_with("gap: disconnected at "));
}

void TestBoardLink::recorderKilledLosesAtMostOneSecond() {
    QProcess sim;
    startSim(sim, {"--poll-rate", "1000"});
    QProcess record;
    startRecord(record);
    // Killed once it has written two seconds of rows, however long it took to start (a fixed 3 s
    // left a slow start under 2000 rows sent: a CI-like asan run failed so); the board stopped
    // first, so that its log (every line it queued for the host) is what it had sent when the
    // recorder died, not what it sent until it saw the hangup.
    QVERIFY(QTest::qWaitFor([&] { return rowsIn(path("rec.csv")) >= 2000; }, kWaitMs));
    ::kill(static_cast<pid_t>(sim.processId()), SIGSTOP);
    ::kill(static_cast<pid_t>(record.processId()), SIGKILL);
    record.waitForFinished();
    const std::size_t sent = io::loadTextTable(path("sim.csv").toStdString()).rows;
    ::kill(static_cast<pid_t>(sim.processId()), SIGCONT);
    sim.terminate();
    sim.waitForFinished();
    const io::TextTable rec = io::loadTextTable(path("rec.csv").toStdString());
    QVERIFY2(rec.rows + 1000 >= sent && rec.rows <= sent,
             qPrintable(QString("%1 rows of %2 sent").arg(rec.rows).arg(sent)));
    QVERIFY(sent > 2000);
    QVERIFY(rec.warnings.empty());
}

void TestBoardLink::magnetometerAt15HzPolledAt75HzRepeatsInRunsOfFive() {
    QProcess sim;
    startSim(sim, {"--poll-rate", "75", "--mag-odr", "15", "--speed", "20"});
    QProcess record;
    // The recorder ends the run at 60 s of device time: a simulator that ended it would close
    // the pseudo-terminal on the lines a loaded machine's recorder had not read yet (352 of
    // 4500 in a CI run).
    startRecord(record, {"--duration", "60"});
    const Summary s = finishRecord(record);
    sim.terminate();
    QVERIFY(sim.waitForFinished(10000));
    QCOMPARE(s.exitCode, 0);
    QCOMPARE(s.json["rows"].toInt(), 4500);
    const io::TextTable rec = io::loadTextTable(path("rec.csv").toStdString());
    QCOMPARE(rec.headerValue("mag_odr_hz"), std::string("15"));
    const auto& mx = rec.columns[rec.indexOf("mx")];
    const auto& my = rec.columns[rec.indexOf("my")];
    const auto& mz = rec.columns[rec.indexOf("mz")];
    std::map<int, int> runs;
    int length = 1;
    for (std::size_t i = 1; i < rec.rows; ++i) {
        // Within one conversion (rows 5k to 5k+4) the three values are identical.
        if (i % 5 != 0) {
            QCOMPARE(mx[i], mx[i - 1]);
            QCOMPARE(my[i], my[i - 1]);
            QCOMPARE(mz[i], mz[i - 1]);
        }
        if (mx[i] == mx[i - 1] && my[i] == my[i - 1] && mz[i] == mz[i - 1]) {
            ++length;
        } else {
            ++runs[length];
            length = 1;
        }
    }
    ++runs[length];
    // Runs of exactly 5; a longer run is two conversions that read the same three values by
    // chance (2 mG noise is about 2 LSB per axis: a few per thousand), so always a multiple.
    int total = 0;
    for (const auto& [run, count] : runs) {
        QCOMPARE(run % 5, 0);
        total += count;
    }
    QVERIFY2(runs[5] >= total * 98 / 100, qPrintable(QString("%1 of %2").arg(runs[5]).arg(total)));
}

void TestBoardLink::boardBackAfterUnplugResumesTheSameRecording() {
    QProcess first;
    startSim(first, {"--poll-rate", "200"});
    QProcess record;
    record.setProgram(kBin + "/imutester-cli");
    // The recorder waits for the board for 20 s and is ended by the suite once the second board
    // is done: a give-up of 3 s from the unplug had to cover a slow machine's start of the second
    // simulator, and the recording ran on for it after the end.
    record.setArguments({"record", "--port", link_, "--output", path("rec.csv"), "--format", "json",
                         "--give-up", "20"});
    record.start();
    QVERIFY(record.waitForStarted());
    // Unplugged once the recording holds rows of the first board (a fixed 1.5 s could pass before
    // a loaded machine's recorder had connected).
    QVERIFY(QTest::qWaitFor([&] { return rowsIn(path("rec.csv")) >= 100; }, kWaitMs));
    first.terminate(); // unplugged
    QVERIFY(first.waitForFinished());
    QFile::rename(path("sim.csv"), path("sim1.csv"));
    QProcess second; // plugged back in: a board that powers up again
    startSim(second, {"--poll-rate", "200", "--duration", "2"});
    // It ends once the recorder has read its last line (app/sim's drain).
    QVERIFY(second.waitForFinished(kWaitMs));
    record.terminate(); // ends the recording with its summary
    const Summary s = finishRecord(record);
    QCOMPARE(s.exitCode, 0);
    QCOMPARE(s.json["connects"].toInt(), 2);
    const std::size_t firstRows = io::loadTextTable(path("sim1.csv").toStdString()).rows;
    const std::size_t secondRows = io::loadTextTable(path("sim.csv").toStdString()).rows;
    QCOMPARE(secondRows, std::size_t{400});
    const io::TextTable rec = io::loadTextTable(path("rec.csv").toStdString());
    QCOMPARE(rec.rows, firstRows + secondRows);
    QCOMPARE(s.json["rows"].toInt(), int(rec.rows));
    std::vector<std::string> notes;
    for (const io::TableAnnotation& a : rec.annotations) {
        notes.push_back(a.text.substr(0, a.text.find(" at ")));
        if (a.text.starts_with("gap: reconnected")) {
            QCOMPARE(a.row, firstRows);
        }
    }
    QVERIFY(notes.size() >= 3);
    QCOMPARE(notes[0], std::string("gap: disconnected"));
    QCOMPARE(notes[1], std::string("gap: reconnected"));
    // The new board counts from 0 again: marked as a restart, the file's counter stays monotonic.
    QVERIFY(notes[2].starts_with("gap: the board's counter restarted"));
    for (std::size_t i = 1; i < rec.rows; ++i) {
        QVERIFY(rec.columns[0][i] > rec.columns[0][i - 1]);
    }
}

// Issue 24: unit GY80-017 records, is unplugged, and GY80-018 comes up on the same link (a
// freed /dev/pts/N, a USB port that re-enumerates another board); then GY80-017 is back. The
// recording holds only GY80-017's rows, says once that the other board answered, and the
// summary counts what was read of the other (never more than its log says it sent). About 5 s.
void TestBoardLink::anotherBoardOnTheLinkIsNotRecorded() {
    QProcess first;
    startSim(first, {"--poll-rate", "200", "--name", "GY80-017", "--seed", "1"});
    QProcess record;
    record.setProgram(kBin + "/imutester-cli");
    record.setArguments({"record", "--port", link_, "--output", path("rec.csv"), "--format", "json",
                         "--give-up", "20"});
    record.start();
    QVERIFY(record.waitForStarted());
    // Each board stays until the recording shows it was there, not for a fixed time (1 s of the
    // first, 1.2 s of the other and 0.5 s after the return were each too short for a loaded
    // machine's recorder to connect, back off and read): 100 rows of GY80-017 first.
    QVERIFY(QTest::qWaitFor([&] { return rowsIn(path("rec.csv")) >= 100; }, kWaitMs));
    first.terminate(); // unplugged
    QVERIFY(first.waitForFinished());
    QFile::rename(path("sim.csv"), path("sim1.csv"));
    QProcess other;
    startSim(other, {"--poll-rate", "200", "--name", "GY80-018", "--seed", "2"});
    // The other board: the recording says it answered, and it sent 10 lines to the recorder's
    // connections (its log holds only what it sent while a host had the port open).
    QVERIFY(QTest::qWaitFor([&] { return contains(path("rec.csv"), "# gap: another board"); },
                            kWaitMs));
    QVERIFY(QTest::qWaitFor([&] { return rowsIn(path("sim.csv")) >= 10; }, kWaitMs));
    other.terminate();
    QVERIFY(other.waitForFinished());
    QFile::rename(path("sim.csv"), path("other.csv"));
    QProcess back;
    startSim(back, {"--poll-rate", "200", "--name", "GY80-017", "--seed", "3"});
    // Back when the recording says so (after the recorder's backoff, up to 2 s here), then 60 of
    // its rows in the file (the recorder writes every 250 ms).
    QVERIFY(QTest::qWaitFor([&] { return rowsIn(path("rec.csv"), "# gap: reconnected") >= 60; },
                            kWaitMs));
    record.terminate(); // ends the recording with its summary
    const Summary s = finishRecord(record);
    back.terminate();
    QVERIFY(back.waitForFinished());
    QCOMPARE(s.exitCode, 0);
    const io::TextTable otherLog = io::loadTextTable(path("other.csv").toStdString());
    const int foreignRows = s.json["foreign_rows"].toInt(-1);
    QVERIFY2(foreignRows > 0 && foreignRows <= int(otherLog.rows),
             qPrintable(QString::number(foreignRows)));
    QVERIFY(s.json["connects"].toInt() >= 3);
    QVERIFY2(s.stderrText.contains("another board answered on the port after a reconnection"),
             qPrintable(s.stderrText));
    // Every row recorded is one GY80-017 sent (its two runs' logs), none of GY80-018's.
    const auto rowsOf = [](const io::TextTable& t) {
        std::set<std::vector<double>> rows;
        for (std::size_t i = 0; i < t.rows; ++i) {
            std::vector<double> row;
            for (const char* axis : {"ax", "ay", "az", "gx", "gy", "gz", "mx", "my", "mz"}) {
                row.push_back(t.columns[t.indexOf(axis)][i]);
            }
            rows.insert(row);
        }
        return rows;
    };
    std::set<std::vector<double>> ours = rowsOf(io::loadTextTable(path("sim1.csv").toStdString()));
    ours.merge(rowsOf(io::loadTextTable(path("sim.csv").toStdString())));
    const std::set<std::vector<double>> theirs = rowsOf(otherLog);
    const io::TextTable rec = io::loadTextTable(path("rec.csv").toStdString());
    QCOMPARE(s.json["rows"].toInt(), int(rec.rows));
    QVERIFY2(rec.rows > 100, qPrintable(QString::number(rec.rows)));
    const std::set<std::vector<double>> recorded = rowsOf(rec);
    QCOMPARE(recorded.size(), rec.rows);
    for (const std::vector<double>& row : recorded) {
        QVERIFY(ours.contains(row));
        QVERIFY(!theirs.contains(row));
    }
    QCOMPARE(rec.headerValue("unit"), std::string("GY80-017"));
    std::vector<std::string> notes;
    for (const io::TableAnnotation& a : rec.annotations) {
        notes.push_back(a.text.substr(0, a.text.find(" at ")));
    }
    QVERIFY(notes.size() >= 4);
    QCOMPARE(notes[0], std::string("gap: disconnected"));
    QCOMPARE(notes[1], "gap: another board answered on " + link_.toStdString() +
                           " (unit GY80-018, not GY80-017): its rows are not recorded");
    QCOMPARE(notes[2], std::string("gap: reconnected"));
    QVERIFY(notes[3].starts_with("gap: the board's counter restarted"));
    QVERIFY(rec.annotations[0].row >= 50);                    // GY80-017's rows before,
    QVERIFY(rec.rows >= rec.annotations[2].row + 50);         // and after it is back
    QCOMPARE(rec.annotations[1].row, rec.annotations[2].row); // nothing between
    QCOMPARE(std::count(notes.begin(), notes.end(), notes[1]), std::ptrdiff_t{1});
}

void TestBoardLink::hostCommandsReconfigureTheBoard() {
    QProcess sim;
    startSim(sim, {"--duration", "20", "--speed", "10"});
    QProcess record;
    startRecord(record, {"--commands", "RATE 200;ODR MAG 75;ODR ACCEL 100"});
    const Summary s = finishRecord(record);
    QVERIFY(sim.waitForFinished(10000));
    QCOMPARE(s.exitCode, 0);
    QCOMPARE(s.json["rate_hz"].toDouble(), 200.0);
    const io::TextTable rec = io::loadTextTable(path("rec.csv").toStdString());
    // The header describes the board as configured (the banner answering the final ID).
    QCOMPARE(rec.headerValue("poll_hz"), std::string("200"));
    QCOMPARE(rec.headerValue("mag_odr_hz"), std::string("75"));
    QCOMPARE(rec.headerValue("accel_odr_hz"), std::string("100"));
    QVERIFY(rec.rows > 3000);
    const auto& t = rec.columns[rec.indexOf("t_us")];
    for (std::size_t i = 1; i < rec.rows; ++i) {
        QCOMPARE(t[i] - t[i - 1], 5000.0); // only samples taken at 200 Hz were recorded
    }
    // ADXL345 at 100 Hz polled at 200 Hz: pairs of identical readings.
    const auto& ax = rec.columns[rec.indexOf("ax")];
    const auto& az = rec.columns[rec.indexOf("az")];
    std::size_t pairs = 0;
    for (std::size_t i = 1; i < rec.rows; ++i) {
        pairs += (ax[i] == ax[i - 1] && az[i] == az[i - 1]) ? 1 : 0;
    }
    QVERIFY2(pairs >= rec.rows / 2 - 2, qPrintable(QString::number(pairs)));
}

void TestBoardLink::genericBoardOnAVirtualPort() {
    // Any board printing Serial Plotter pairs, on a pseudo-terminal the test drives (as socat
    // or a replay would).
    const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
    QVERIFY(master >= 0 && ::grantpt(master) == 0 && ::unlockpt(master) == 0);
    ::fcntl(master, F_SETFD, FD_CLOEXEC); // or the recorder inherits it and never sees a hangup
    const QString slave = QString::fromLocal8Bit(::ptsname(master));
    ::close(::open(slave.toLocal8Bit().constData(), O_RDWR | O_NOCTTY)); // POLLHUP until opened
    QProcess record;
    record.start(kBin + "/imutester-cli",
                 {"record", "--port", slave, "--output", path("rec.csv"), "--format", "json",
                  "--give-up", "1", "--protocol", "generic", "--map",
                  "gx=gx,gy=gy,gz=gz,seq=n,t=ms", "--time-unit", "ms"});
    QVERIFY(record.waitForStarted());
    pollfd p{master, POLLIN, 0};
    QTRY_VERIFY_WITH_TIMEOUT((::poll(&p, 1, 0), (p.revents & POLLHUP) == 0), kWaitMs);
    // Opened once the recorder has the port, held until it has given up: while a slave is open the
    // kernel keeps the pty's number, so the recorder's reconnection attempts after the unplug fail
    // instead of opening another test's pseudo-terminal under the same name (76 lines of a
    // simulator's protocol were once counted malformed here, in a CI run with suites side by side).
    const int held = ::open(slave.toLocal8Bit().constData(), O_RDWR | O_NOCTTY | O_CLOEXEC);
    QVERIFY(held >= 0);
    std::string text = "Booting...\n"; // a status line: counted, skipped
    for (int n = 0; n < 500; ++n) {
        if (n == 300) {
            continue; // a lost line: seen in the counter
        }
        text += "n:" + std::to_string(n) + " ms:" + std::to_string(10 * n) +
                " gx:" + std::to_string(n % 7) + " gy:-1.5 gz:" + std::to_string(n * 0.25) + "\n";
    }
    QCOMPARE(::write(master, text.data(), text.size()), ssize_t(text.size()));
    // Unplugged once the recorder has recorded every line: closing the master discards what the
    // pseudo-terminal still holds (a fixed 500 ms could be too short for a loaded machine).
    QTRY_VERIFY_WITH_TIMEOUT(rowsIn(path("rec.csv")) == 499, kWaitMs);
    ::close(master); // unplugged
    const Summary s = finishRecord(record);
    ::close(held);
    QCOMPARE(s.exitCode, 0);
    QCOMPARE(s.json["rows"].toInt(), 499);
    QCOMPARE(s.json["gaps"].toInt(), 1);
    QCOMPARE(s.json["missing"].toInt(), 1);
    QCOMPARE(s.json["rate_hz"].toDouble(), 100.0);
    QCOMPARE(s.json["malformed"].toObject()["partial"].toInt() +
                 s.json["malformed"].toObject()["non_numeric"].toInt(),
             1);
    const io::TextTable rec = io::loadTextTable(path("rec.csv").toStdString());
    QCOMPARE(rec.rows, std::size_t{499});
    QCOMPARE(rec.headerValue("protocol"), std::string("generic"));
    QCOMPARE(rec.columns[rec.indexOf("t_us")][499 - 1], 4990000.0);
    QCOMPARE(rec.columns[rec.indexOf("gz")][100], 25.0);
    QCOMPARE(rec.columns[rec.indexOf("gy")][7], -1.5);
    QCOMPARE(rec.columns[rec.indexOf("ax")][7], 0.0);
}

void TestBoardLink::portsListsThePorts() {
    QProcess ports;
    ports.start(kBin + "/imutester-cli", {"ports", "--format", "json"});
    QVERIFY(ports.waitForFinished(20000));
    QCOMPARE(ports.exitCode(), 0);
    const QJsonDocument list = QJsonDocument::fromJson(ports.readAllStandardOutput());
    QVERIFY(list.isArray()); // no board here: possibly empty, but always an array
    for (const QJsonValue p : list.array()) {
        QVERIFY(p.toObject()["name"].toString().startsWith("/dev/"));
        QVERIFY(p.toObject().contains("usb_id"));
    }
}

void TestBoardLink::badPortsAreOneLineErrors_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<int>("status");
    QTest::addColumn<QString>("message");
    QTest::newRow("no such port")
        << QStringList{"--port", "/dev/ttyUSB-none", "--output", "@/x.csv"} << 1
        << "imutester-cli record: cannot open /dev/ttyUSB-none: No such file or directory (is the "
           "board plugged in? 'imutester-cli ports' lists the ports)";
    QTest::newRow("not a serial port")
        << QStringList{"--port", "/dev/null", "--output", "@/x.csv"} << 1
        << "imutester-cli record: cannot open /dev/null: not a serial port (libserialport does not "
           "know it; 'imutester-cli ports' lists the ports)";
    QTest::newRow("no output") << QStringList{"--port", "/dev/null"} << 2
                               << "imutester-cli record: --output is required";
    QTest::newRow("bad baud") << QStringList{"--port",  "/dev/null", "--output",
                                             "@/x.csv", "--baud",    "fast"}
                              << 2 << "imutester-cli record: ";
    QTest::newRow("unwritable folder")
        << QStringList{"--port", "/dev/null", "--output", "/nonexistent-imutester/x.csv"} << 1
        << "imutester-cli record: cannot create recording /nonexistent-imutester/x.csv: No such "
           "file or directory (the folder does not exist: create it or choose another)";
}

void TestBoardLink::badPortsAreOneLineErrors() {
    QFETCH(QStringList, args);
    QFETCH(int, status);
    QFETCH(QString, message);
    for (QString& a : args) {
        a.replace("@", dir_->path());
    }
    QProcess record;
    record.start(kBin + "/imutester-cli", QStringList{"record"} + args);
    QVERIFY(record.waitForFinished(20000));
    QCOMPARE(record.exitCode(), status);
    const QString err = QString::fromLocal8Bit(record.readAllStandardError());
    QVERIFY2(err.startsWith(message) && err.count('\n') == 1, qPrintable(err));
    QVERIFY(!QFile::exists(path("x.csv")));
}

QTEST_GUILESS_MAIN(TestBoardLink)
#include "tst_board_link.moc"
