// Integration tests of imutester-cli repeats, dedup and simulate white (issue #3), run as a
// user runs them and judged on their JSON, files and exit statuses.
#include "random/RandomSource.h"
#include "support/CliRun.h"

#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QTest>

#include <cmath>

namespace {

using imutester::test::CliRun;
using imutester::test::runCli;

QJsonObject json(const CliRun& r) {
    QJsonParseError error;
    const QJsonDocument doc = QJsonDocument::fromJson(r.out, &error);
    if (error.error != QJsonParseError::NoError || !doc.isObject()) {
        qWarning("not a JSON object: %s", r.out.constData());
        return {};
    }
    return doc.object();
}

bool writeFile(const QString& path, const QByteArray& text) {
    QFile f(path);
    return f.open(QIODevice::WriteOnly | QIODevice::Truncate) && f.write(text) == text.size();
}

QByteArray readFile(const QString& path) {
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

// A board recording: 75 Hz polls of a GY-80 whose magnetometer refreshes at 15 Hz (held for 5
// polls), accelerometer and gyroscope fresh at every poll; one poll lost at seq 1000.
QByteArray boardRecording(int polls) {
    imutester::random::RandomSource source(8);
    QByteArray text = "# IMUTester recording\n# format: imutester-recording 1\n# poll_hz: 75\n"
                      "# mag_odr_hz: 15\nseq,t_us,ax,ay,az,gx,gy,gz,mx,my,mz\n";
    double mag[3] = {0, 0, 0};
    for (int seq = 0; seq <= polls; ++seq) {
        if (seq % 5 == 0) {
            for (double& m : mag) {
                m = std::round(200.0 + 4.0 * source.normal());
            }
        }
        QByteArray row = QByteArray::number(seq) + ',' +
                         QByteArray::number(static_cast<qlonglong>(std::llround(seq * 1e6 / 75.0)));
        for (int a = 0; a < 6; ++a) {
            row += ',' + QByteArray::number(std::round(1000.0 + 30.0 * source.normal()));
        }
        for (double m : mag) {
            row += ',' + QByteArray::number(m);
        }
        if (seq != 1000) {
            text += row + '\n';
        }
    }
    return text;
}

} // namespace

class TestOversamplingCli : public QObject {
    Q_OBJECT

private slots:
    void initTestCase() { QVERIFY(dir_.isValid()); }

    // The same seed writes the same file; another seed another one.
    void simulateIsReproducible() {
        const QString a = dir_.filePath("a.csv");
        const QString b = dir_.filePath("b.csv");
        const QString c = dir_.filePath("c.csv");
        const QStringList common = {"simulate",   "white", "--samples", "500",
                                    "--power-db", "1",     "--repeat",  "3"};
        QCOMPARE(runCli(common + QStringList{"--seed", "9", "--output", a}).status, 0);
        QCOMPARE(runCli(common + QStringList{"--seed", "9", "--output", b}).status, 0);
        QCOMPARE(runCli(common + QStringList{"--seed", "10", "--output", c}).status, 0);
        const QByteArray textA = readFile(a);
        QCOMPARE(textA, readFile(b));
        QVERIFY(textA != readFile(c));
        // One comment line, the header row, 500 samples.
        QCOMPARE(textA.count('\n'), 502);
    }

    void repeatsFindsTheRatio_data() {
        QTest::addColumn<double>("ratio");
        for (double r : {1.0, 2.0, 2.5, 3.0, 5.0}) {
            QTest::addRow("X=%g", r) << r;
        }
    }
    // simulate -> repeats --format json: the fields of issue #3, the ratio within 2 %.
    void repeatsFindsTheRatio() {
        QFETCH(double, ratio);
        const QString file = dir_.filePath(QString("held%1.csv").arg(ratio));
        QCOMPARE(runCli({"simulate", "white", "--samples", "20000", "--sigma", "20", "--quantum",
                         "1", "--ratio", QString::number(ratio), "--axes", "3", "--seed", "4",
                         "--rate", "75", "--output", file})
                     .status,
                 0);
        const CliRun r = runCli({"repeats", file, "--columns", "x,y,z", "--format", "json"});
        QCOMPARE(r.status, 0);
        const QJsonObject o = json(r);
        QVERIFY2(std::abs(o["refresh_ratio"].toDouble() / ratio - 1.0) < 0.02, r.out.constData());
        QVERIFY(std::abs(o["refresh_rate_hz"].toDouble() / (75.0 / ratio) - 1.0) < 0.02);
        QCOMPARE(o["oversampled"].toBool(), ratio > 1.0);
        QCOMPARE(o["polling_rate_source"].toString(), QString("timestamps"));
        QVERIFY(std::abs(o["polling_rate_hz"].toDouble() - 75.0) < 1e-3);
        const double joint = o["joint_repeat_fraction"].toDouble();
        QVERIFY(std::abs(joint - (1.0 - 1.0 / ratio)) < 0.01);
        const QJsonArray channels = o["channels"].toArray();
        QCOMPARE(channels.size(), 3);
        QCOMPARE(channels[0].toObject()["name"].toString(), QString("x"));
        for (const QJsonValue& v : channels) {
            const QJsonObject c = v.toObject();
            QVERIFY(c["repeat_fraction"].toDouble() >= joint);
            QVERIFY(c["chance_repeat_fraction"].toDouble() >= 0.0 &&
                    c["chance_repeat_fraction"].toDouble() < 0.05);
            // The runs cover every sample once.
            const QJsonObject runs = c["run_lengths"].toObject();
            qint64 covered = 0;
            qint64 count = 0;
            for (auto it = runs.begin(); it != runs.end(); ++it) {
                covered += it.key().toLongLong() * it.value().toInteger();
                count += it.value().toInteger();
            }
            QCOMPARE(covered, qint64{20000});
            QVERIFY(std::abs(c["mean_run_length"].toDouble() - 20000.0 / double(count)) < 1e-9);
        }
    }

    // 0.3 LSB of noise, quantised, one refresh per poll: most readings repeat, none is stale.
    void repeatsNoFalseVerdict() {
        const QString file = dir_.filePath("quiet.csv");
        QCOMPARE(runCli({"simulate", "white", "--samples", "30000", "--sigma", "0.3", "--quantum",
                         "1", "--offset", "0.25", "--axes", "3", "--seed", "12", "--output", file})
                     .status,
                 0);
        const CliRun r = runCli({"repeats", file, "--format", "json", "--rate", "75"});
        QCOMPARE(r.status, 0);
        const QJsonObject o = json(r);
        QCOMPARE(o["oversampled"].toBool(), false);
        QVERIFY(o["channels"].toArray()[0].toObject()["repeat_fraction"].toDouble() > 0.6);
        QVERIFY(std::abs(o["refresh_ratio"].toDouble() - 1.0) < 0.05);
        // The text form says so too.
        const CliRun text = runCli({"repeats", file, "--rate", "75"});
        QCOMPARE(text.status, 0);
        QVERIFY(text.out.contains("verdict: not oversampled"));
    }

    // A board recording: the magnetometer's axes are oversampled 5 times, the accelerometer's
    // are not; the polling rate comes from the device's counter and timestamps despite the lost
    // poll, and dedup brings the magnetometer down to 15 Hz.
    void boardRecordingMagnetometer() {
        const QString file = dir_.filePath("board.csv");
        QVERIFY(writeFile(file, boardRecording(15000)));
        const CliRun mag = runCli({"repeats", file, "--columns", "mx,my,mz", "--format", "json"});
        QCOMPARE(mag.status, 0);
        const QJsonObject m = json(mag);
        QVERIFY(m["oversampled"].toBool());
        QVERIFY2(std::abs(m["refresh_ratio"].toDouble() / 5.0 - 1.0) < 0.02, mag.out.constData());
        QVERIFY(std::abs(m["refresh_rate_hz"].toDouble() / 15.0 - 1.0) < 0.02);
        QVERIFY(std::abs(m["polling_rate_hz"].toDouble() - 75.0) < 1e-3);
        const CliRun acc = runCli({"repeats", file, "--columns", "ax,ay,az", "--format", "json"});
        QCOMPARE(acc.status, 0);
        QCOMPARE(json(acc)["oversampled"].toBool(), false);

        const QString out = dir_.filePath("board-dedup.csv");
        const CliRun d = runCli({"dedup", file, "--columns", "mx,my,mz", "--output", out});
        QCOMPARE(d.status, 0);
        QVERIFY2(d.out.contains("new sample period 0.0666"), d.out.constData());
        const QByteArray text = readFile(out);
        QVERIFY(text.contains("\nseq,t_us,mx,my,mz\n"));
        QVERIFY(text.contains("# mag_odr_hz: 15\n"));
        QVERIFY(!text.contains("poll_hz"));
        // 3001 refreshes (seq 0, 5, ..., 15000; the one at 1000 is seen from 1001 on), less the
        // few whose three axes all repeat by chance (about 1 expected at 4 LSB of noise).
        const auto rows = text.count('\n') - text.count('#') - 1;
        QVERIFY2(rows <= 3001 && rows >= 2996, qPrintable(QString::number(rows)));
        const CliRun again = runCli({"repeats", out, "--format", "json"});
        QCOMPARE(again.status, 0);
        const QJsonObject a = json(again);
        QCOMPARE(a["oversampled"].toBool(), false);
        QVERIFY(std::abs(a["polling_rate_hz"].toDouble() - 15.0) < 0.01);
        // adev reads the new rate from the header (the polling period came from device times
        // rounded to 1 us, hence the tolerance).
        const CliRun adev = runCli({"adev", out, "--column", "mx", "--format", "json"});
        QCOMPARE(adev.status, 0);
        const QJsonObject first = json(adev)["points"].toArray()[0].toObject();
        QVERIFY(std::abs(first["tau"].toDouble() * 15.0 - 1.0) < 1e-6);
    }

    void badInput_data() {
        QTest::addColumn<QStringList>("args");
        QTest::addColumn<QString>("message");
        QTest::newRow("missing file") << QStringList{"repeats", "@/none.csv"} << "none.csv";
        QTest::newRow("unknown column")
            << QStringList{"repeats", "@/bad-time.csv", "--columns", "x,q"} << "no column";
        QTest::newRow("clock as axis")
            << QStringList{"repeats", "@/bad-time.csv", "--columns", "t_us"} << "not a sensor axis";
        QTest::newRow("bad cell") << QStringList{"repeats", "@/bad-cell.csv"} << "bad-cell.csv:3:";
        QTest::newRow("time backwards")
            << QStringList{"repeats", "@/bad-time.csv"} << "do not increase at sample 3";
        QTest::newRow("one sample")
            << QStringList{"dedup", "@/one.csv", "--output", "@/o.csv"} << "at least two samples";
        QTest::newRow("dedup without output")
            << QStringList{"dedup", "@/bad-time.csv"} << "--output";
        QTest::newRow("unknown simulation")
            << QStringList{"simulate", "brown"} << "unknown simulation";
        QTest::newRow("two noise levels")
            << QStringList{"simulate", "white", "--samples", "5", "--sigma", "1", "--power-db", "1"}
            << "not both";
        QTest::newRow("ratio below 1")
            << QStringList{"simulate", "white", "--samples", "5", "--ratio", "0.5"} << "--ratio";
        QTest::newRow("repeat not whole")
            << QStringList{"simulate", "white", "--samples", "5", "--repeat", "2.5"} << "--repeat";
    }
    // Exit status 2 and one line on standard error that says where.
    void badInput() {
        QFETCH(QStringList, args);
        QFETCH(QString, message);
        QVERIFY(writeFile(dir_.filePath("bad-time.csv"), "seq,t_us,x\n0,0,1\n1,1000,1\n2,900,2\n"));
        QVERIFY(writeFile(dir_.filePath("bad-cell.csv"), "x,y\n1,2\n3,abc\n"));
        QVERIFY(writeFile(dir_.filePath("one.csv"), "x\n1\n"));
        for (QString& a : args) {
            a.replace("@", dir_.path());
        }
        const CliRun r = runCli(args);
        QCOMPARE(r.status, 2);
        QCOMPARE(r.err.count('\n'), 1);
        QVERIFY2(r.err.contains(message.toUtf8()), r.err.constData());
    }

private:
    QTemporaryDir dir_;
};

QTEST_GUILESS_MAIN(TestOversamplingCli)
#include "tst_oversamplingcli.moc"
