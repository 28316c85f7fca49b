// Spec (issue 25): the shipped datasheet specs, the JSON form, unit conversion through
// core/noise's units, and one-line errors naming the file, line and key.
#include "judge/Spec.h"

#include "io/InputError.h"

#include <QTest>

#include <string>

using namespace imutester;
using judge::SpecTerm;
using noise::Sensor;

namespace {

const std::vector<std::string> kShipped = {IMUTESTER_TEST_DATA "/../../specs"};

// The message parseSpec throws for text, or "" when it parses.
std::string errorOf(const std::string& text) {
    try {
        (void)judge::parseSpec(text, "my.json");
    } catch (const io::InputError& e) {
        return e.what();
    }
    return "";
}

} // namespace

class TestSpec : public QObject {
    Q_OBJECT

private slots:
    void shippedSpecsCarryTheirDatasheetValues() {
        QCOMPARE(judge::shippedSpecs(kShipped),
                 (std::vector<std::string>{"ADXL345", "HMC5883L", "L3G4200D"}));
        // L3G4200D Table 4: Rn 0.03 dps/sqrt(Hz), a factor 1 from deg/s coefficients.
        const judge::Spec g = judge::loadSpec("l3g4200d", kShipped);
        QCOMPARE(g.sensor, Sensor::Gyroscope);
        const judge::SpecLimit* n = g.limit(SpecTerm::N, "x");
        QVERIFY(n != nullptr);
        QCOMPARE(n->max, 0.03);
        QCOMPARE(n->unitFactor, 1.0);
        QVERIFY(g.datasheet.find("Table 4") != std::string::npos);
        // ADXL345 Rev. E Table 1: the z axis has its own, larger, limits.
        const judge::Spec a = judge::loadSpec("ADXL345", kShipped);
        QCOMPARE(a.sensor, Sensor::Accelerometer);
        QCOMPARE(a.limit(SpecTerm::N, "x")->max, 290.0);
        QCOMPARE(a.limit(SpecTerm::N, "z")->max, 430.0);
        QCOMPARE(a.limit(SpecTerm::Sigma, "y")->max, 2.925);
        QCOMPARE(a.limit(SpecTerm::Sigma, "z")->max, 4.29);
        QCOMPARE(a.limit(SpecTerm::Sigma, "z")->odrHz, 100.0);
        QCOMPARE(a.limit(SpecTerm::N, "x")->unitFactor, 1e6); // g -> ug
        QVERIFY(a.limit(SpecTerm::B, "x") == nullptr);
        // HMC5883L: 2 milli-gauss noise floor, mgauss from gauss coefficients.
        const judge::Spec m = judge::loadSpec("HMC5883L", kShipped);
        QCOMPARE(m.sensor, Sensor::Magnetometer);
        QCOMPARE(m.limit(SpecTerm::Sigma, "z")->max, 2.0);
        QCOMPARE(m.limit(SpecTerm::Sigma, "z")->unitFactor, 1e3);
        QCOMPARE(m.limit(SpecTerm::Sigma, "z")->odrHz, 15.0);
    }

    void unitFactors_data() {
        QTest::addColumn<int>("sensor");
        QTest::addColumn<int>("term");
        QTest::addColumn<QString>("unit");
        QTest::addColumn<double>("factor");
        // Coefficients in deg/s, g, gauss (docs/noise-terms.md, "Units"):
        // (deg/s)/sqrt(Hz) = 60 deg/sqrt(h); deg/s = 3600 deg/h; deg/s^(3/2) = 216000 deg/h^(3/2).
        const int g = static_cast<int>(Sensor::Gyroscope);
        const int a = static_cast<int>(Sensor::Accelerometer);
        const int m = static_cast<int>(Sensor::Magnetometer);
        const int n = static_cast<int>(SpecTerm::N);
        const int b = static_cast<int>(SpecTerm::B);
        const int k = static_cast<int>(SpecTerm::K);
        const int s = static_cast<int>(SpecTerm::Sigma);
        const double rad = 3.14159265358979323846 / 180.0;
        QTest::newRow("gyro N deg/sqrt(h)") << g << n << "deg/sqrt(h)" << 60.0;
        QTest::newRow("gyro N dps/sqrt(Hz)") << g << n << "dps/sqrt(Hz)" << 1.0;
        QTest::newRow("gyro N (rad/s)/sqrt(Hz)") << g << n << "(rad/s)/sqrt(Hz)" << rad;
        QTest::newRow("gyro N mdps/sqrt(Hz)") << g << n << "mdps / sqrt(Hz)" << 1e3;
        QTest::newRow("gyro B deg/h") << g << b << "deg/h" << 3600.0;
        QTest::newRow("gyro K deg/h^(3/2)") << g << k << "deg/h^(3/2)" << 216000.0;
        QTest::newRow("accel N ug/sqrt(Hz)") << a << n << "ug/sqrt(Hz)" << 1e6;
        QTest::newRow("accel N m/s/sqrt(h)") << a << n << "m/s/sqrt(h)" << 9.80665 * 60.0;
        QTest::newRow("accel B mg") << a << b << "mg" << 1e3;
        QTest::newRow("accel B micro sign") << a << b << "\xC2\xB5g" << 1e6;
        QTest::newRow("accel sigma m/s^2") << a << s << "m/s^2" << 9.80665;
        QTest::newRow("mag sigma uT") << m << s << "uT" << 100.0;
        QTest::newRow("mag B nT") << m << b << "nT" << 1e5;
    }
    void unitFactors() {
        QFETCH(int, sensor);
        QFETCH(int, term);
        QFETCH(QString, unit);
        QFETCH(double, factor);
        const std::optional<double> f = judge::unitFactor(
            static_cast<Sensor>(sensor), static_cast<SpecTerm>(term), unit.toStdString());
        QVERIFY2(f.has_value(), qPrintable(unit));
        QVERIFY2(std::abs(*f / factor - 1.0) < 1e-12, qPrintable(QString::number(*f)));
    }

    void theIssuesExampleParses() {
        const judge::Spec s = judge::parseSpec(
            R"json({"name": "L3G4200D", "sensor": "gyro", "limits": {"N": {"max": 0.03, "unit":
    "deg/s/sqrt(Hz)"}, "B": {"max": 20, "unit": "deg/h"}}})json",
            "issue.json");
        QCOMPARE(s.limits.size(), std::size_t{2});
        QCOMPARE(s.limit(SpecTerm::B, "")->max, 20.0);
        QCOMPARE(s.limit(SpecTerm::B, "")->unitFactor, 3600.0);
        QCOMPARE(s.limit(SpecTerm::B, "")->line, std::size_t{2});
    }

    void badSpecs_data() {
        QTest::addColumn<QString>("text");
        QTest::addColumn<QString>("message");
        QTest::newRow("unknown term")
            << "{\"name\": \"x\", \"sensor\": \"gyro\",\n \"limits\": {\"W\": {\"max\": 1, "
               "\"unit\": \"deg/h\"}}}"
            << "my.json:2:18: key limits.W: unknown term 'W'";
        QTest::newRow("negative limit")
            << "{\"name\": \"x\", \"sensor\": \"gyro\", \"limits\": {\n\"B\": {\"max\": -3, "
               "\"unit\": \"deg/h\"}}}"
            << "my.json:2:14: key limits.B.max: must be a positive number";
        QTest::newRow("unit of another sensor")
            << "{\"name\": \"x\", \"sensor\": \"accel\", \"limits\": {\n\n\"B\": {\"max\": 3, "
               "\"unit\": \"deg/h\"}}}"
            << "my.json:3:25: key limits.B.unit: 'deg/h' is not a unit of B for an accelerometer";
        QTest::newRow("unit of another term")
            << "{\"name\": \"x\", \"sensor\": \"gyro\", \"limits\": {\"N\": {\"max\": 3, "
               "\"unit\": \"deg/h\"}}}"
            << "my.json:1:68: key limits.N.unit: 'deg/h' is not a unit of N for a gyroscope";
        QTest::newRow("sigma without rate")
            << "{\"name\": \"x\", \"sensor\": \"mag\", \"limits\": {\"sigma\": {\"max\": 2, "
               "\"unit\": \"mgauss\"}}}"
            << "key limits.sigma: a per-sample noise needs the output data rate";
        QTest::newRow("unknown axis")
            << "{\"name\": \"x\", \"sensor\": \"gyro\", \"limits\": {\"N_w\": {\"max\": 3, "
               "\"unit\": \"deg/sqrt(h)\"}}}"
            << "key limits.N_w: 'w' is not an axis";
        QTest::newRow("unknown sensor") << "{\"name\": \"x\", \"sensor\": \"baro\", \"limits\": {}}"
                                        << "my.json:1:25: key sensor: 'baro' is not a sensor";
        QTest::newRow("missing name") << "{\"sensor\": \"gyro\", \"limits\": {}}"
                                      << "my.json:1:1: key name: missing";
        QTest::newRow("unknown top key") << "{\"name\": \"x\", \"sensr\": \"gyro\"}"
                                         << "my.json:1:24: key sensr: unknown key";
        QTest::newRow("malformed json") << "{\"name\": \"x\",\n \"sensor\" \"gyro\"}"
                                        << "my.json:2:11: expected ':'";
        QTest::newRow("text as limit")
            << "{\"name\": \"x\", \"sensor\": \"gyro\", \"limits\": {\"N\": {\"max\": \"0.03\", "
               "\"unit\": \"deg/sqrt(h)\"}}}"
            << "key limits.N.max: must be a number, not string";
    }
    void badSpecs() {
        QFETCH(QString, text);
        QFETCH(QString, message);
        const QString error = QString::fromStdString(errorOf(text.toStdString()));
        QVERIFY2(error.startsWith("my.json:") || message.startsWith("key"), qPrintable(error));
        QVERIFY2(error.contains(message), qPrintable(error));
        QVERIFY(!error.contains('\n'));
    }

    void unknownShippedNameListsTheShippedOnes() {
        try {
            (void)judge::loadSpec("MPU6050", kShipped);
            QFAIL("no error");
        } catch (const io::InputError& e) {
            const QString m = e.what();
            QVERIFY2(m.contains("MPU6050") && m.contains("ADXL345, HMC5883L, L3G4200D"), e.what());
        }
    }
};

QTEST_APPLESS_MAIN(TestSpec)
#include "tst_spec.moc"
