// EstimatorExport (issue 25): Kalibr, OpenVINS, VINS and ORB-SLAM3 files from the fits of three
// gyroscope and three accelerometer axes. The expected values are written here from the
// formats' documented units (continuous-time densities in SI: Kalibr's "IMU Noise Model" wiki
// page, OpenVINS' kalibr_imu_chain.yaml, VINS-Mono's config comments, ORB-SLAM3's EuRoC.yaml)
// and the fitted figures, not from the writer.
#include "noise/EstimatorExport.h"

#include <QMap>
#include <QRegularExpression>
#include <QString>
#include <QStringList>
#include <QTest>

#include <numbers>

using namespace imutester;
using noise::NoiseTerm;

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kG = 9.80665;

noise::AxisFit axis(const char* channel, noise::RateUnit unit, double n, double k, bool kResolved) {
    noise::AxisFit a;
    a.channel = channel;
    a.unit = unit;
    auto& en = a.fit.terms[noise::termIndex(NoiseTerm::N)];
    en.term = NoiseTerm::N;
    en.value = n;
    en.upperLimit = 1.5 * n;
    en.resolved = true;
    auto& ek = a.fit.terms[noise::termIndex(NoiseTerm::K)];
    ek.term = NoiseTerm::K;
    ek.value = kResolved ? k : 0.2 * k;
    ek.upperLimit = k; // unresolved: the bound is what is written
    ek.resolved = kResolved;
    return a;
}

// Gyro in deg/s: N 0.010, 0.014, 0.012 (deg/s)/sqrt(Hz); K 1e-4, 2e-4 and an unresolved z with
// the bound 3e-4 (deg/s)/sqrt(s). Accelerometer in g: N 100, 120, 150 ug/sqrt(Hz); K 1e-5, 4e-5,
// 2e-5 g/sqrt(s).
const std::vector<noise::AxisFit> kGyro = {
    axis("gx", noise::RateUnit::DegPerSecond, 0.010, 1e-4, true),
    axis("gy", noise::RateUnit::DegPerSecond, 0.014, 2e-4, true),
    axis("gz", noise::RateUnit::DegPerSecond, 0.012, 3e-4, false)};
const std::vector<noise::AxisFit> kAccel = {axis("ax", noise::RateUnit::G, 100e-6, 1e-5, true),
                                            axis("ay", noise::RateUnit::G, 120e-6, 4e-5, true),
                                            axis("az", noise::RateUnit::G, 150e-6, 2e-5, true)};

// "key: value" lines of a YAML file (keys with their indentation stripped), comments removed.
QMap<QString, QString> keys(const std::string& text) {
    QMap<QString, QString> map;
    for (QString line : QString::fromStdString(text).split('\n')) {
        line = line.section('#', 0, 0).trimmed();
        const int colon = line.indexOf(':');
        if (colon > 0 && !line.startsWith('%')) {
            map[line.left(colon)] = line.mid(colon + 1).trimmed();
        }
    }
    return map;
}

void near(const QString& written, double expected) {
    bool ok = false;
    const double v = written.toDouble(&ok);
    QVERIFY2(ok, qPrintable(written));
    QVERIFY2(std::abs(v / expected - 1.0) < 1e-12,
             qPrintable(written + " != " + QString::number(expected, 'g', 17)));
}

} // namespace

class TestEstimatorExport : public QObject {
    Q_OBJECT

private slots:
    void reductions_data() {
        QTest::addColumn<int>("reduction");
        QTest::addColumn<double>("gyroN");
        QTest::addColumn<double>("gyroK");
        QTest::addColumn<double>("accelN");
        QTest::addColumn<double>("accelK");
        QTest::newRow("worst") << int(noise::AxisReduction::Worst) << 0.014 << 3e-4 << 150e-6
                               << 4e-5;
        QTest::newRow("mean") << int(noise::AxisReduction::Mean) << 0.012 << 2e-4 << 370e-6 / 3
                              << 7e-5 / 3;
        QTest::newRow("y") << int(noise::AxisReduction::Y) << 0.014 << 2e-4 << 120e-6 << 4e-5;
        QTest::newRow("z") << int(noise::AxisReduction::Z) << 0.012 << 3e-4 << 150e-6 << 2e-5;
    }
    void reductions() {
        QFETCH(int, reduction);
        QFETCH(double, gyroN);
        QFETCH(double, gyroK);
        QFETCH(double, accelN);
        QFETCH(double, accelK);
        const auto r = static_cast<noise::AxisReduction>(reduction);
        const noise::KalibrParameters p = noise::reduceAxes(kGyro, kAccel, r, 200.0);
        // The SI densities: (deg/s)/sqrt(Hz) * pi/180, g/sqrt(Hz) * 9.80665.
        QVERIFY(std::abs(p.gyroscopeNoiseDensity / (gyroN * kDegToRad) - 1.0) < 1e-12);
        QVERIFY(std::abs(p.gyroscopeRandomWalk / (gyroK * kDegToRad) - 1.0) < 1e-12);
        QVERIFY(std::abs(p.accelerometerNoiseDensity / (accelN * kG) - 1.0) < 1e-12);
        QVERIFY(std::abs(p.accelerometerRandomWalk / (accelK * kG) - 1.0) < 1e-12);
        // gz's random walk is a bound, and says so, whenever gz is among the axes used.
        const bool usesZ = r != noise::AxisReduction::Y;
        QCOMPARE(!p.notes.empty(), usesZ);
    }

    void eachFormatsKeysAndUnits_data() {
        QTest::addColumn<int>("format");
        QTest::addColumn<QStringList>("names"); // gyro N, accel N, gyro K, accel K, rate
        QTest::newRow("kalibr") << int(noise::ExportFormat::Kalibr)
                                << QStringList{"gyroscope_noise_density",
                                               "accelerometer_noise_density",
                                               "gyroscope_random_walk", "accelerometer_random_walk",
                                               "update_rate"};
        QTest::newRow("openvins") << int(noise::ExportFormat::OpenVins)
                                  << QStringList{"gyroscope_noise_density",
                                                 "accelerometer_noise_density",
                                                 "gyroscope_random_walk",
                                                 "accelerometer_random_walk", "update_rate"};
        QTest::newRow("vins") << int(noise::ExportFormat::Vins)
                              << QStringList{"gyr_n", "acc_n", "gyr_w", "acc_w", ""};
        QTest::newRow("orbslam3") << int(noise::ExportFormat::OrbSlam3)
                                  << QStringList{"IMU.NoiseGyro", "IMU.NoiseAcc", "IMU.GyroWalk",
                                                 "IMU.AccWalk", "IMU.Frequency"};
    }
    void eachFormatsKeysAndUnits() {
        QFETCH(int, format);
        QFETCH(QStringList, names);
        const auto f = static_cast<noise::ExportFormat>(format);
        const noise::KalibrParameters p =
            noise::reduceAxes(kGyro, kAccel, noise::AxisReduction::Worst, 200.0);
        const std::string text = noise::formatExport(
            f, p, {"bench/unit7.csv", "2026-12-21T10:00:00Z", noise::AxisReduction::Worst, 2.5});
        const QMap<QString, QString> k = keys(text);
        // Worst axes, times the inflation 2.5, in SI continuous-time units.
        near(k[names[0]], 2.5 * 0.014 * kDegToRad);
        near(k[names[1]], 2.5 * 150e-6 * kG);
        near(k[names[2]], 2.5 * 3e-4 * kDegToRad);
        near(k[names[3]], 2.5 * 4e-5 * kG);
        if (!names[4].isEmpty()) {
            near(k[names[4]], 200.0); // the rate is never inflated
        }
        // The comment: source, date, axes, inflation, and the bound written for gz.
        const QString t = QString::fromStdString(text);
        QVERIFY(t.contains("# source: bench/unit7.csv\n"));
        QVERIFY(t.contains("# date: 2026-12-21T10:00:00Z\n"));
        QVERIFY(t.contains("# axes: worst\n"));
        QVERIFY(t.contains("# inflation: 2.5 (every value multiplied by it)\n"));
        QVERIFY(t.contains("gyroscope_random_walk: not resolved by the fit; the 97.7 % upper limit "
                           "is written (gz)"));
        // OpenCV's FileStorage (OpenVINS, VINS, ORB-SLAM3) wants its directive first.
        QCOMPARE(t.startsWith("%YAML:1.0\n"), f != noise::ExportFormat::Kalibr);
        QVERIFY(!t.contains(QRegularExpression("\\b(nan|inf)\\b")));
    }

    void unitsRoundTrip() {
        // The written SI value, turned back by the inverse of noise::toSi, is the fitted figure.
        const noise::KalibrParameters p =
            noise::reduceAxes(kGyro, kAccel, noise::AxisReduction::X, 100.0);
        const QMap<QString, QString> k = keys(noise::formatExport(
            noise::ExportFormat::OrbSlam3, p, {"f.csv", "d", noise::AxisReduction::X, 1.0}));
        const double gyroN =
            k["IMU.NoiseGyro"].toDouble() / noise::toSi(noise::RateUnit::DegPerSecond);
        const double accelK = k["IMU.AccWalk"].toDouble() / noise::toSi(noise::RateUnit::G);
        QVERIFY(std::abs(gyroN / 0.010 - 1.0) < 1e-12);
        QVERIFY(std::abs(accelK / 1e-5 - 1.0) < 1e-12);
    }

    void names() {
        QCOMPARE(noise::parseExportFormat("openvins"), noise::ExportFormat::OpenVins);
        QVERIFY(!noise::parseExportFormat("okvis"));
        QCOMPARE(noise::parseAxisReduction("mean"), noise::AxisReduction::Mean);
        QVERIFY(!noise::parseAxisReduction("w"));
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument,
                                 (void)noise::reduceAxes(kGyro, {}, noise::AxisReduction::X, 1.0));
    }
};

QTEST_APPLESS_MAIN(TestEstimatorExport)
#include "tst_estimator_export.moc"
