// Issue 23 items 4 and 5: a header-less text file's columns get sensors, units and names, its
// time column a unit from its spacing; units that cannot be right are named with the unit the
// values look like. The inputs are written here (a static IMU: gravity 9.80665 m/s2 on z, the
// earth's field about 48 uT, a gyroscope's bias of a few deg/s).

#include "analysis/DataSet.h"
#include "analysis/SourceHeader.h"
#include "analysis/UnitPlausibility.h"
#include "store/TableImport.h"

#include <QFile>
#include <QTemporaryDir>
#include <QTest>

#include <cmath>
#include <numbers>

using namespace imutester;

class TestUnitPlausibility : public QObject {
    Q_OBJECT
private slots:
    void tripleStatisticsOfKnownValues();
    void suggestions_data();
    void suggestions();
    void aSuggestionAppliedIsPlausible();
    void gyroscopeUncheckedWithoutRest();
    void timeUnitFromSpacing_data();
    void timeUnitFromSpacing();
    void headerlessColumnsGetKindsAndNames_data();
    void headerlessColumnsGetKindsAndNames();
    void milliUnitsAreScaled();

private:
    QTemporaryDir dir_;
};

namespace {

// Three axes of n rows: (x, y, z) plus a small deterministic wobble (amplitude `noise`).
std::vector<analysis::Channel> triple(noise::Sensor sensor, const std::string& unit,
                                      const char* names, double x, double y, double z,
                                      double noise = 1e-3, int n = 500) {
    std::vector<analysis::Channel> out;
    const double mean[3] = {x, y, z};
    for (int k = 0; k < 3; ++k) {
        auto values = std::make_shared<std::vector<double>>();
        for (int i = 0; i < n; ++i) {
            values->push_back(mean[k] + noise * (((i * 7919 + k * 104729) % 201) - 100) / 100.0);
        }
        analysis::Channel c;
        c.name = std::string(1, names[0]) + static_cast<char>('x' + k);
        c.unit = unit;
        c.sensor = sensor;
        c.values = std::move(values);
        out.push_back(std::move(c));
    }
    return out;
}

analysis::DataSet dataSet(std::vector<std::vector<analysis::Channel>> triples) {
    analysis::DataSet set;
    set.source = "imu.txt";
    set.sampleRateHz = 10.0;
    for (auto& t : triples) {
        for (auto& c : t) {
            set.channels.push_back(std::move(c));
        }
    }
    set.rows = set.channels.front().values->size();
    return set;
}

constexpr double kG = 9.80665;
constexpr double kDeg = 180.0 / std::numbers::pi;

} // namespace

void TestUnitPlausibility::tripleStatisticsOfKnownValues() {
    const std::vector<double> x{3.0, 3.0, 0.0}, y{4.0, 4.0, 0.0}, z{0.0, 0.0, 10.0};
    const analysis::TripleStatistics s = analysis::tripleStatistics(x, y, z);
    QCOMPARE(s.medianMagnitude, 5.0); // magnitudes 5, 5, 10
    // |mean| of (2, 8/3, 10/3): sqrt(4 + 64/9 + 100/9).
    QCOMPARE(s.meanMagnitude, std::sqrt(4.0 + 64.0 / 9.0 + 100.0 / 9.0));
    // Standard deviation of (5, 5, 10) is sqrt(50/9); over the median 5.
    QCOMPARE(s.spread, std::sqrt(50.0 / 9.0) / 5.0);
}

void TestUnitPlausibility::suggestions_data() {
    QTest::addColumn<int>("sensor");
    QTest::addColumn<QString>("unit");
    QTest::addColumn<double>("x");
    QTest::addColumn<double>("y");
    QTest::addColumn<double>("z");
    QTest::addColumn<QString>("looksLike"); // "" for none
    QTest::addColumn<QString>("suggested");
    QTest::addColumn<double>("factor");
    const int a = static_cast<int>(noise::Sensor::Accelerometer);
    const int m = static_cast<int>(noise::Sensor::Magnetometer);
    const int w = static_cast<int>(noise::Sensor::Gyroscope);
    // The real .db3 bag: mg taken as m/s2 (az = 988 "m/s2" at rest).
    QTest::newRow("mg as m/s2") << a << "m/s2" << 12.0 << -153.0 << 976.0 << "mg"
                                << "g" << 1e-3;
    QTest::newRow("m/s2 right") << a << "m/s2" << 0.1 << 0.2 << kG << ""
                                << "" << 1.0;
    QTest::newRow("g right, tilted") << a << "g" << 0.5 << 0.0 << 0.85 << ""
                                     << "" << 1.0;
    QTest::newRow("m/s2 as g") << a << "g" << 0.0 << 0.0 << kG << "m/s2"
                               << "m/s2" << 1.0;
    QTest::newRow("g as m/s2") << a << "m/s2" << 0.0 << 0.0 << 1.0 << "g"
                               << "g" << 1.0;
    QTest::newRow("mg as g") << a << "g" << 0.0 << 0.0 << 1000.0 << "mg"
                             << "g" << 1e-3;
    QTest::newRow("uT right") << m << "uT" << 20.0 << 0.0 << -43.0 << ""
                              << "" << 1.0;
    QTest::newRow("uT as gauss") << m << "gauss" << 20.0 << 0.0 << -43.0 << "uT"
                                 << "uT" << 1.0;
    QTest::newRow("gauss as uT") << m << "uT" << 0.2 << 0.0 << -0.43 << "gauss"
                                 << "gauss" << 1.0;
    QTest::newRow("nT as uT") << m << "uT" << 2e4 << 0.0 << -4.3e4 << "nT"
                              << "uT" << 1e-3;
    // At rest (the accelerometer below is still): a bias of (0.5, -1.5, 2) deg/s taken as rad/s.
    QTest::newRow("deg/s as rad/s") << w << "rad/s" << 0.5 << -1.5 << 2.0 << "deg/s"
                                    << "deg/s" << 1.0;
    QTest::newRow("rad/s right") << w << "rad/s" << 0.01 << -0.02 << 0.005 << ""
                                 << "" << 1.0;
    // The bag's deg/s converted as if rad/s: 57.3 times the bias.
    QTest::newRow("deg/s converted twice")
        << w << "deg/s" << 0.5 * kDeg << -1.5 * kDeg << 2.0 * kDeg << "deg/s converted as if rad/s"
        << "deg/s" << 1.0 / kDeg;
    QTest::newRow("deg/s right") << w << "deg/s" << 0.5 << -1.5 << 2.0 << ""
                                 << "" << 1.0;
}

void TestUnitPlausibility::suggestions() {
    QFETCH(int, sensor);
    QFETCH(QString, unit);
    QFETCH(double, x);
    QFETCH(double, y);
    QFETCH(double, z);
    QFETCH(QString, looksLike);
    QFETCH(QString, suggested);
    QFETCH(double, factor);
    const auto s = static_cast<noise::Sensor>(sensor);
    std::vector<std::vector<analysis::Channel>> triples;
    triples.push_back(triple(s, unit.toStdString(),
                             s == noise::Sensor::Magnetometer ? "m"
                             : s == noise::Sensor::Gyroscope  ? "g"
                                                              : "a",
                             x, y, z));
    if (s == noise::Sensor::Gyroscope) {
        triples.push_back(triple(noise::Sensor::Accelerometer, "m/s2", "a", 0.0, 0.0, kG, 0.02));
    }
    const std::vector<analysis::UnitSuggestion> found = analysis::checkUnits(dataSet(triples));
    if (looksLike.isEmpty()) {
        QVERIFY2(found.empty(), found.empty() ? "" : found.front().message.c_str());
        return;
    }
    QCOMPARE(found.size(), std::size_t{1});
    const analysis::UnitSuggestion& f = found.front();
    QCOMPARE(QString::fromStdString(f.looksLike), looksLike);
    QCOMPARE(QString::fromStdString(f.suggestedUnit), suggested);
    QCOMPARE(f.factor, factor);
    QCOMPARE(QString::fromStdString(f.unit), unit);
    QCOMPARE(f.channels.size(), std::size_t{3});
    // One line naming the file, the axes and the unit it suggests.
    QVERIFY(!QString::fromStdString(f.message).contains('\n'));
    QVERIFY2(f.message.starts_with("imu.txt: ") && f.message.find(f.looksLike) != std::string::npos,
             f.message.c_str());
}

// Applied, the suggestion leaves nothing to suggest: the accelerometer reads 1 g.
void TestUnitPlausibility::aSuggestionAppliedIsPlausible() {
    const analysis::DataSet set =
        dataSet({triple(noise::Sensor::Accelerometer, "m/s2", "a", 12.0, -153.0, 976.0),
                 triple(noise::Sensor::Gyroscope, "rad/s", "g", 0.5, -1.5, 2.0)});
    std::vector<analysis::UnitSuggestion> found = analysis::checkUnits(set);
    QCOMPARE(found.size(), std::size_t{2}); // mg, and deg/s once the board is seen at rest
    analysis::DataSet fixed = set;
    for (const analysis::UnitSuggestion& s : found) {
        fixed = analysis::applySuggestion(fixed, s);
    }
    QVERIFY(analysis::checkUnits(fixed).empty());
    QCOMPARE(fixed.channels[2].unit, std::string("g"));
    QCOMPARE((*fixed.channels[2].values)[0], (*set.channels[2].values)[0] * 1e-3);
    QCOMPARE(fixed.channels[3].unit, std::string("deg/s"));
    QCOMPARE((*fixed.channels[3].values)[0], (*set.channels[3].values)[0]);
}

// A gyroscope's magnitude is not checked without an accelerometer at rest: the board may turn.
void TestUnitPlausibility::gyroscopeUncheckedWithoutRest() {
    QVERIFY(analysis::checkUnits(
                dataSet({triple(noise::Sensor::Gyroscope, "rad/s", "g", 0.5, -1.5, 2.0)}))
                .empty());
    // Shaken: |a| varies by far more than 5 %.
    QVERIFY(analysis::checkUnits(
                dataSet({triple(noise::Sensor::Gyroscope, "rad/s", "g", 0.5, -1.5, 2.0),
                         triple(noise::Sensor::Accelerometer, "m/s2", "a", 0.0, 0.0, kG, 4.0)}))
                .empty());
}

void TestUnitPlausibility::timeUnitFromSpacing_data() {
    QTest::addColumn<double>("first");
    QTest::addColumn<double>("interval");
    QTest::addColumn<QString>("unit");
    QTest::newRow("10 Hz in s") << 0.0 << 0.1 << "s";
    QTest::newRow("100 Hz in s") << 1234.5 << 0.01 << "s";
    QTest::newRow("1 kHz in ms") << 0.0 << 1.0 << "ms";
    QTest::newRow("200 Hz in us") << 0.0 << 5000.0 << "us";
    QTest::newRow("1 kHz in ns") << 0.0 << 1e6 << "ns";
    QTest::newRow("epoch s, 100 Hz") << 1.7e9 << 0.01 << "s";
    QTest::newRow("epoch ms, 100 Hz") << 1.7e12 << 10.0 << "ms";
    QTest::newRow("epoch us, 1 kHz") << 1.7e15 << 1000.0 << "us";
    QTest::newRow("30 ms: 33 Hz") << 0.0 << 30.0 << "ms";
    QTest::newRow("none fits: s") << 0.0 << 3e9 << "s";
}

void TestUnitPlausibility::timeUnitFromSpacing() {
    QFETCH(double, first);
    QFETCH(double, interval);
    QFETCH(QString, unit);
    QCOMPARE(QString::fromStdString(analysis::timeUnitFromSpacing(first, interval)), unit);
}

void TestUnitPlausibility::headerlessColumnsGetKindsAndNames_data() {
    QTest::addColumn<bool>("accelFirst");
    QTest::addColumn<double>("timeScale"); // the time column's values per second
    QTest::newRow("t wx wy wz ax ay az, s") << false << 1.0;
    QTest::newRow("t ax ay az wx wy wz, us") << true << 1e6;
}

// The real recording: header-less "t wx wy wz ax ay az" at 10 Hz, rad/s and m/s2, at rest.
void TestUnitPlausibility::headerlessColumnsGetKindsAndNames() {
    QFETCH(bool, accelFirst);
    QFETCH(double, timeScale);
    QByteArray text;
    for (int i = 0; i < 300; ++i) {
        const double w[3] = {0.01, -0.02, 0.005};
        const double a[3] = {0.05, -0.1, kG};
        text += QByteArray::number(i * 0.1 * timeScale, 'f', 3);
        for (int k = 0; k < 6; ++k) {
            const bool accel = accelFirst ? k < 3 : k >= 3;
            const double wobble = (((i * 7919 + k * 104729) % 201) - 100) * 1e-5;
            text += ' ' + QByteArray::number((accel ? a[k % 3] : w[k % 3]) + wobble, 'g', 9);
        }
        text += '\n';
    }
    const QString path = dir_.filePath(QStringLiteral("imu.txt"));
    QFile f(path);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write(text);
    f.close();
    store::ImportOptions options;
    options.useCache = false;
    const store::ImportedTable imported = store::importTable(path.toStdString(), options);
    const analysis::ColumnMapping mapping = analysis::defaultMapping(imported);
    QCOMPARE(mapping.sampleRateHz, 10.0);
    QCOMPARE(mapping.timeColumn, std::string("1"));
    QCOMPARE(mapping.timeToSeconds, 1.0 / timeScale);
    QCOMPARE(mapping.columns, (std::vector<std::string>{"2", "3", "4", "5", "6", "7"}));
    const analysis::DataSet set = analysis::makeDataSet(imported, mapping);
    QCOMPARE(set.channels.size(), std::size_t{6});
    const std::vector<std::string> expected =
        accelFirst ? std::vector<std::string>{"ax", "ay", "az", "gx", "gy", "gz"}
                   : std::vector<std::string>{"gx", "gy", "gz", "ax", "ay", "az"};
    for (std::size_t k = 0; k < 6; ++k) {
        const analysis::Channel& c = set.channels[k];
        QCOMPARE(c.name, expected[k]);
        QCOMPARE(c.unit, std::string(c.name[0] == 'a' ? "m/s2" : "rad/s"));
        QVERIFY(c.sensor ==
                (c.name[0] == 'a' ? noise::Sensor::Accelerometer : noise::Sensor::Gyroscope));
    }
    QVERIFY(analysis::checkUnits(set).empty()); // the real recording's units are right
}

// A unit the noise terms do not know is shown in one they do: mg as g, nT as uT.
void TestUnitPlausibility::milliUnitsAreScaled() {
    io::TextTable table;
    table.source = "mg.csv";
    table.names = table.fileColumns = {"a", "b"};
    table.columns = {{988.0, 990.0}, {45000.0, 45010.0}};
    table.rows = 2;
    analysis::ColumnMapping mapping;
    mapping.columns = {"a", "b"};
    mapping.sampleRateHz = 100.0;
    mapping.kinds = {{"a", "mg", noise::Sensor::Accelerometer},
                     {"b", "nT", noise::Sensor::Magnetometer}};
    const analysis::DataSet set = analysis::makeDataSet(table, mapping);
    QCOMPARE(set.channels[0].unit, std::string("g"));
    QCOMPARE((*set.channels[0].values)[0], 0.988);
    QCOMPARE(set.channels[1].unit, std::string("uT"));
    QCOMPARE((*set.channels[1].values)[1], 45.01);
}

QTEST_GUILESS_MAIN(TestUnitPlausibility)
#include "tst_unit_plausibility.moc"
