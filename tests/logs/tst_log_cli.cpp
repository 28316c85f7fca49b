// imutester-cli on logs (issue 13): topics and timing as JSON, and the acceptance check that the
// Allan points of an IMU topic read from each format equal `adev` on the same samples written
// as a plain CSV; a wrong topic and a log without IMU data fail in one line.
#include "LogWriters.h"
#include "support/CliRun.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QtTest>

#include <cmath>
#include <filesystem>

using namespace imutester::test;
using namespace imutester::test::logwriters;
namespace logwriters = imutester::test::logwriters;

namespace {

constexpr std::size_t kSamples = 4096;
constexpr double kRate = 250.0;

const std::vector<ImuSample>& samples() {
    static const std::vector<ImuSample> s = makeSamples(kSamples, kRate, 11);
    return s;
}

QJsonObject json(const CliRun& r) {
    return QJsonDocument::fromJson(r.out).object();
}

} // namespace

class TestLogCli : public QObject {
    Q_OBJECT
private slots:
    void initTestCase();
    void adevEqualsCsv_data();
    void adevEqualsCsv();
    void topicsJson();
    void topicsText();
    void timingJson();
    void timingReportsDropout();
    void fitReadsLogColumns();
    void repeatsReadLogTimestamps();
    void wrongTopicIsOneLine();

private:
    std::string path(const std::string& name) const {
        return dir_.path().toStdString() + "/" + name;
    }
    QString q(const std::string& name) const { return QString::fromStdString(path(name)); }
    QTemporaryDir dir_;
    QMap<QString, QJsonObject> references_;
};

void TestLogCli::initTestCase() {
    QVERIFY(dir_.isValid());
    writeFile(path("flight.ulg"), ulog(samples()));
    for (const char* c : {"none", "bz2", "lz4"}) {
        writeFile(path(std::string("imu_") + c + ".bag"), logwriters::rosbag(samples(), c));
    }
    for (const char* c : {"", "zstd", "lz4"}) {
        writeFile(path(std::string("imu_") + (*c ? c : "none") + ".mcap"),
                  logwriters::mcap(samples(), c, true));
        writeFile(path(std::string("imu_") + (*c ? c : "none") + "_nosummary.mcap"),
                  logwriters::mcap(samples(), c, false));
    }
    std::filesystem::create_directories(path("bag"));
    sqliteBag(path("bag"), "bag_0", samples());
    writeText(path("euroc.csv"), euroc(samples()));
    // The same samples as a plain CSV: doubles, and the float32 values ULog stores.
    std::string plain = "gx,ax\n";
    std::string plainFloat = "gx,ax\n";
    char line[128];
    for (const ImuSample& s : samples()) {
        std::snprintf(line, sizeof line, "%.17g,%.17g\n", s.g[0], s.a[0]);
        plain += line;
        std::snprintf(line, sizeof line, "%.17g,%.17g\n",
                      static_cast<double>(static_cast<float>(s.g[0])),
                      static_cast<double>(static_cast<float>(s.a[0])));
        plainFloat += line;
    }
    writeText(path("plain.csv"), plain);
    writeText(path("plain_float.csv"), plainFloat);
}

void TestLogCli::adevEqualsCsv_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<QString>("column");
    QTest::addColumn<QString>("reference");
    QTest::newRow("ulog") << "flight.ulg"
                          << "gyro_rad[0]"
                          << "plain_float.csv";
    QTest::newRow("ulog gx") << "flight.ulg"
                             << "gx"
                             << "plain_float.csv";
    for (const char* c : {"none", "bz2", "lz4"}) {
        QTest::addRow("bag %s", c) << QString("imu_%1.bag").arg(c) << "gx"
                                   << "plain.csv";
    }
    for (const char* c : {"none", "zstd", "lz4"}) {
        QTest::addRow("mcap %s", c) << QString("imu_%1.mcap").arg(c) << "angular_velocity.x"
                                    << "plain.csv";
        QTest::addRow("mcap %s no summary", c) << QString("imu_%1_nosummary.mcap").arg(c) << "gx"
                                               << "plain.csv";
    }
    QTest::newRow("db3") << "bag/bag_0.db3"
                         << "gx"
                         << "plain.csv";
    QTest::newRow("rosbag2 directory") << "bag"
                                       << "gx"
                                       << "plain.csv";
    QTest::newRow("euroc csv") << "euroc.csv"
                               << "w_RS_S_x"
                               << "plain.csv";
}

// The acceptance test of issue 13: the same Allan points (tau, dev, interval, edf) as adev on
// the plain CSV at --rate 250, with tau0 from the log's own timestamps.
void TestLogCli::adevEqualsCsv() {
    QFETCH(QString, file);
    QFETCH(QString, column);
    QFETCH(QString, reference);
    if (!references_.contains(reference)) {
        const CliRun ref = runCli({"adev", q(reference.toStdString()), "--column", "gx", "--rate",
                                   "250", "--format", "json"});
        QCOMPARE(ref.status, 0);
        references_[reference] = json(ref);
    }
    const QJsonObject ref = references_[reference];
    const CliRun own =
        runCli({"adev", q(file.toStdString()), "--column", column, "--format", "json"});
    QVERIFY2(own.status == 0, own.err.constData());
    QVERIFY2(own.err.contains("250 Hz from the timestamps"), own.err.constData());
    QCOMPARE(json(own)["samples"].toInt(), static_cast<int>(kSamples));
    QCOMPARE(json(own)["tau0"].toDouble(), 1.0 / kRate);
    QCOMPARE(json(own)["points"].toArray().size(), 10); // octaves 1..512 of 4096 samples
    QCOMPARE(json(own)["points"].toArray(), ref["points"].toArray());
}

void TestLogCli::topicsJson() {
    const CliRun r = runCli({"topics", q("imu_lz4.bag"), "--format", "json"});
    QCOMPARE(r.status, 0);
    const QJsonObject o = json(r);
    QCOMPARE(o["format"].toString(), QString("rosbag"));
    QCOMPARE(o["proposed_imu_topic"].toString(), QString("/imu/data"));
    const QJsonArray topics = o["topics"].toArray();
    QCOMPARE(topics.size(), 3);
    const QJsonObject imu = topics[0].toObject();
    QCOMPARE(imu["name"].toString(), QString("/imu/data"));
    QCOMPARE(imu["type"].toString(), QString("sensor_msgs/Imu"));
    QCOMPARE(imu["messages"].toInt(), static_cast<int>(kSamples));
    QVERIFY(std::fabs(imu["rate_hz"].toDouble() - kRate) < 1e-6);
    QVERIFY(std::fabs(imu["span_s"].toDouble() - (kSamples - 1) / kRate) < 1e-9);
    QCOMPARE(imu["axes"].toArray().size(), 6);
    QCOMPARE(topics[2].toObject()["imu"].toBool(), false);
    const CliRun u = runCli({"topics", q("flight.ulg"), "--format", "json"});
    QCOMPARE(json(u)["proposed_imu_topic"].toString(), QString("sensor_combined"));
    QCOMPARE(json(u)["topics"].toArray().size(), 5);
}

void TestLogCli::topicsText() {
    const CliRun r = runCli({"topics", q("imu_zstd.mcap")});
    QCOMPARE(r.status, 0);
    QVERIFY(r.out.contains("mcap, 3 topics"));
    QVERIFY(r.out.contains("IMU topic: /imu\n"));
    QVERIFY(r.out.contains("4096 msgs"));
}

void TestLogCli::timingJson() {
    std::filesystem::create_directories(path("shuffled"));
    SqliteOptions o;
    o.shuffleTwo = true;
    sqliteBag(path("shuffled"), "bag_0", samples(), o);
    const CliRun r = runCli({"timing", q("shuffled/bag_0.db3"), "--format", "json"});
    QVERIFY2(r.status == 0, r.err.constData());
    const QJsonObject j = json(r);
    QCOMPARE(j["samples"].toInt(), static_cast<int>(kSamples));
    QCOMPARE(j["out_of_order"].toInt(), 1);
    QCOMPARE(j["duplicates"].toInt(), 0);
    QCOMPARE(j["gaps"].toInt(), 0);
    QCOMPARE(j["equidistant"].toBool(), false);
    QVERIFY(std::fabs(j["rate_hz"].toDouble() - kRate) < 1e-6);
    QCOMPARE(j["actions"].toArray()[0].toString(),
             QString("1 sample out of order: the samples are sorted by timestamp"));
    // adev says what it did, then analyses the sorted samples.
    const CliRun adev = runCli({"adev", q("shuffled/bag_0.db3"), "--column", "gx"});
    QCOMPARE(adev.status, 0);
    QVERIFY(adev.err.contains("warning: timing: 1 sample out of order: the samples are sorted"));
}

void TestLogCli::timingReportsDropout() {
    ULogOptions o;
    o.dropout = true;
    writeFile(path("dropout.ulg"), ulog(samples(), o));
    const CliRun r = runCli({"timing", q("dropout.ulg"), "--format", "json"});
    QCOMPARE(r.status, 0);
    const QJsonObject j = json(r);
    QCOMPARE(j["gaps"].toInt(), 1);
    QCOMPARE(j["longest_gap_s"].toDouble(), 0.15);
    QCOMPARE(j["topic"].toString(), QString("sensor_combined"));
    QCOMPARE(j["interval_histogram"].toObject()["counts"].toArray()[10].toInt(),
             static_cast<int>(kSamples - 1));
}

void TestLogCli::fitReadsLogColumns() {
    const CliRun r = runCli({"fit", q("imu_none.mcap"), "--column", "gx", "--format", "json"});
    QVERIFY2(r.status == 0, r.err.constData());
    const QJsonObject j = json(r);
    QCOMPARE(j["column"].toString(), QString("gx"));
    QCOMPARE(j["rate_hz"].toDouble(), kRate);
    QCOMPARE(j["rate_source"].toString(), QString("header"));
    QCOMPARE(j["units"].toString(), QString("rad/s")); // the format's unit, not deg/s
    QCOMPARE(j["units_source"].toString(), QString("file"));
    QCOMPARE(j["sensor"].toString(), QString("gyro"));
}

// repeats and dedup read through SensorTable: the log's timestamps become t_us.
void TestLogCli::repeatsReadLogTimestamps() {
    const CliRun r =
        runCli({"repeats", q("imu_lz4.bag"), "--columns", "gx,gy,gz", "--format", "json"});
    QVERIFY2(r.status == 0, r.err.constData());
    const QJsonObject j = json(r);
    QCOMPARE(j["polling_rate_source"].toString(), QString("timestamps"));
    QVERIFY(std::fabs(j["polling_rate_hz"].toDouble() - kRate) < 1e-6);
}

void TestLogCli::wrongTopicIsOneLine() {
    const CliRun r = runCli({"adev", q("flight.ulg"), "--topic", "sensor_accel"});
    QCOMPARE(r.status, 2);
    QCOMPARE(r.err.count('\n'), 1);
    QVERIFY2(r.err.contains("no topic 'sensor_accel' in the log; it has: sensor_combined "
                            "(sensor_combined, 4096 messages)"),
             r.err.constData());
    const CliRun c =
        runCli({"adev", q("imu_none.bag"), "--topic", "/imu/data", "--column", "gyro_rad[0]"});
    QCOMPARE(c.status, 2);
    QVERIFY2(c.err.contains("topic /imu/data has no field or axis 'gyro_rad[0]'"),
             c.err.constData());
}

QTEST_GUILESS_MAIN(TestLogCli)
#include "tst_log_cli.moc"
