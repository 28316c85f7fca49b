// imutester-cli fit and simulate imu end to end: the JSON layout of issue #4, recordings in raw
// counts, the Kalibr file, and one-line errors with exit status 2.
#include "support/CliRun.h"

#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QMap>
#include <QTemporaryDir>
#include <QtTest>

#include <cmath>
#include <numbers>
#include <random>

using imutester::test::CliRun;
using imutester::test::runCli;

class TestFitCommand : public QObject {
    Q_OBJECT

private slots:
    void initTestCase() { QVERIFY(dir_.isValid()); }

    void simulatedGyroJson() {
        const QString file = dir_.filePath("gyro.csv");
        const CliRun sim = runCli({"simulate", "imu", "--samples", "200000", "--rate", "100", "--N",
                                   "0.03", "--K", "5e-3", "--seed", "5", "--output", file});
        QCOMPARE(sim.status, 0);
        const CliRun fit = runCli({"fit", file, "--column", "gx", "--format", "json"});
        QVERIFY2(fit.status == 0, fit.err.constData());
        const QJsonObject o = QJsonDocument::fromJson(fit.out).object();
        QCOMPARE(o["sensor"].toString(), QString("gyro"));
        QCOMPARE(o["rate_hz"].toDouble(), 100.0);
        const QJsonObject terms = o["terms"].toObject();
        for (const char* t : {"Q", "N", "B", "K", "R"}) {
            const QJsonObject term = terms[t].toObject();
            for (const char* key : {"value", "sigma", "density", "upper_limit"}) {
                QVERIFY2(term[key].isDouble() && std::isfinite(term[key].toDouble()), key);
            }
            QVERIFY(term["resolved"].isBool());
            QVERIFY(!term["unit"].toString().isEmpty());
        }
        const QJsonObject n = terms["N"].toObject();
        QVERIFY(n["resolved"].toBool());
        QCOMPARE(n["unit"].toString(), QString("deg/sqrt(h)"));
        QCOMPARE(n["density_unit"].toString(), QString("(deg/s)/sqrt(Hz)"));
        // 0.03 (deg/s)/sqrt(Hz) = 1.8 deg/sqrt(h); 200k samples pin it to 0.3 %.
        QVERIFY(std::abs(n["value"].toDouble() / 1.8 - 1.0) < 0.01);
        QVERIFY(std::abs(n["per_sample_sigma"].toDouble() / 0.3 - 1.0) < 0.01);
        QVERIFY(terms["K"].toObject()["resolved"].toBool());
        QVERIFY(!terms["Q"].toObject()["resolved"].toBool());
        QVERIFY(o["slope_readings"].toObject()["N"].toObject()["found"].toBool());
        QCOMPARE(o["tau_range"].toArray().size(), 2);
    }

    void recordingInCountsWithKalibr() {
        // A board recording in raw counts: the header's LSB sizes turn them into deg/s and g.
        const QString gyro = dir_.filePath("g.csv");
        QCOMPARE(runCli({"simulate", "imu", "--samples", "100000", "--rate", "100", "--N", "5",
                         "--seed", "1", "--output", gyro})
                     .status,
                 0);
        QFile in(gyro);
        QVERIFY(in.open(QIODevice::ReadOnly));
        QByteArray text = "# format: imutester-recording 1\n# poll_hz: 100\n"
                          "# accel_scale_g_per_lsb: 0.0039\n# gyro_scale_dps_per_lsb: 0.00875\n"
                          "seq,t_us,ax,gx\n";
        int row = 0;
        for (const QByteArray& line : in.readAll().split('\n')) {
            if (line.isEmpty() || line.startsWith('#') || line.startsWith("seq")) {
                continue;
            }
            const QList<QByteArray> cells = line.split(',');
            // Counts: the white noise of 5 counts/sqrt(Hz) in both columns, rounded.
            const double v = cells[2].toDouble();
            text += QByteArray::number(row) + ',' + cells[1] + ',' +
                    QByteArray::number(std::llround(v * 0.7)) + ',' +
                    QByteArray::number(std::llround(v)) + '\n';
            ++row;
        }
        const QString rec = dir_.filePath("rec.csv");
        QFile out(rec);
        QVERIFY(out.open(QIODevice::WriteOnly));
        out.write(text);
        out.close();
        const QString yaml = dir_.filePath("imu.yaml");
        const CliRun fit = runCli({"fit", rec, "--column", "gx", "--format", "json", "--kalibr",
                                   yaml, "--accel-column", "ax"});
        QVERIFY2(fit.status == 0, fit.err.constData());
        const QJsonObject o = QJsonDocument::fromJson(fit.out).object();
        QCOMPARE(o["units"].toString(), QString("deg/s"));
        QCOMPARE(o["scale"].toDouble(), 0.00875);
        const double n = o["terms"].toObject()["N"].toObject()["density"].toDouble();
        // 5 counts/sqrt(Hz) * 8.75 mdps = 0.04375 (deg/s)/sqrt(Hz), plus rounding (Q resolves
        // the rounding separately).
        QVERIFY2(std::abs(n / 0.04375 - 1.0) < 0.02, qPrintable(QString::number(n)));
        QFile y(yaml);
        QVERIFY(y.open(QIODevice::ReadOnly));
        const QString kalibr = y.readAll();
        QVERIFY(kalibr.contains("update_rate: 100"));
        // gyroscope_noise_density = 0.04375 deg/s/sqrt(Hz) in rad: 7.636e-4.
        const QString key = "gyroscope_noise_density: ";
        const int at = kalibr.indexOf(key);
        QVERIFY(at >= 0);
        const double g = kalibr.mid(at + key.size()).section(' ', 0, 0).toDouble();
        QVERIFY2(std::abs(g / 7.636e-4 - 1.0) < 0.02, qPrintable(QString::number(g)));
        QVERIFY(kalibr.contains("accelerometer_noise_density: "));
    }

    void badInput_data() {
        QTest::addColumn<QByteArray>("content");
        QTest::addColumn<QStringList>("options");
        QTest::addColumn<QString>("message");
        QByteArray constant = "# rate_hz: 50\nx\n";
        for (int i = 0; i < 200; ++i) {
            constant += "1.5\n";
        }
        QTest::newRow("constant column") << constant << QStringList{} << "constant";
        QTest::newRow("no rate") << QByteArray("x\n1\n2\n3\n") << QStringList{} << "--rate";
        QTest::newRow("kalibr without accel")
            << constant << QStringList{"--kalibr", "k.yaml"} << "--accel-column";
        QTest::newRow("unit of another sensor")
            << constant << QStringList{"--sensor", "gyro", "--units", "g"} << "not a unit";
    }

    void badInput() {
        QFETCH(QByteArray, content);
        QFETCH(QStringList, options);
        QFETCH(QString, message);
        const QString path = dir_.filePath("bad.csv");
        QFile f(path);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write(content);
        f.close();
        const CliRun r = runCli(QStringList{"fit", path} + options);
        QCOMPARE(r.status, 2);
        const QString err = QString::fromUtf8(r.err).trimmed();
        QVERIFY2(err.contains(message) && !err.contains('\n') && !err.contains("nan"),
                 qPrintable(err));
    }

    // Issue 25: fit --export writes the estimator's file from every axis of a recording. White
    // noise of known per-sample sigma s at 100 Hz has the density N = s / sqrt(100)
    // (docs/noise-terms.md); ORB-SLAM3 takes it in SI, here the worst axis inflated by 1.5.
    void exportEveryAxisForOrbSlam3() {
        const double sigma[6] = {0.1, 0.2, 0.15, 0.002, 0.003, 0.0025}; // deg/s and g
        std::mt19937_64 rng(3);
        std::normal_distribution<double> gauss;
        QByteArray text = "# rate_hz: 100\nseq,t_us,gx,gy,gz,ax,ay,az\n";
        for (int i = 0; i < 30000; ++i) {
            text += QByteArray::number(i) + ',' + QByteArray::number(qint64{i} * 10000);
            for (const double s : sigma) {
                text += ',' + QByteArray::number(s * gauss(rng), 'g', 7);
            }
            text += '\n';
        }
        const QString data = dir_.filePath("six.csv");
        QFile f(data);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write(text);
        f.close();
        const QString yaml = dir_.filePath("orb.yaml");
        const CliRun r = runCli({"fit", data, "--export", "orbslam3", "--axes", "worst",
                                 "--inflate", "1.5", "--output", yaml});
        QVERIFY2(r.status == 0, r.err.constData());
        QFile out(yaml);
        QVERIFY(out.open(QIODevice::ReadOnly));
        QMap<QString, double> v;
        for (const QByteArray& line : out.readAll().split('\n')) {
            const QList<QByteArray> kv = line.split('#').front().split(':');
            if (kv.size() == 2 && kv[0].startsWith("IMU.")) {
                v[QString(kv[0].trimmed())] = kv[1].trimmed().toDouble();
            }
        }
        const double gyroN = 1.5 * (0.2 / 10.0) * std::numbers::pi / 180.0; // gy, rad/s/sqrt(Hz)
        const double accelN = 1.5 * (0.003 / 10.0) * 9.80665;               // ay, m/s^2/sqrt(Hz)
        QVERIFY2(std::abs(v["IMU.NoiseGyro"] / gyroN - 1.0) < 0.03,
                 qPrintable(QString::number(v["IMU.NoiseGyro"])));
        QVERIFY2(std::abs(v["IMU.NoiseAcc"] / accelN - 1.0) < 0.03,
                 qPrintable(QString::number(v["IMU.NoiseAcc"])));
        QCOMPARE(v["IMU.Frequency"], 100.0);
        QVERIFY(v["IMU.GyroWalk"] > 0.0 && v["IMU.AccWalk"] > 0.0); // bounds, with a note
        QVERIFY(r.err.contains("not resolved by the fit"));
        // Bad input: no accelerometer, an unknown format, an inflation under 1.
        const QString gyroOnly = dir_.filePath("gyro-only.csv");
        QCOMPARE(runCli({"simulate", "imu", "--samples", "2000", "--rate", "100", "--N", "0.01",
                         "--output", gyroOnly})
                     .status,
                 0);
        const CliRun noAccel = runCli({"fit", gyroOnly, "--export", "kalibr"});
        QCOMPARE(noAccel.status, 2);
        QVERIFY(noAccel.err.contains("--export needs the accel axes"));
        QCOMPARE(runCli({"fit", data, "--export", "okvis"}).status, 2);
        QCOMPARE(runCli({"fit", data, "--export", "vins", "--inflate", "0.5"}).status, 2);
    }

private:
    QTemporaryDir dir_;
};

QTEST_GUILESS_MAIN(TestFitCommand)
#include "tst_fit_command.moc"
