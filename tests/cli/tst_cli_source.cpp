// One source model for every command (issue 28): adev and fit read a file's rate, units and
// gaps as the window does, a header-less text file's time column gives its rate, and a second
// analysis of a big file reads its results back from the derived cache. The inputs are written
// here.

#include "support/CliRun.h"

#include <QDir>
#include <QDirIterator>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QTest>

#include <cmath>

using imutester::test::CliRun;
using imutester::test::runCli;

class TestCliSource : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void plainTextGivesItsRate();
    void implausibleUnitsAreSaid();
    void noRateIsSaidInOneLine();
    void recordingAtItsNominalRateInPhysicalUnits();
    void secondAnalysisReadsTheDerivedCache();

private:
    QTemporaryDir dir_;
    QString write(const QString& name, const QByteArray& text) {
        const QString path = dir_.filePath(name);
        QFile f(path);
        if (!f.open(QIODevice::WriteOnly)) {
            qFatal("cannot write %s", qPrintable(path));
        }
        f.write(text);
        return path;
    }
    static QJsonObject json(const CliRun& r) { return QJsonDocument::fromJson(r.out).object(); }
};

namespace {

// A static IMU as a technician's logger writes it: "t wx wy wz ax ay az", no header row.
QByteArray staticImu(int rows) {
    QByteArray text;
    for (int i = 0; i < rows; ++i) {
        text += QByteArray::number(1000.0 + i * 0.1, 'f', 3);
        for (int k = 0; k < 6; ++k) {
            text += ' ' + QByteArray::number(((qint64{i} * 7919 + k * 104729) % 2001 - 1000) * 1e-5,
                                             'g', 8);
        }
        text += '\n';
    }
    return text;
}

// A recording of gx at 1 kHz in raw counts with one gap line; rows as many as asked.
QByteArray recording(int rows) {
    QByteArray text = "# IMUTester recording\n# poll_hz: 1000\n# gyro_scale_dps_per_lsb: 0.00875\n"
                      "seq,t_us,gx,gy,gz\n";
    text.reserve(rows * 40);
    for (int i = 0; i < rows; ++i) {
        const int seq = i < rows / 2 ? i : i + 100;
        if (i == rows / 2) {
            text += "# gap: after seq " + QByteArray::number(seq - 101) +
                    ", 100 samples missing (t_us 0 to 0)\n";
        }
        text += QByteArray::number(seq) + ',' + QByteArray::number(qint64{seq} * 1000) + ',' +
                QByteArray::number((qint64{i} * 7919) % 201 - 100) + ',' +
                QByteArray::number((qint64{i} * 104729) % 101 - 50) + ',' +
                QByteArray::number((qint64{i} * 1299709) % 61 - 30) + '\n';
    }
    return text;
}

} // namespace

void TestCliSource::initTestCase() {
    QVERIFY(dir_.isValid());
    // The commands' cache of big files, here and nowhere else.
    qputenv("XDG_CACHE_HOME", dir_.filePath("cache").toUtf8());
}

// Issue 28: adev used to take tau0 = 1 s silently; the time column says 10 Hz.
void TestCliSource::plainTextGivesItsRate() {
    const QString path = write("imu.txt", staticImu(2000));
    const CliRun adev = runCli({"adev", path, "--column", "2", "--format", "json"});
    QVERIFY2(adev.status == 0, adev.err.constData());
    QVERIFY2(adev.err.isEmpty(), adev.err.constData());
    const QJsonObject a = json(adev);
    QCOMPARE(a["tau0"].toDouble(), 0.1);
    QCOMPARE(a["rate_source"].toString(), QString("time column 1 (s, by its spacing)"));
    QCOMPARE(a["points"].toArray()[0].toObject()["tau"].toDouble(), 0.1);
    const CliRun fit = runCli({"fit", path, "--column", "2", "--format", "json"});
    QVERIFY2(fit.status == 0, fit.err.constData());
    const QJsonObject f = json(fit);
    QCOMPARE(f["rate_hz"].toDouble(), 10.0);
    QCOMPARE(f["rate_source"].toString(), QString("time column 1 (s, by its spacing)"));
    QCOMPARE(f["samples"].toInt(), 2000);
    // By default the first measurement is analysed, not the time; named by its kind (issue 23:
    // no accelerometer reads 1 g here, so the columns are taken as gyroscope, accelerometer).
    const CliRun first = runCli({"adev", path, "--format", "json"});
    QCOMPARE(json(first)["column"].toString(), QString("gx"));
}

// Issue 23: the header says m/s2, the values are mg (|a| = 1000 at rest): adev says so, one
// line naming the file, the axes and the unit the values look like.
void TestCliSource::implausibleUnitsAreSaid() {
    QByteArray text = "# units: s, rad/s, rad/s, rad/s, m/s2, m/s2, m/s2\n";
    for (int i = 0; i < 300; ++i) {
        text += QByteArray::number(i * 0.01, 'f', 2) + " 0.01 -0.02 0.03 " +
                QByteArray::number(12 + i % 3) + " -153 " + QByteArray::number(976 + i % 5) + '\n';
    }
    const QString path = write("mg.txt", text);
    const CliRun adev = runCli({"adev", path, "--column", "5,6,7", "--format", "json"});
    QCOMPARE(adev.status, 0);
    QCOMPARE(adev.err.count('\n'), 1);
    QVERIFY2(adev.err.startsWith("adev: ") && adev.err.contains("mg.txt: ax, ay, az") &&
                 adev.err.contains("look like mg, not m/s2"),
             adev.err.constData());
    // The window's proposal reads the same file's units from its header, not from the guess.
    const CliRun right = runCli({"adev", path, "--column", "2,3,4", "--format", "json"});
    QVERIFY2(right.err.isEmpty(), right.err.constData());
}

void TestCliSource::noRateIsSaidInOneLine() {
    QByteArray text;
    for (int i = 0; i < 300; ++i) {
        text += QByteArray::number((i * 37) % 11 - 5) + '\n';
    }
    const QString path = write("norate.txt", text);
    const CliRun adev = runCli({"adev", path, "--format", "json"});
    QCOMPARE(adev.status, 0);
    QCOMPARE(json(adev)["tau0"].toDouble(), 1.0);
    QCOMPARE(adev.err.count('\n'), 1);
    QVERIFY2(adev.err.contains("norate.txt") && adev.err.contains("--rate"), adev.err.constData());
    const CliRun fit = runCli({"fit", path});
    QCOMPARE(fit.status, 2);
    QCOMPARE(fit.err.count('\n'), 1);
    QVERIFY2(fit.err.contains("no sample rate"), fit.err.constData());
}

// The two answers on one file: adev in counts at the header's period, fit in deg/s at
// the mean interval across the gaps. Now both at 1 kHz, in deg/s, with the gap reported.
void TestCliSource::recordingAtItsNominalRateInPhysicalUnits() {
    const QString path = write("rec.csv", recording(4000));
    const CliRun adev = runCli({"adev", path, "--column", "gx", "--format", "json"});
    QVERIFY2(adev.status == 0, adev.err.constData());
    const QJsonObject a = json(adev);
    QCOMPARE(a["unit"].toString(), QString("deg/s"));
    QCOMPARE(a["tau0"].toDouble(), 0.001);
    QCOMPARE(a["gaps"].toInt(), 1);
    QCOMPARE(a["missing_samples"].toDouble(), 100.0);
    QVERIFY2(adev.err.contains("1 gap, 100 samples missing"), adev.err.constData());
    const CliRun counts = runCli({"adev", path, "--column", "gx", "--counts", "--format", "json"});
    QCOMPARE(counts.status, 0);
    const QJsonObject c = json(counts);
    QCOMPARE(c["unit"].toString(), QString("counts"));
    const double physical = a["points"].toArray()[0].toObject()["dev"].toDouble();
    const double raw = c["points"].toArray()[0].toObject()["dev"].toDouble();
    QVERIFY2(std::fabs(physical / (raw * 0.00875) - 1.0) < 1e-12, qPrintable(QString::number(raw)));
    const CliRun fit = runCli({"fit", path, "--column", "gx", "--format", "json"});
    QVERIFY2(fit.status == 0, fit.err.constData());
    const QJsonObject f = json(fit);
    QCOMPARE(f["rate_hz"].toDouble(), 1000.0);
    QCOMPARE(f["rate_source"].toString(), QString("header"));
    QCOMPARE(f["units"].toString(), QString("deg/s"));
    QCOMPARE(f["gaps"].toInt(), 1);
    // The fit's first point is adev's first point: one analysis.
    QCOMPARE(f["points"].toArray()[0].toObject()["oadev"].toDouble(), physical);
}

// A file of 16 MiB and more is imported into the cache; its results are kept beside its store
// (derived/), and the same analysis again reads them back, to the same bytes of output.
void TestCliSource::secondAnalysisReadsTheDerivedCache() {
    const QString path = write("big.csv", recording(640000));
    QVERIFY(QFileInfo(path).size() >= (qint64{16} << 20));
    const auto derivedFiles = [&] {
        QStringList files;
        QDirIterator it(dir_.filePath("cache"), QDir::Files, QDirIterator::Subdirectories);
        while (it.hasNext()) {
            const QString f = it.next();
            if (f.contains("/derived/")) {
                files << f;
            }
        }
        return files;
    };
    const QStringList args = {"fit", path, "--column", "gy", "--format", "json"};
    const CliRun first = runCli(args);
    QVERIFY2(first.status == 0, first.err.constData());
    const QStringList kept = derivedFiles();
    QCOMPARE(kept.size(), 1);
    // The kept result is what the second run reads: a damaged copy would be refused and
    // rewritten, an intact one is left as it is.
    const QDateTime written = QFileInfo(kept.front()).lastModified();
    QTest::qWait(20);
    const CliRun second = runCli(args);
    QCOMPARE(second.status, 0);
    QCOMPARE(second.out, first.out);
    QCOMPARE(derivedFiles(), kept);
    QCOMPARE(QFileInfo(kept.front()).lastModified(), written);
    // adev (no fit) is another analysis: its own entry.
    QCOMPARE(runCli({"adev", path, "--column", "gy"}).status, 0);
    QCOMPARE(derivedFiles().size(), 2);
}

QTEST_GUILESS_MAIN(TestCliSource)
#include "tst_cli_source.moc"
