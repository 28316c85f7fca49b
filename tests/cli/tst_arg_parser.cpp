// cli::ArgParser and the strict number parsing the CLI and the GUI's option fields share.
#include "cli/ArgParser.h"
#include "io/InputError.h"

#include <QtTest>

#include <string>
#include <vector>

using namespace imutester;

class TestArgParser : public QObject {
    Q_OBJECT
private slots:
    void numbers_data();
    void numbers();
    void integers_data();
    void integers();
    void optionsAndPositionals();
    void repeatableOption();
    void durations_data();
    void durations();
};

void TestArgParser::numbers_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<bool>("valid");
    QTest::addColumn<double>("value");
    QTest::newRow("plain") << "100" << true << 100.0;
    QTest::newRow("plus") << "+1e3" << true << 1000.0;
    QTest::newRow("minus") << "-.5" << true << -0.5;
    // Issue #8 (fuzz_cli_arg_parser): "+-5" was read as -5.
    QTest::newRow("plus minus") << "+-5" << false << 0.0;
    QTest::newRow("plus plus") << "++5" << false << 0.0;
    QTest::newRow("lone plus") << "+" << false << 0.0;
    QTest::newRow("infinite") << "inf" << false << 0.0;
    QTest::newRow("trailing text") << "5x" << false << 0.0;
}

void TestArgParser::numbers() {
    QFETCH(QString, text);
    QFETCH(bool, valid);
    QFETCH(double, value);
    try {
        const double v = cli::parseFiniteNumber(text.toStdString(), "--rate");
        QVERIFY(valid);
        QCOMPARE(v, value);
    } catch (const io::InputError& e) {
        QVERIFY2(!valid, e.what());
        QCOMPARE(std::string(e.what()),
                 "--rate: '" + text.toStdString() + "' is not a finite number");
    }
}

void TestArgParser::integers_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<bool>("valid");
    QTest::addColumn<qint64>("value");
    QTest::newRow("plain") << "42" << true << qint64{42};
    QTest::newRow("plus") << "+42" << true << qint64{42};
    QTest::newRow("exponent") << "1e6" << true << qint64{1000000};
    QTest::newRow("negative") << "-3" << true << qint64{-3};
    // Issue #8 (fuzz_cli_arg_parser): "+-5" was read as -5, also through the exponent form.
    QTest::newRow("plus minus") << "+-5" << false << qint64{0};
    QTest::newRow("plus minus exponent") << "+-5e0" << false << qint64{0};
    QTest::newRow("fraction") << "1.5" << false << qint64{0};
}

void TestArgParser::integers() {
    QFETCH(QString, text);
    QFETCH(bool, valid);
    QFETCH(qint64, value);
    cli::ArgParser parser("test", {{"count", true, "N", "how many"}});
    const std::vector<std::string> args{"--count", text.toStdString()};
    parser.parse(args);
    try {
        const std::int64_t v = parser.integerOr("count", 7);
        QVERIFY(valid);
        QCOMPARE(qint64{v}, value);
    } catch (const io::InputError& e) {
        QVERIFY2(!valid, e.what());
        QCOMPARE(std::string(e.what()),
                 "--count: '" + text.toStdString() + "' is not a whole number");
    }
}

void TestArgParser::optionsAndPositionals() {
    cli::ArgParser parser("adev", {{"rate", true, "HZ", "rate"}, {"quiet", false, "", "quiet"}});
    const std::vector<std::string> args{"in.csv", "--rate=200", "--quiet", "--", "--x"};
    parser.parse(args);
    QCOMPARE(parser.positional(), (std::vector<std::string>{"in.csv", "--x"}));
    QCOMPARE(parser.positiveNumberOr("rate", 1.0), 200.0);
    QVERIFY(parser.has("quiet"));
    cli::ArgParser twice("adev", {{"quiet", false, "", "quiet"}});
    const std::vector<std::string> again{"--quiet", "--quiet"};
    QVERIFY_THROWS_EXCEPTION(io::InputError, twice.parse(again));
}

// Issue 24: record --port A --port B ...; any other option given twice is still refused.
void TestArgParser::repeatableOption() {
    cli::ArgParser parser("record",
                          {{"port", true, "PORT", "port", true}, {"baud", true, "B", "baud"}});
    const std::vector<std::string> args{"--port", "/dev/ttyUSB0", "--port=/dev/ttyUSB1", "--port",
                                        "/tmp/b"};
    parser.parse(args);
    QCOMPARE(parser.values("port"),
             (std::vector<std::string>{"/dev/ttyUSB0", "/dev/ttyUSB1", "/tmp/b"}));
    QCOMPARE(parser.valueOr("port", ""), std::string("/dev/ttyUSB0"));
    QVERIFY(parser.values("baud").empty());
    cli::ArgParser once("record",
                        {{"port", true, "PORT", "port", true}, {"baud", true, "B", "baud"}});
    const std::vector<std::string> twice{"--baud", "9600", "--baud", "115200"};
    QVERIFY_THROWS_EXCEPTION(io::InputError, once.parse(twice));
}

void TestArgParser::durations_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<double>("seconds"); // -1: refused
    QTest::newRow("plain seconds") << "2.5" << 2.5;
    QTest::newRow("seconds") << "90s" << 90.0;
    QTest::newRow("minutes") << "15m" << 900.0;
    QTest::newRow("hours") << "8h" << 28800.0;
    QTest::newRow("days") << "2d" << 172800.0;
    QTest::newRow("zero") << "0" << 0.0;
    QTest::newRow("negative") << "-1h" << -1.0;
    QTest::newRow("unit only") << "h" << -1.0;
    QTest::newRow("unknown unit") << "8w" << -1.0;
    QTest::newRow("not finite") << "infh" << -1.0;
}

void TestArgParser::durations() {
    QFETCH(QString, text);
    QFETCH(double, seconds);
    cli::ArgParser parser("record", {{"duration", true, "S", "how long"}});
    const std::vector<std::string> args{"--duration", text.toStdString()};
    parser.parse(args);
    if (seconds >= 0.0) {
        QCOMPARE(parser.durationSecondsOr("duration", -5.0), seconds);
        return;
    }
    try {
        (void)parser.durationSecondsOr("duration", 0.0);
        QFAIL("accepted");
    } catch (const io::InputError& e) {
        QCOMPARE(std::string(e.what()),
                 "--duration: expected a duration such as 30, 90s, 15m, 8h or 2d, got '" +
                     text.toStdString() + "'");
    }
}

QTEST_APPLESS_MAIN(TestArgParser)
#include "tst_arg_parser.moc"
