// The IMUTester firmware (firmware/) on the emulated ATmega328P (imutester-emu, simavr) with the
// GY-80's chips, read through a pseudo-terminal exactly as a USB serial port: imutester-cli
// record and repeats, and serial::TermiosTransport for the command replies. The emulator runs
// as fast as it can (--speed 0) and waits for the reader, so the suite depends on no wall clock.
#include "support/CliRun.h"

#include "io/TextTable.h"
#include "protocol/LineProtocol.h"
#include "protocol/StreamDecoder.h"
#include "serial/TermiosTransport.h"

#include <QtTest>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

using namespace imutester;
using namespace std::chrono_literals;

namespace {

// imutester-emu on a pseudo-terminal, stopped when this goes away.
class Emulator {
public:
    explicit Emulator(const QString& link, const QStringList& extra = {}) {
        process_.start(QStringLiteral(IMUTESTER_BIN_DIR "/imutester-emu"),
                       QStringList{"--link", link, "--speed", "0"} + extra);
        // It prints the pseudo-terminal's path once the link exists.
        ready_ = process_.waitForReadyRead(10000);
    }
    ~Emulator() {
        process_.terminate();
        if (!process_.waitForFinished(5000)) {
            process_.kill();
            process_.waitForFinished();
        }
    }
    [[nodiscard]] bool ready() const noexcept { return ready_; }

private:
    QProcess process_;
    bool ready_ = false;
};

QJsonObject json(const QByteArray& text) {
    return QJsonDocument::fromJson(text).object();
}

// The length of a data line as the firmware sent it (the recording keeps its numbers).
std::size_t lineBytes(const io::TextTable& table, std::size_t row) {
    protocol::DataLine d;
    d.seq = static_cast<std::uint32_t>(table.columns[table.indexOf("seq")][row]);
    d.tUs = static_cast<std::uint32_t>(table.columns[table.indexOf("t_us")][row]);
    for (std::size_t k = 0; k < 9; ++k) {
        d.counts[k] = static_cast<std::int32_t>(table.columns[2 + k][row]);
    }
    std::string line;
    protocol::appendDataLine(line, d);
    return line.size();
}

// Reads from port until lines newlines arrived (or a deadline, generous for a loaded machine: a
// read may return early with nothing while the emulator catches up).
std::string readLines(serial::TermiosTransport& port, long lines) {
    std::string received;
    const auto deadline = std::chrono::steady_clock::now() + 60s;
    while (std::count(received.begin(), received.end(), '\n') < lines &&
           std::chrono::steady_clock::now() < deadline) {
        char buffer[4096];
        received.append(buffer, port.read(std::span<char>(buffer), 50ms));
    }
    return received;
}

// What a decoder delivers of the board's stream, in order.
struct StreamRecord final : protocol::DecoderSink {
    struct Event {
        bool temperature = false;
        protocol::Sample sample;
        protocol::TemperatureReading reading;
    };
    std::vector<Event> events;
    std::vector<std::string> comments;
    std::string bannerLine;
    void sample(const protocol::Sample& s) override { events.push_back({false, s, {}}); }
    void temperature(const protocol::TemperatureReading& t) override {
        events.push_back({true, {}, t});
    }
    void banner(const protocol::BoardInfo& info) override { bannerLine = info.line; }
    void comment(std::string_view text) override { comments.emplace_back(text); }
};

} // namespace

class TestEmulatedBoard : public QObject {
    Q_OBJECT

private slots:
    void initTestCase();
    void bannerNamesFirmwareAndDefaults();
    void measuredRateIsCommandedRate_data();
    void measuredRateIsCommandedRate();
    void gapsCountedBeyondWhatTheBaudRateCarries();
    void magnetometerRepeatsWhenPolledFasterThanItsOdr_data();
    void magnetometerRepeatsWhenPolledFasterThanItsOdr();
    void freshFlagsAreTheChipsOwnCount();
    void protocolV2CarriesTheRates_data();
    void protocolV2CarriesTheRates();
    void sensorReadAtItsOwnRate();
    void busFaultsNameTheChipAndTheStreamGoesOn_data();
    void busFaultsNameTheChipAndTheStreamGoesOn();
    void commandsChangeSettingsAndBannerSaysSo();
    void repliesThroughTermiosTransport();
    void missingChipIsNamed();
    void temperatureLinesCarryTheModelsTemperature_data();
    void temperatureLinesCarryTheModelsTemperature();
    void aThermometerThatStopsAnsweringIsNamed();
    void unitNameInEepromSurvivesAReset();
    void bannerWithEveryChipMissingKeepsNameAndThermometer();
    void freshFlagsAt800HzReadTheMagnetometerInTwoPolls();

private:
    // Records seconds of device time from a fresh emulator; returns record's JSON summary.
    QJsonObject record(const QStringList& emuArgs, double seconds, const QString& commands,
                       const QString& csv, QByteArray* err = nullptr);
    QTemporaryDir dir_;
};

void TestEmulatedBoard::initTestCase() {
    QVERIFY(dir_.isValid());
}

QJsonObject TestEmulatedBoard::record(const QStringList& emuArgs, double seconds,
                                      const QString& commands, const QString& csv,
                                      QByteArray* err) {
    const QString link = dir_.filePath(QStringLiteral("board"));
    Emulator emu(link, emuArgs);
    if (!emu.ready()) {
        return {};
    }
    QStringList args{"record",   "--port", link,       "--duration", QString::number(seconds),
                     "--output", csv,      "--format", "json"};
    if (!commands.isEmpty()) {
        args << "--commands" << commands;
    }
    const test::CliRun r = test::runCli(args, 60000);
    if (err != nullptr) {
        *err = r.err;
    }
    if (r.status != 0) {
        qWarning() << r.err;
        return {};
    }
    return json(r.out);
}

void TestEmulatedBoard::bannerNamesFirmwareAndDefaults() {
    const QString csv = dir_.filePath(QStringLiteral("defaults.csv"));
    const QJsonObject s = record({}, 1.0, {}, csv);
    QVERIFY(!s.isEmpty());
    const io::TextTable t = io::loadTextTable(csv.toStdString());
    // The firmware's banner (not the simulator's) with the defaults of firmware/imutester/config.h.
    const std::string board = t.headerValue("board");
    QVERIFY2(board.find("fw=imutester-fw-1.0") != std::string::npos, board.c_str());
    QCOMPARE(t.headerValue("poll_hz"), std::string("100"));
    QCOMPARE(t.headerValue("accel_odr_hz"), std::string("100"));
    QCOMPARE(t.headerValue("gyro_odr_hz"), std::string("100"));
    QCOMPARE(t.headerValue("mag_odr_hz"), std::string("15"));
    QCOMPARE(t.headerValue("scale_source"), std::string("board banner"));
    QCOMPARE(std::stod(t.headerValue("gyro_scale_dps_per_lsb")), 0.00875);
    // Every line is whole and checksummed: nothing malformed, no gap, 100 rows in 1 s.
    for (const QJsonValue v : s.value("malformed").toObject()) {
        QCOMPARE(v.toInt(), 0);
    }
    QCOMPARE(s.value("gaps").toInt(), 0);
    QVERIFY2(std::abs(s.value("rows").toInt() - 100) <= 2,
             QByteArray::number(s.value("rows").toInt()));
    // At rest: +1 g on the accelerometer's z (256 LSB at 3.9 mg), and the earth field's x and z
    // components (0.25 and -0.433 gauss at 1090 LSB/gauss) on the magnetometer.
    const auto mean = [&](const char* column) {
        const std::vector<double>& c = t.columns[t.indexOf(column)];
        double sum = 0.0;
        for (const double v : c) {
            sum += v;
        }
        return sum / static_cast<double>(c.size());
    };
    QVERIFY2(std::abs(mean("az") - 1.0 / 0.0039) < 15.0, QByteArray::number(mean("az")));
    QVERIFY2(std::abs(mean("mx") - 0.25 * 1090) < 5.0, QByteArray::number(mean("mx")));
    QVERIFY2(std::abs(mean("mz") + 0.4330 * 1090) < 5.0, QByteArray::number(mean("mz")));
}

void TestEmulatedBoard::measuredRateIsCommandedRate_data() {
    QTest::addColumn<double>("hz");
    QTest::newRow("37.5 Hz") << 37.5;
    QTest::newRow("150 Hz") << 150.0;
}

void TestEmulatedBoard::measuredRateIsCommandedRate() {
    QFETCH(double, hz);
    const QString csv = dir_.filePath(QStringLiteral("rate.csv"));
    const QJsonObject s = record({}, 1.0, QStringLiteral("RATE %1").arg(hz), csv);
    QVERIFY(!s.isEmpty());
    // From the device's counter and timestamps (Timer1 at 0.5 us): the commanded rate, and no
    // poll lost at a rate 115200 baud carries (150 Hz x ~47 bytes is 60 % of the link).
    QVERIFY2(std::abs(s.value("rate_hz").toDouble() - hz) < 1e-3 * hz,
             QByteArray::number(s.value("rate_hz").toDouble(), 'g', 10));
    QCOMPARE(s.value("gaps").toInt(), 0);
    QCOMPARE(s.value("missing").toInt(), 0);
    const io::TextTable t = io::loadTextTable(csv.toStdString());
    QCOMPARE(std::stod(t.headerValue("poll_hz")), hz);
}

void TestEmulatedBoard::gapsCountedBeyondWhatTheBaudRateCarries() {
    // 400 Hz of ~47-byte lines is 1.6 times what 115200 baud (117647 with the AVR's divider,
    // 11765 bytes/s) carries: the firmware keeps polling on its timer and drops whole lines, and
    // every dropped poll is a hole in seq, counted, not hidden.
    const QString csv = dir_.filePath(QStringLiteral("overrun.csv"));
    const double seconds = 1.0;
    const QJsonObject s = record({}, seconds, QStringLiteral("RATE 400"), csv);
    QVERIFY(!s.isEmpty());
    QVERIFY2(std::abs(s.value("rate_hz").toDouble() - 400.0) < 0.4,
             QByteArray::number(s.value("rate_hz").toDouble()));
    const int rows = s.value("rows").toInt();
    QVERIFY(s.value("gaps").toInt() > 0);
    // Polls made = rows + the recording's gap marks between them: every hole is marked. (The
    // session's own count may add gaps before lines it read past the duration.)
    const io::TextTable t = io::loadTextTable(csv.toStdString());
    const std::vector<double>& seq = t.columns[t.indexOf("seq")];
    double marked = 0.0;
    for (const io::TableAnnotation& a : t.annotations) {
        unsigned long long after = 0, count = 0;
        const std::size_t at = a.text.find("gap: after seq");
        if (at != std::string::npos &&
            std::sscanf(a.text.c_str() + at, "gap: after seq %llu, %llu samples missing", &after,
                        &count) == 2 &&
            static_cast<double>(after) < seq.back()) {
            marked += static_cast<double>(count);
        }
    }
    QCOMPARE(static_cast<double>(rows) + marked, seq.back() - seq.front() + 1.0);
    QVERIFY2(s.value("missing").toInt() >= marked, QByteArray::number(marked));
    QVERIFY2(marked > rows / 2, QByteArray::number(marked)); // about 38 % of the polls
    // What got through is what the link carries: bytes sent over the recording's time.
    const std::vector<double>& tUs = t.columns[t.indexOf("t_us")];
    std::size_t bytes = 0;
    for (std::size_t r = 0; r < t.rows; ++r) {
        bytes += lineBytes(t, r);
    }
    const double span = (tUs.back() - tUs.front()) * 1e-6;
    const double carried = static_cast<double>(bytes) / span;
    QVERIFY2(std::abs(carried / 11764.7 - 1.0) < 0.03, QByteArray::number(carried));
}

void TestEmulatedBoard::magnetometerRepeatsWhenPolledFasterThanItsOdr_data() {
    QTest::addColumn<double>("pollHz");
    QTest::addColumn<bool>("oversampled");
    QTest::addColumn<double>("ratio");
    QTest::newRow("75 Hz: ratio 5") << 75.0 << true << 5.0;
    QTest::newRow("15 Hz: fresh") << 15.0 << false << 1.0;
}

void TestEmulatedBoard::magnetometerRepeatsWhenPolledFasterThanItsOdr() {
    QFETCH(double, pollHz);
    QFETCH(bool, oversampled);
    QFETCH(double, ratio);
    const QString csv = dir_.filePath(QStringLiteral("mag.csv"));
    // The HMC5883L at 15 Hz holds its last conversion in its data registers.
    const QJsonObject s = record({}, pollHz > 20.0 ? 3.0 : 6.0,
                                 QStringLiteral("ODR MAG 15;RATE %1").arg(pollHz), csv);
    QVERIFY(!s.isEmpty());
    QCOMPARE(s.value("gaps").toInt(), 0);
    const test::CliRun r =
        test::runCli({"repeats", csv, "--columns", "mx,my,mz", "--format", "json"}, 60000);
    QCOMPARE(r.status, 0);
    const QJsonObject a = json(r.out);
    QCOMPARE(a.value("oversampled").toBool(), oversampled);
    // Runs of exactly `ratio` identical (mx, my, mz); two conversions that read the same by
    // chance (2 mG of noise is about 2 LSB) merge two runs, so the estimate is not exact.
    QVERIFY2(std::abs(a.value("refresh_ratio").toDouble() - ratio) < 0.25 * ratio,
             r.out.constData());
    if (oversampled) {
        QVERIFY2(std::abs(a.value("mean_joint_run_length").toDouble() - ratio) < 0.3,
                 r.out.constData());
        const QJsonObject runs =
            a.value("channels").toArray().first().toObject().value("run_lengths").toObject();
        int most = 0;
        QString mode;
        for (auto it = runs.begin(); it != runs.end(); ++it) {
            if (it.value().toInt() > most) {
                most = it.value().toInt();
                mode = it.key();
            }
        }
        QCOMPARE(mode, QString::number(ratio));
    }
}

// Issue 27, part 2: each row's fresh flags are the chips' data-ready bits, read in the same
// burst as the data. The emulated chips count their own stale reads (a data read that returned
// a conversion already returned) and log each read: the board's flags must match them read for
// read, and the repeats analysis must find the same refresh ratio from the values alone.
void TestEmulatedBoard::freshFlagsAreTheChipsOwnCount() {
    const QString csv = dir_.filePath(QStringLiteral("fresh.csv"));
    const QString log = dir_.filePath(QStringLiteral("reads.log"));
    const QString link = dir_.filePath(QStringLiteral("board"));
    {
        Emulator emu(link, {"--read-log", log});
        QVERIFY(emu.ready());
        const test::CliRun r =
            test::runCli({"record", "--port", link, "--duration", "4", "--output", csv, "--format",
                          "json", "--fresh", "--commands", "ODR MAG 15;RATE 75"},
                         60000);
        QVERIFY2(r.status == 0, r.err.constData());
        QCOMPARE(json(r.out).value("gaps").toInt(), 0);
    } // the emulator has ended: its log is complete
    const io::TextTable t = io::loadTextTable(csv.toStdString());
    QVERIFY(t.headerValue("board").find(",fresh=on,") != std::string::npos);
    // The chips' reads in order: read k of a chip is poll k (seq k), no poll having been lost.
    std::map<std::string, std::vector<int>> stale;
    std::ifstream in(log.toStdString());
    std::string chip;
    int s = 0;
    while (in >> chip >> s) {
        stale[chip].push_back(s);
    }
    const std::vector<double>& seq = t.columns[t.indexOf("seq")];
    QVERIFY(t.rows >= 280); // 4 s at 75 Hz, less the configuration
    for (const char* sensor : {"accel", "gyro", "mag"}) {
        const std::vector<double>& fresh = t.columns[t.indexOf(std::string("fresh_") + sensor[0])];
        const std::vector<int>& reads = stale[sensor];
        std::size_t boardRepeats = 0;
        std::size_t chipStale = 0;
        for (std::size_t r = 0; r < t.rows; ++r) {
            const auto k = static_cast<std::size_t>(seq[r]);
            QVERIFY2(k < reads.size(), sensor);
            QVERIFY2(fresh[r] == 0.0 || fresh[r] == 1.0, sensor);
            boardRepeats += fresh[r] == 0.0 ? 1 : 0;
            chipStale += static_cast<std::size_t>(reads[k]);
            QCOMPARE(fresh[r], 1.0 - reads[k]);
        }
        QCOMPARE(boardRepeats, chipStale);
        if (sensor[0] == 'm') {
            // 75 Hz polls of a 15 Hz conversion: 4 repeats in every 5.
            QVERIFY2(std::abs(static_cast<double>(boardRepeats) / t.rows - 0.8) < 0.02,
                     QByteArray::number(static_cast<qulonglong>(boardRepeats)));
        } else {
            QCOMPARE(boardRepeats, std::size_t{0}); // 100 Hz chips polled at 75 Hz
        }
    }
    const test::CliRun r =
        test::runCli({"repeats", csv, "--columns", "mx,my,mz", "--format", "json"}, 60000);
    QCOMPARE(r.status, 0);
    const QJsonObject a = json(r.out);
    const QJsonObject board = a.value("board_flags").toObject();
    QCOMPARE(board.value("column").toString(), QStringLiteral("fresh_m"));
    QVERIFY2(std::abs(board.value("refresh_ratio").toDouble() - 5.0) < 0.1, r.out.constData());
    QVERIFY(a.value("oversampled").toBool());
    QVERIFY2(board.value("agrees").toBool(), r.out.constData());
}

// Issue 27, part 3: protocol v2's 32-byte frames carry what v1's 50-byte lines cannot, at
// short durations (the 10-minute runs are benchmarks: docs/protocol.md).
void TestEmulatedBoard::protocolV2CarriesTheRates_data() {
    QTest::addColumn<int>("baud");
    QTest::addColumn<double>("hz");
    QTest::addColumn<double>("seconds");
    // v1 sustains 235 Hz at 115200 (the link); v2 carries 367 polls/s of 32 bytes.
    QTest::newRow("115200 baud, 300 Hz") << 115200 << 300.0 << 2.0;
    QTest::newRow("1000000 baud, 800 Hz") << 1000000 << 800.0 << 1.5;
    QTest::newRow("1000000 baud, 1000 Hz") << 1000000 << 1000.0 << 1.5;
}

void TestEmulatedBoard::protocolV2CarriesTheRates() {
    QFETCH(int, baud);
    QFETCH(double, hz);
    QFETCH(double, seconds);
    const QString csv = dir_.filePath(QStringLiteral("v2.csv"));
    const QString link = dir_.filePath(QStringLiteral("board"));
    Emulator emu(link, {"--baud", QString::number(baud)});
    QVERIFY(emu.ready());
    const test::CliRun r =
        test::runCli({"record", "--port", link, "--baud", QString::number(baud), "--duration",
                      QString::number(seconds), "--output", csv, "--format", "json", "--commands",
                      QStringLiteral("PROTO 2;RATE %1").arg(hz)},
                     60000);
    QVERIFY2(r.status == 0, r.err.constData());
    const QJsonObject s = json(r.out);
    for (const QJsonValue v : s.value("malformed").toObject()) {
        QCOMPARE(v.toInt(), 0);
    }
    QCOMPARE(s.value("gaps").toInt(), 0);
    QCOMPARE(s.value("missing").toInt(), 0);
    QVERIFY2(std::abs(s.value("rate_hz").toDouble() - hz) < 1e-3 * hz,
             QByteArray::number(s.value("rate_hz").toDouble(), 'g', 10));
    QVERIFY(s.value("rows").toInt() >= static_cast<int>(hz * seconds) - 2);
    const io::TextTable t = io::loadTextTable(csv.toStdString());
    QCOMPARE(t.headerValue("protocol"), std::string("imutester-v2"));
    QVERIFY(t.headerValue("board").rfind("IMUTESTER,2,", 0) == 0);
    // The frames' counts are the chips' (1 g on z at rest).
    double sum = 0.0;
    for (const double v : t.columns[t.indexOf("az")]) {
        sum += v;
    }
    QVERIFY2(std::abs(sum / static_cast<double>(t.rows) - 1.0 / 0.0039) < 15.0,
             QByteArray::number(sum / static_cast<double>(t.rows)));
}

// Issue 27, part 4: the gyroscope at 800 Hz read at every poll, the magnetometer at 75 Hz read
// at 150 Hz (RATE MAG 150: twice its ODR, so no conversion is missed): its fresh flags give its
// own 75 Hz, and its 13-byte burst takes the bus 150 times a second instead of 800.
void TestEmulatedBoard::sensorReadAtItsOwnRate() {
    const QString csv = dir_.filePath(QStringLiteral("rates.csv"));
    const QString link = dir_.filePath(QStringLiteral("board"));
    const double seconds = 2.0;
    Emulator emu(link, {"--baud", "1000000"});
    QVERIFY(emu.ready());
    const test::CliRun r =
        test::runCli({"record", "--port", link, "--baud", "1000000", "--duration",
                      QString::number(seconds), "--output", csv, "--format", "json", "--fresh",
                      "--commands", "PROTO 2;ODR GYRO 800;ODR MAG 75;RATE MAG 150;RATE 800"},
                     60000);
    QVERIFY2(r.status == 0, r.err.constData());
    const QJsonObject s = json(r.out);
    // At most one of the first polls at 800 Hz: the lists built before RATE MAG 150 (the
    // magnetometer's 13-byte status burst, 1.09 ms of the 1.25 ms slot) run while the power-up
    // text, longer by the temperature keys since issue 26, still goes out (a transmit interrupt
    // every 10 us). No other gap.
    QVERIFY2(s.value("missing").toInt() <= 1, QByteArray::number(s.value("missing").toInt()));
    const io::TextTable t = io::loadTextTable(csv.toStdString());
    for (const io::TableAnnotation& a : t.annotations) {
        unsigned long long after = 0, count = 0;
        const std::size_t at = a.text.find("gap: after seq");
        if (at == std::string::npos) {
            continue;
        }
        QVERIFY(std::sscanf(a.text.c_str() + at, "gap: after seq %llu, %llu samples missing",
                            &after, &count) == 2);
        QVERIFY2(after < 10 && count == 1, a.text.c_str());
    }
    QVERIFY2(t.headerValue("board").find(",mag_read_hz=150,") != std::string::npos,
             t.headerValue("board").c_str());
    const auto count = [&](const char* column) {
        double n = 0.0;
        for (const double v : t.columns[t.indexOf(column)]) {
            n += v;
        }
        return n;
    };
    // (A rate takes effect from the poll after the next: the first rows may be 100 Hz ones.)
    const double rows = static_cast<double>(t.rows);
    QVERIFY2(rows >= 800.0 * seconds - 20.0, QByteArray::number(rows));
    const std::vector<double>& tUs = t.columns[t.indexOf("t_us")];
    const double span = (tUs.back() - tUs.front()) * 1e-6;
    QVERIFY2(std::abs(count("fresh_g") - rows) <= 2.0, QByteArray::number(count("fresh_g")));
    QVERIFY2(std::abs(count("fresh_m") - 75.0 * span) <= 2.0, QByteArray::number(count("fresh_m")));
    // Dedup by the flags gives the magnetometer's own rate.
    const QString out = dir_.filePath(QStringLiteral("mag75.csv"));
    const test::CliRun d = test::runCli({"dedup", csv, "--columns", "mx,my,mz", "--output", out});
    QVERIFY2(d.status == 0, d.err.constData());
    const io::TextTable m = io::loadTextTable(out.toStdString());
    QVERIFY2(std::abs(std::stod(m.headerValue("rate_hz")) - 75.0) < 1.0,
             m.headerValue("rate_hz").c_str());
}

void TestEmulatedBoard::busFaultsNameTheChipAndTheStreamGoesOn_data() {
    QTest::addColumn<QString>("fault");
    QTest::addColumn<QString>("chip");    // the status line's words for it
    QTest::addColumn<QString>("problem"); // and the firmware's reason
    QTest::addColumn<QString>("axis");    // an axis of the chip, 0 while it fails
    QTest::newRow("a NACK (chip unplugged)") << "vanish:gyro:0.6:1.0"
                                             << "gyro L3G4200D"
                                             << "no ACK at 0x69"
                                             << "gx";
    QTest::newRow("a chip that vanishes mid-transfer") << "midway:accel:0.6:1.0"
                                                       << "accel ADXL345"
                                                       << "data NACK at 0x53"
                                                       << "az";
    QTest::newRow("a stuck bus (timeout and recovery)") << "stuck::0.6:0.65"
                                                        << "accel ADXL345"
                                                        << "timeout at 0x53"
                                                        << "az";
}

// Issue 27: the transfer list against the emulated chips' faults. The board names the chip in
// a status line when it stops answering and when it is back, its axes read 0 meanwhile, and the
// other chips and the counter go on.
void TestEmulatedBoard::busFaultsNameTheChipAndTheStreamGoesOn() {
    QFETCH(QString, fault);
    QFETCH(QString, chip);
    QFETCH(QString, problem);
    QFETCH(QString, axis);
    const QString link = dir_.filePath(QStringLiteral("faults"));
    Emulator emu(link, {"--fault", fault});
    QVERIFY(emu.ready());
    serial::TermiosTransport port({link.toStdString(), 115200});
    const std::string received = readLines(port, 160); // 1.5 s of board time at 100 Hz
    const QString stopped = chip + " stopped answering (" + problem;
    const QString text = QString::fromStdString(received);
    QVERIFY2(text.contains(stopped), received.c_str());
    // Back: a status line after the fault with the chip ok again.
    const qsizetype back = text.indexOf(chip + " ok", text.indexOf(stopped));
    QVERIFY2(back > 0, received.c_str());
    const int k = static_cast<int>(std::string("axayazgxgygzmxmymz").find(axis.toStdString()) / 2);
    std::uint32_t last = 0;
    bool first = true;
    int zeros = 0;
    int lines = 0;
    for (const QString& line : text.split('\n')) {
        protocol::DataLine d;
        if (protocol::parseLine(line.toStdString(), d).type != protocol::LineType::Data) {
            continue;
        }
        if (!first) {
            QCOMPARE(d.seq, last + 1); // no poll lost: the faults are bounded by the watchdog
        }
        first = false;
        last = d.seq;
        ++lines;
        zeros += d.counts[static_cast<std::size_t>(k)] == 0 ? 1 : 0;
        if (k != 2) {
            QVERIFY(std::abs(d.counts[2]) > 200); // the accelerometer's 1 g goes on
        }
    }
    QVERIFY2(lines >= 140, QByteArray::number(lines));
    QVERIFY2(zeros >= 3 && zeros < lines / 2, QByteArray::number(zeros));
}

void TestEmulatedBoard::commandsChangeSettingsAndBannerSaysSo() {
    const QString csv = dir_.filePath(QStringLiteral("commands.csv"));
    const QJsonObject s =
        record({}, 0.5,
               QStringLiteral("RATE 50;ODR ACCEL 45;ODR GYRO 250;ODR MAG 28;RANGE ACCEL 3;"
                              "RANGE GYRO 700;RANGE MAG 4.2"),
               csv);
    QVERIFY(!s.isEmpty());
    const io::TextTable t = io::loadTextTable(csv.toStdString());
    // The banner that answers the session's ID after the commands: each chip's nearest setting
    // (log scale), and the LSB sizes of the new ranges.
    const std::string board = t.headerValue("board");
    QCOMPARE(t.headerValue("poll_hz"), std::string("50"));
    QCOMPARE(t.headerValue("accel_odr_hz"), std::string("50"));
    QCOMPARE(t.headerValue("gyro_odr_hz"), std::string("200"));
    QCOMPARE(t.headerValue("mag_odr_hz"), std::string("30"));
    QVERIFY2(board.find(",accel_range_g=4,") != std::string::npos, board.c_str());
    QVERIFY2(board.find(",gyro_range_dps=500,") != std::string::npos, board.c_str());
    QVERIFY2(board.find(",mag_range_ga=4,") != std::string::npos, board.c_str());
    QCOMPARE(std::stod(t.headerValue("gyro_scale_dps_per_lsb")), 0.0175);
    QCOMPARE(std::stod(t.headerValue("mag_scale_gauss_per_lsb")), 0.00227273);
    QCOMPARE(s.value("rows").toInt() >= 20, true);
    // The gyroscope's counts shrink with its LSB doubled: a 0.5 dps offset is about 29 LSB.
    const std::vector<double>& gx = t.columns[t.indexOf("gx")];
    for (const double v : gx) {
        QVERIFY(std::abs(v) < 250.0);
    }
}

void TestEmulatedBoard::repliesThroughTermiosTransport() {
    const QString link = dir_.filePath(QStringLiteral("replies"));
    Emulator emu(link);
    QVERIFY(emu.ready());
    serial::TermiosTransport port({link.toStdString(), 115200});
    std::string received;
    const auto replyTo = [&](const std::string& command) -> std::string {
        port.write(command + "\n", 100ms);
        for (int i = 0; i < 200; ++i) {
            char buffer[512];
            received.append(buffer, port.read(std::span<char>(buffer), 50ms));
            std::size_t start = 0;
            for (std::size_t nl; (nl = received.find('\n', start)) != std::string::npos;
                 start = nl + 1) {
                const std::string line = received.substr(start, nl - start);
                if (line.rfind("OK,", 0) == 0 || line.rfind("ERR,", 0) == 0) {
                    received.erase(0, nl + 1);
                    return line;
                }
            }
            received.erase(0, start);
        }
        return "(no reply)";
    };
    const auto checked = [](const std::string& body) {
        std::string line = body;
        protocol::appendChecksum(line, 0);
        line.pop_back(); // the newline
        return line;
    };
    QCOMPARE(replyTo("rate 75"), checked("OK,RATE,75"));
    QCOMPARE(replyTo("RATE 0.25*00"), checked("OK,RATE,0.25"));
    QCOMPARE(replyTo("RATE 20000"), checked("ERR,RATE,out of range 0.1..10000 Hz"));
    QCOMPARE(replyTo("ODR MAG 20"), checked("OK,ODR,MAG,15"));
    QCOMPARE(replyTo("ODR ACCEL 3000"), checked("OK,ODR,ACCEL,3200"));
    QCOMPARE(replyTo("odr gyro,1000"), checked("OK,ODR,GYRO,800"));
    QCOMPARE(replyTo("RANGE MAG 1"), checked("OK,RANGE,MAG,0.88"));
    QCOMPARE(replyTo("ODR COMPASS 15"),
             checked("ERR,ODR,expected ACCEL, GYRO or MAG and a positive value"));
    QCOMPARE(replyTo("POSE RANDOM"), checked("ERR,unknown command: POSE"));
}

void TestEmulatedBoard::missingChipIsNamed() {
    const QString csv = dir_.filePath(QStringLiteral("nomag.csv"));
    QByteArray err;
    const QJsonObject s = record({"--without", "mag"}, 0.5, {}, csv, &err);
    QVERIFY(!s.isEmpty());
    // The board keeps streaming (no hang on the silent bus address); the app says which chip.
    QVERIFY2(err.contains("the board reports its magnetometer missing: HMC5883L no ACK at 0x1E"),
             err.constData());
    QVERIFY(!err.contains("accelerometer"));
    QVERIFY(s.value("rows").toInt() >= 45);
    QCOMPARE(s.value("gaps").toInt(), 0);
    const io::TextTable t = io::loadTextTable(csv.toStdString());
    QVERIFY(t.headerValue("board").find(",mag=missing,") != std::string::npos);
    for (const char* axis : {"mx", "my", "mz"}) {
        for (const double v : t.columns[t.indexOf(axis)]) {
            QCOMPARE(v, 0.0);
        }
    }
    QVERIFY(std::abs(t.columns[t.indexOf("az")].front()) > 200.0);
}

void TestEmulatedBoard::temperatureLinesCarryTheModelsTemperature_data() {
    QTest::addColumn<double>("startC");
    QTest::addColumn<double>("rampCPerMinute");
    QTest::addColumn<QString>("baud");
    QTest::addColumn<QString>("commands");
    QTest::newRow("15 degC, v1, 100 Hz") << 15.0 << 0.0 << "115200"
                                         << "";
    QTest::newRow("warming 1 degC a second, v1") << 20.0 << 60.0 << "115200"
                                                 << "";
    QTest::newRow("-20 degC, v2 frames at 1000 Hz") << -20.0 << 0.0 << "1000000"
                                                    << "PROTO 2\nRATE 1000\n";
}

// Issue 26: the T lines of the emulated board carry the temperature its model set: the
// BMP085's by the datasheet's algorithm to 0.1 degC (the emulated chip's UT comes from the
// formula in floating point, the firmware's from its integer version), the L3G4200D's OUT_TEMP
// as the emulated register has it (25 - T); one a second, after their poll's data line, and no
// poll lost for them.
void TestEmulatedBoard::temperatureLinesCarryTheModelsTemperature() {
    QFETCH(double, startC);
    QFETCH(double, rampCPerMinute);
    QFETCH(QString, baud);
    QFETCH(QString, commands);
    const QString link = dir_.filePath(QStringLiteral("thermo"));
    Emulator emu(link, {"--baud", baud, "--temperature", QString::number(startC),
                        "--temperature-ramp", QString::number(rampCPerMinute)});
    QVERIFY(emu.ready());
    serial::TermiosTransport port({link.toStdString(), baud.toInt()});
    if (!commands.isEmpty()) {
        port.write(commands.toStdString(), 100ms);
    }
    StreamRecord r;
    protocol::StreamDecoder decoder(r);
    // 3.5 s of board time: at 100 Hz 350 lines; at 1000 Hz the frames have no newline, the
    // lines are the banner, the comments, the replies and the T lines.
    const bool fast = !commands.isEmpty();
    std::string bytes;
    const auto deadline = std::chrono::steady_clock::now() + 60s;
    while (std::chrono::steady_clock::now() < deadline &&
           (fast ? decoder.counters().temperatures < 4 : decoder.counters().lines < 350)) {
        char buffer[4096];
        const std::size_t n = port.read(std::span<char>(buffer), 50ms);
        decoder.feed(std::string_view(buffer, n));
    }
    QVERIFY2(r.bannerLine.find(",temp=bmp085+l3g4200d,temp_hz=1") != std::string::npos,
             r.bannerLine.c_str());
    QCOMPARE(decoder.counters().malformed.total(), std::uint64_t{0});
    QCOMPARE(decoder.counters().unknownLines, std::uint64_t{0});
    QVERIFY2(decoder.counters().temperatures >= 3,
             QByteArray::number(qulonglong(decoder.counters().temperatures)));
    std::uint64_t lastSeq = 0, lastTUs = 0, previousTUs = 0;
    bool haveSample = false;
    int temperatures = 0;
    for (const StreamRecord::Event& e : r.events) {
        if (!e.temperature) {
            if (haveSample) {
                QCOMPARE(e.sample.seq, lastSeq + 1); // no poll lost
            }
            haveSample = true;
            lastSeq = e.sample.seq;
            lastTUs = e.sample.tUs;
            continue;
        }
        // Right after the data of the poll it names.
        QVERIFY(haveSample);
        QCOMPARE(e.reading.seq, lastSeq);
        QCOMPARE(e.reading.tUs, lastTUs);
        QVERIFY(e.reading.line.bmpDeciC.has_value());
        QVERIFY(e.reading.line.gyroRaw.has_value());
        // The model at the reading (the board's clock starts within 0.1 s of power-up, and the
        // conversion 6 ms before the line): within 0.2 degC, the gyroscope's to a digit.
        const double modelC = startC + rampCPerMinute * (e.reading.tUs * 1e-6) / 60.0;
        QVERIFY2(std::abs(*e.reading.line.bmpDeciC - 10.0 * modelC) <= 2.0,
                 QByteArray::number(*e.reading.line.bmpDeciC));
        QVERIFY2(std::abs(*e.reading.line.gyroRaw - (25.0 - modelC)) <= 1.0,
                 QByteArray::number(*e.reading.line.gyroRaw));
        if (temperatures > 0) {
            // One a second: the period counts from the last start, within a poll of it.
            const double interval = static_cast<double>(e.reading.tUs - previousTUs);
            QVERIFY2(std::abs(interval - 1e6) <= 10000.0 + 1.0, QByteArray::number(interval));
        }
        previousTUs = e.reading.tUs;
        ++temperatures;
    }
    QVERIFY(haveSample);
}

// Issue 26: the BMP085 stops answering (unplugged) for a second: a status line names it, its
// field reads "-" meanwhile while the gyroscope's goes on, it is named again when back, and no
// poll is lost.
void TestEmulatedBoard::aThermometerThatStopsAnsweringIsNamed() {
    const QString link = dir_.filePath(QStringLiteral("thermofault"));
    Emulator emu(link, {"--fault", "vanish:bmp:1.3:2.5"});
    QVERIFY(emu.ready());
    serial::TermiosTransport port({link.toStdString(), 115200});
    const std::string received = readLines(port, 400); // 4 s at 100 Hz
    StreamRecord r;
    protocol::StreamDecoder decoder(r);
    decoder.feed(received);
    QCOMPARE(decoder.counters().malformed.total(), std::uint64_t{0});
    const QString text = QString::fromStdString(received);
    const QString stopped =
        QStringLiteral("temp BMP085 no ACK at 0x77 (stopped answering; its temperature reads -)");
    QVERIFY2(text.contains(stopped), received.c_str());
    QVERIFY2(text.indexOf(QStringLiteral("temp BMP085 ok"), text.indexOf(stopped)) > 0,
             received.c_str());
    int without = 0, with = 0;
    std::uint64_t lastSeq = 0;
    bool haveSample = false;
    for (const StreamRecord::Event& e : r.events) {
        if (!e.temperature) {
            if (haveSample) {
                QCOMPARE(e.sample.seq, lastSeq + 1);
            }
            haveSample = true;
            lastSeq = e.sample.seq;
            continue;
        }
        QVERIFY(e.reading.line.gyroRaw.has_value()); // the gyroscope's goes on
        (e.reading.line.bmpDeciC ? with : without) += 1;
    }
    // Readings at about 0, 1, 2 and 3 s: the one at 2 s falls in the fault.
    QVERIFY2(without >= 1 && with >= 2,
             QByteArray::number(without) + " " + QByteArray::number(with));
    QVERIFY(lastSeq >= 350);
}

// Issue 24: NAME keeps the unit's name in the ATmega328P's EEPROM; the banner announces it,
// and after a reset (the port opened again: the Uno's DTR) the power-up banner still does. Bad
// names are refused with the reason and leave the name as it was.
void TestEmulatedBoard::unitNameInEepromSurvivesAReset() {
    const QString link = dir_.filePath(QStringLiteral("named"));
    Emulator emu(link);
    QVERIFY(emu.ready());
    const auto checked = [](const std::string& body) {
        std::string line = body;
        protocol::appendChecksum(line, 0);
        line.pop_back(); // the newline
        return line;
    };
    // The first line from the port that begins with prefix (a deadline for a loaded machine).
    const auto lineStarting = [](serial::TermiosTransport& port, std::string& received,
                                 const std::string& prefix) -> std::string {
        const auto deadline = std::chrono::steady_clock::now() + 30s;
        while (std::chrono::steady_clock::now() < deadline) {
            std::size_t start = 0;
            for (std::size_t nl; (nl = received.find('\n', start)) != std::string::npos;
                 start = nl + 1) {
                if (received.compare(start, prefix.size(), prefix) == 0) {
                    const std::string line = received.substr(start, nl - start);
                    received.erase(0, nl + 1);
                    return line;
                }
            }
            received.erase(0, start);
            char buffer[4096];
            received.append(buffer, port.read(std::span<char>(buffer), 50ms));
        }
        return "(none)";
    };
    std::uint32_t lastSeq = 0;
    {
        serial::TermiosTransport port({link.toStdString(), 115200});
        std::string received;
        const std::string first = lineStarting(port, received, "IMUTESTER,");
        QVERIFY2(first.find(",name=") == std::string::npos, first.c_str()); // erased EEPROM
        const auto replyTo = [&](const std::string& command) {
            port.write(command + "\n", 100ms);
            const std::string ok = lineStarting(port, received, "OK,");
            return ok;
        };
        QCOMPARE(replyTo("name Gy80-017"), checked("OK,NAME,Gy80-017")); // case kept
        port.write("NAME bad/name\n", 100ms);
        QCOMPARE(lineStarting(port, received, "ERR,"),
                 checked("ERR,NAME,character 4 is not one of A-Z a-z 0-9 . _ -"));
        port.write("NAME ABCDEFGHIJKLMNOPQ\n", 100ms);
        QCOMPARE(lineStarting(port, received, "ERR,"),
                 checked("ERR,NAME,too long (17 characters, at most 16)"));
        port.write("NAME two words\n", 100ms);
        QCOMPARE(lineStarting(port, received, "ERR,"), checked("ERR,NAME,one word expected"));
        QCOMPARE(replyTo("NAME"), checked("OK,NAME,Gy80-017"));
        port.write("ID\n", 100ms);
        const std::string banner = lineStarting(port, received, "IMUTESTER,");
        QVERIFY2(banner.find(",name=Gy80-017,") != std::string::npos, banner.c_str());
        const auto info = protocol::parseBanner(
            std::string_view(banner).substr(10, banner.rfind('*') - 10), banner);
        QVERIFY(info.has_value());
        QCOMPARE(info->unit, std::string("Gy80-017"));
        protocol::DataLine d;
        QCOMPARE(protocol::parseLine(lineStarting(port, received, "D,"), d).type,
                 protocol::LineType::Data);
        lastSeq = d.seq;
    }
    // Closed and opened again: the board resets (its counter starts again) and reads the name
    // back from its EEPROM. (Opening may flush what came first: the name is asked by ID.) The
    // emulator sees the port closed only when its loop next polls: on a loaded machine 300 ms
    // may not be enough, so a port opened again before it saw the close (its counter going on)
    // is closed and opened again, a few times.
    std::optional<serial::TermiosTransport> again;
    std::string received;
    protocol::DataLine d;
    for (int attempt = 0; attempt < 5; ++attempt) {
        again.reset();
        std::this_thread::sleep_for(300ms);
        again.emplace(serial::PortSettings{link.toStdString(), 115200});
        received.clear();
        // (The first may be cut by the opening.)
        bool data = false;
        for (int k = 0; k < 5 && !data; ++k) {
            data = protocol::parseLine(lineStarting(*again, received, "D,"), d).type ==
                   protocol::LineType::Data;
        }
        QVERIFY(data);
        if (d.seq < lastSeq) {
            break;
        }
        lastSeq = d.seq;
    }
    QVERIFY2(d.seq < lastSeq, QByteArray::number(d.seq) + " " + QByteArray::number(lastSeq));
    serial::TermiosTransport& reopened = *again;
    reopened.write("ID\n", 100ms);
    const std::string banner = lineStarting(reopened, received, "IMUTESTER,");
    QVERIFY2(banner.find(",name=Gy80-017,") != std::string::npos, banner.c_str());
}

// Issues 24 and 26: with the three chips missing, a 16-character name (an EEPROM file from an
// earlier run) and the BMP085, the banner is whole: the name and the thermometer are in it
// (before, a missing chip's settings filled the 400-byte buffer and cut them).
void TestEmulatedBoard::bannerWithEveryChipMissingKeepsNameAndThermometer() {
    const QString eeprom = dir_.filePath(QStringLiteral("eeprom.bin"));
    {
        std::ofstream out(eeprom.toStdString(), std::ios::binary);
        std::string bytes(1024, '\xff');
        bytes[16] = 16; // the length, then the name (firmware/README.md, "Unit name")
        bytes.replace(17, 16, "GY80-0123456789A");
        out << bytes;
    }
    const QString link = dir_.filePath(QStringLiteral("bare"));
    Emulator emu(link, {"--without", "accel,gyro,mag", "--eeprom", eeprom});
    QVERIFY(emu.ready());
    serial::TermiosTransport port({link.toStdString(), 115200});
    const std::string received = readLines(port, 20);
    StreamRecord r;
    protocol::StreamDecoder decoder(r);
    decoder.feed(received);
    QCOMPARE(decoder.counters().malformed.total(), std::uint64_t{0}); // the banner's checksum
    QVERIFY2(decoder.board().has_value(), received.c_str());
    QCOMPARE(decoder.board()->unit, std::string("GY80-0123456789A"));
    QCOMPARE(decoder.board()->field("temp"), std::string("bmp085"));
    QCOMPARE(decoder.board()->field("gyro"), std::string("missing"));
    QCOMPARE(decoder.board()->field("mag_status"), std::string("HMC5883L no ACK at 0x1E"));
}

// Issue 27's leftover: with the fresh flags at 800 Hz (and more) the magnetometer's SR and its
// data are read in two polls (sensors.c), not in one 13-byte burst: no poll lost (the burst
// made every read 1.10 ms of the 1.25 ms slot), each of its conversions read exactly once (the
// emulated chip's own log: no stale read), flagged new exactly when read.
void TestEmulatedBoard::freshFlagsAt800HzReadTheMagnetometerInTwoPolls() {
    const QString csv = dir_.filePath(QStringLiteral("split.csv"));
    const QString log = dir_.filePath(QStringLiteral("split.log"));
    const QString link = dir_.filePath(QStringLiteral("split"));
    const double seconds = 1.5;
    {
        Emulator emu(link, {"--baud", "1000000", "--read-log", log});
        QVERIFY(emu.ready());
        const test::CliRun r = test::runCli(
            {"record", "--port", link, "--baud", "1000000", "--duration", QString::number(seconds),
             "--output", csv, "--format", "json", "--fresh", "--commands", "PROTO 2;RATE 800"},
            60000);
        QVERIFY2(r.status == 0, r.err.constData());
        QCOMPARE(json(r.out).value("missing").toInt(), 0);
    } // the emulator has ended: its log is complete
    std::ifstream in(log.toStdString());
    std::string chip;
    int stale = 0;
    int magReads = 0, magStale = 0;
    while (in >> chip >> stale) {
        if (chip == "mag") {
            ++magReads;
            magStale += stale;
        }
    }
    const io::TextTable t = io::loadTextTable(csv.toStdString());
    const std::vector<double>& tUs = t.columns[t.indexOf("t_us")];
    const double span = (tUs.back() - tUs.front()) * 1e-6;
    double flagged = 0.0;
    for (const double f : t.columns[t.indexOf("fresh_m")]) {
        flagged += f;
    }
    // 15 Hz conversions (the default ODR): about 15 a second read, none twice (but at the few
    // polls at 100 Hz before the rate took effect, which read the burst at every poll).
    QVERIFY2(magStale <= 3, QByteArray::number(magStale));
    QVERIFY2(std::abs(flagged - 15.0 * span) <= 2.0, QByteArray::number(flagged));
    QVERIFY2(magReads < 100, QByteArray::number(magReads)); // not at every one of 1200 polls
}

QTEST_GUILESS_MAIN(TestEmulatedBoard)
#include "tst_emulated_board.moc"
