// A board's unit name (issue 24): what a name may be, the banner's name= parsed into the board's
// info, the fallback of a board without one and the recording's file name.
#include "protocol/LineProtocol.h"
#include "protocol/UnitName.h"

#include <QtTest>

#include <string>

using namespace imutester;

class TestUnitName : public QObject {
    Q_OBJECT

private slots:
    void problems_data();
    void problems();
    void bannerNameIsTheUnit_data();
    void bannerNameIsTheUnit();
    void fallback_data();
    void fallback();
    void fileName();
};

void TestUnitName::problems_data() {
    QTest::addColumn<QString>("name");
    QTest::addColumn<QString>("problem");
    QTest::newRow("typical") << "GY80-017"
                             << "";
    QTest::newRow("all kinds") << "a.Z_9-b"
                               << "";
    QTest::newRow("sixteen") << "ABCDEFGHIJKLMNOP"
                             << "";
    QTest::newRow("seventeen") << "ABCDEFGHIJKLMNOPQ"
                               << "too long (17 characters, at most 16)";
    QTest::newRow("empty") << ""
                           << "empty name";
    QTest::newRow("blank") << "GY 80"
                           << "character 3 is not one of A-Z a-z 0-9 . _ -";
    QTest::newRow("comma") << "a,b"
                           << "character 2 is not one of A-Z a-z 0-9 . _ -";
    QTest::newRow("star") << "a*"
                          << "character 2 is not one of A-Z a-z 0-9 . _ -";
    QTest::newRow("slash") << "/x"
                           << "character 1 is not one of A-Z a-z 0-9 . _ -";
}

void TestUnitName::problems() {
    QFETCH(QString, name);
    QFETCH(QString, problem);
    QCOMPARE(QString::fromStdString(protocol::unitNameProblem(name.toStdString())), problem);
}

void TestUnitName::bannerNameIsTheUnit_data() {
    QTest::addColumn<QString>("payload");
    QTest::addColumn<QString>("unit");
    QTest::newRow("named") << "1,board=GY-80,poll_hz=1000,name=GY80-017"
                           << "GY80-017";
    QTest::newRow("old banner, no name") << "1,board=GY-80,poll_hz=1000"
                                         << "";
    QTest::newRow("too long: no unit") << "1,name=ABCDEFGHIJKLMNOPQ"
                                       << "";
    QTest::newRow("bad character: no unit") << "1,name=a b"
                                            << "";
}

void TestUnitName::bannerNameIsTheUnit() {
    QFETCH(QString, payload);
    QFETCH(QString, unit);
    const auto info =
        protocol::parseBanner(payload.toStdString(), "IMUTESTER," + payload.toStdString());
    QVERIFY(info.has_value());
    QCOMPARE(QString::fromStdString(info->unit), unit);
    QCOMPARE(info->protocolVersion, 1);
}

void TestUnitName::fallback_data() {
    QTest::addColumn<QString>("port");
    QTest::addColumn<QString>("serial");
    QTest::addColumn<QString>("name");
    QTest::newRow("usb with serial") << "/dev/ttyUSB0"
                                     << "A50285BI"
                                     << "ttyUSB0-A50285BI";
    QTest::newRow("no serial") << "/dev/ttyACM1"
                               << ""
                               << "ttyACM1";
    QTest::newRow("link") << "/tmp/bench/boardA"
                          << ""
                          << "boardA";
    QTest::newRow("odd characters") << "/dev/tty USB"
                                    << "12:34"
                                    << "tty_USB-12_34";
    QTest::newRow("windows") << "COM3"
                             << ""
                             << "COM3";
    QTest::newRow("empty") << ""
                           << ""
                           << "port";
}

void TestUnitName::fallback() {
    QFETCH(QString, port);
    QFETCH(QString, serial);
    QFETCH(QString, name);
    QCOMPARE(QString::fromStdString(
                 protocol::fallbackUnitName(port.toStdString(), serial.toStdString())),
             name);
}

void TestUnitName::fileName() {
    QCOMPARE(protocol::recordingFileName("GY80-017", "20261221-102106"),
             std::string("GY80-017-20261221-102106.csv"));
}

QTEST_APPLESS_MAIN(TestUnitName)
#include "tst_unit_name.moc"
