// Issue 26 item 0: motion is found (core/analysis/Motion.h) and the analysed rows are chosen
// (AllanSettings::firstRow/endRow, rowsBetween).
#include "analysis/AllanJob.h"
#include "analysis/DataSet.h"
#include "analysis/Motion.h"
#include "analysis/MotionTracker.h"

#include "../logs/LogWriters.h"
#include "allan/Deviation.h"
#include "io/InputError.h"
#include "logstore/LogStore.h"
#include "protocol/ScaleFactors.h"
#include "sim/Board.h"

#include <QTemporaryDir>
#include <QTest>

#include <cmath>
#include <vector>

using namespace imutester;
namespace lw = imutester::test::logwriters;

namespace {

// A simulated board's recording: accelerometer (g) and gyroscope (deg/s), three axes each.
struct Recording {
    double rateHz = 0.0;
    std::vector<double> axes[6];
};

// seconds of the board at pollHz, turned to a new pose over each of `handled` (start, end).
// With poses given, the board turns to poses[i] over handled[i] instead.
Recording simulate(double seconds, std::uint64_t seed,
                   const std::vector<analysis::TimeSegment>& handled, double pollHz = 1000.0,
                   double gyroOdrHz = 800.0, const std::vector<sim::Pose>& poses = {}) {
    sim::BoardConfig config;
    config.seed = seed;
    config.pollHz = pollHz;
    config.gyroOdrHz = gyroOdrHz;
    sim::Board board(config);
    std::string wire;
    std::vector<sim::SentSample> log;
    Recording r;
    r.rateHz = pollHz;
    const auto advance = [&](double s) {
        board.advanceTo(static_cast<std::uint64_t>(std::llround(s * 1e6)), wire, &log);
        wire.clear();
    };
    double pitch = 0.0;
    for (std::size_t i = 0; i < handled.size(); ++i) {
        const analysis::TimeSegment& h = handled[i];
        advance(h.startS - 1.0 / pollHz);
        pitch = pitch > 0.0 ? -20.0 : 35.0;
        board.handle(i < poses.size() ? poses[i] : sim::Pose{10.0, pitch, 30.0}, h.seconds());
    }
    advance(seconds - 0.5 / pollHz);
    const protocol::ScaleFactors scale;
    for (const sim::SentSample& s : log) {
        for (int a = 0; a < 3; ++a) {
            r.axes[a].push_back(s.data.counts[a] * scale.accelGPerLsb);
            r.axes[3 + a].push_back(s.data.counts[3 + a] * scale.gyroDpsPerLsb);
        }
    }
    return r;
}

analysis::MotionSensor sensor(const Recording& r, int first) {
    analysis::MotionSensor s;
    for (int a = first; a < first + 3; ++a) {
        s.axes.emplace_back(r.axes[a]);
    }
    return s;
}

// Every true segment has one found segment whose ends are within tolerance of its own.
void compareSegments(const std::vector<analysis::TimeSegment>& found,
                     const std::vector<analysis::TimeSegment>& truth, double tolerance = 0.5) {
    QCOMPARE(found.size(), truth.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < truth.size(); ++i) {
        worst = std::max({worst, std::fabs(found[i].startS - truth[i].startS),
                          std::fabs(found[i].endS - truth[i].endS)});
    }
    qInfo("largest error of an end: %.3f s", worst);
    for (std::size_t i = 0; i < truth.size(); ++i) {
        QVERIFY2(std::fabs(found[i].startS - truth[i].startS) <= tolerance &&
                     std::fabs(found[i].endS - truth[i].endS) <= tolerance,
                 qPrintable(QString("segment %1: found %2-%3 s, true %4-%5 s")
                                .arg(i)
                                .arg(found[i].startS)
                                .arg(found[i].endS)
                                .arg(truth[i].startS)
                                .arg(truth[i].endS)));
    }
}

} // namespace

class TestMotion : public QObject {
    Q_OBJECT
private slots:
    void handlingIsFound_data();
    void handlingIsFound();
    void stillRecordingHasNoMotion_data();
    void stillRecordingHasNoMotion();
    void oneSensorIsEnough();
    void noSensorNoDetection();
    void movingMostOfTheTime();
    void handledPx4LogHasItsStillSegment();
    void plannedHandlingIsHandle();
    void growingRecordingIsSearchedInBoundedSpans();
    void rowRangeAnalysesTheSlice();
    void badRangesAreOneLineErrors_data();
    void badRangesAreOneLineErrors();
};

void TestMotion::handlingIsFound_data() {
    QTest::addColumn<quint64>("seed");
    QTest::addColumn<double>("pollHz");
    QTest::newRow("seed 1") << quint64{1} << 1000.0;
    QTest::newRow("seed 2") << quint64{2} << 1000.0;
    QTest::newRow("seed 3, 200 Hz") << quint64{3} << 200.0;
}

void TestMotion::handlingIsFound() {
    QFETCH(quint64, seed);
    QFETCH(double, pollHz);
    // A long turn, a quick one (1 s) and a slow short nudge, as a hand does on a bench.
    const std::vector<analysis::TimeSegment> handled{{5.0, 9.0}, {20.0, 21.0}, {31.5, 33.0}};
    const Recording r = simulate(45.0, seed, handled, pollHz);
    const analysis::MotionReport m = analysis::findMotion(sensor(r, 0), sensor(r, 3), r.rateHz);
    QVERIFY(m.examined);
    QCOMPARE(m.sensors, std::string("accelerometer and gyroscope"));
    compareSegments(m.moving, handled);
    QVERIFY(std::fabs(m.longestStill.startS - 33.0) <= 0.5);
    QCOMPARE(m.longestStill.endS, 45.0);
    QVERIFY(m.summary().starts_with("the sensor moves in 3 segments ("));
}

void TestMotion::stillRecordingHasNoMotion_data() {
    QTest::addColumn<quint64>("seed");
    QTest::addColumn<double>("gyroOdrHz");
    for (quint64 seed = 1; seed <= 5; ++seed) {
        QTest::newRow(qPrintable(QString("seed %1").arg(seed))) << seed << 800.0;
    }
    // The gyro held at 100 Hz under a 1 kHz poll: nine repeats in ten.
    QTest::newRow("held 100 Hz gyro") << quint64{6} << 100.0;
}

void TestMotion::stillRecordingHasNoMotion() {
    QFETCH(quint64, seed);
    QFETCH(double, gyroOdrHz);
    const Recording r = simulate(120.0, seed, {}, 1000.0, gyroOdrHz);
    const analysis::MotionReport m = analysis::findMotion(sensor(r, 0), sensor(r, 3), r.rateHz);
    QVERIFY(m.examined);
    QVERIFY2(m.moving.empty(), m.summary().c_str());
    QCOMPARE(m.longestStill.startS, 0.0);
    QCOMPARE(m.longestStill.endS, 120.0);
    QVERIFY(m.summary().empty());
}

void TestMotion::oneSensorIsEnough() {
    const std::vector<analysis::TimeSegment> handled{{4.0, 6.5}, {12.0, 13.0}};
    const Recording r = simulate(20.0, 11, handled);
    const analysis::MotionReport gyro = analysis::findMotion({}, sensor(r, 3), r.rateHz);
    QCOMPARE(gyro.sensors, std::string("gyroscope"));
    compareSegments(gyro.moving, handled);
    // The accelerometer alone sees gravity turn.
    const analysis::MotionReport accel = analysis::findMotion(sensor(r, 0), {}, r.rateHz);
    QCOMPARE(accel.sensors, std::string("accelerometer"));
    compareSegments(accel.moving, handled);
}

// Issue 26: a board that turns the same way for 60 % of the recording (four yaw turns of 40
// degrees over 6 s, 6.7 deg/s about the vertical, which the accelerometer does not see) reads
// that rate more than half the time: the whole recording's median is a moving rate, not the
// still value. The segments are still found, every end within 0.5 s (seeds 1 and 2).
void TestMotion::movingMostOfTheTime() {
    const std::vector<analysis::TimeSegment> handled{
        {2.0, 8.0}, {10.0, 16.0}, {18.0, 24.0}, {26.0, 32.0}};
    const std::vector<sim::Pose> poses{
        {0.0, 0.0, 40.0}, {0.0, 0.0, 80.0}, {0.0, 0.0, 120.0}, {0.0, 0.0, 160.0}};
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
        const Recording r = simulate(40.0, seed, handled, 200.0, 800.0, poses);
        const analysis::MotionReport gyro = analysis::findMotion({}, sensor(r, 3), r.rateHz);
        compareSegments(gyro.moving, handled);
        QVERIFY(std::fabs(gyro.movingSeconds() / gyro.durationS - 0.6) < 0.05);
        const analysis::MotionReport both =
            analysis::findMotion(sensor(r, 0), sensor(r, 3), r.rateHz);
        compareSegments(both.moving, handled);
        QVERIFY(std::fabs(both.longestStill.startS - 32.0) <= 0.5);
        QCOMPARE(both.longestStill.endS, 40.0);
    }
}

// sim::BoardConfig::handling (the in-process board's, issue 26) sends the very lines that
// Board::handle called at the start's poll does (imutester-sim --handle, simulate above).
void TestMotion::plannedHandlingIsHandle() {
    const std::vector<analysis::TimeSegment> handled{{1.0, 2.5}, {4.0, 4.5}};
    const Recording byHand = simulate(6.0, 5, handled, 200.0);
    sim::BoardConfig config;
    config.seed = 5;
    config.pollHz = 200.0;
    config.handling = {{1.0, 1.5, sim::Pose{10.0, 35.0, 30.0}},
                       {4.0, 0.5, sim::Pose{10.0, -20.0, 30.0}}};
    sim::Board board(config);
    std::string wire;
    std::vector<sim::SentSample> log;
    board.advanceTo(static_cast<std::uint64_t>(std::llround((6.0 - 0.5 / 200.0) * 1e6)), wire,
                    &log);
    QCOMPARE(log.size(), byHand.axes[0].size());
    const protocol::ScaleFactors scale;
    std::size_t differ = 0;
    for (std::size_t i = 0; i < log.size(); ++i) {
        for (int a = 0; a < 3; ++a) {
            differ += log[i].data.counts[a] * scale.accelGPerLsb != byHand.axes[a][i];
            differ += log[i].data.counts[3 + a] * scale.gyroDpsPerLsb != byHand.axes[3 + a][i];
        }
    }
    QCOMPARE(differ, std::size_t{0});
}

// Issue 26, live: a recording that grows (300 s at 200 Hz, searched every 3 s as the window's
// LiveMotion does) is searched in spans of at most the tracker's minute plus the rows since
// the last search and two margins, however long it gets, and the merged segments are the true
// turns within 0.5 s: one in the first minute, one that crosses a search's end, a late one.
void TestMotion::growingRecordingIsSearchedInBoundedSpans() {
    const std::vector<analysis::TimeSegment> handled{{20.0, 22.0}, {149.0, 151.5}, {280.0, 281.0}};
    const Recording r = simulate(300.0, 8, handled, 200.0);
    analysis::DataSet data;
    data.sampleRateHz = r.rateHz;
    data.rows = r.axes[0].size();
    const char* names[6] = {"ax", "ay", "az", "gx", "gy", "gz"};
    for (int a = 0; a < 6; ++a) {
        analysis::Channel c;
        c.name = names[a];
        c.sensor = a < 3 ? analysis::Sensor::Accelerometer : analysis::Sensor::Gyroscope;
        c.values = std::make_shared<const std::vector<double>>(r.axes[a]);
        data.channels.push_back(std::move(c));
    }
    analysis::MotionTracker tracker(60.0, 1.0);
    const std::size_t step = 600; // 3 s of rows a search
    std::size_t longest = 0;
    std::size_t searches = 0;
    for (std::size_t rows = step; rows <= data.rows; rows += step) {
        const analysis::RowSpan span = tracker.nextSpan(rows, r.rateHz);
        QCOMPARE(span.end, rows);
        longest = std::max(longest, span.end - span.first);
        analysis::DataSet grown = data;
        grown.rows = rows;
        tracker.merge(analysis::findMotion(grown, span), span, rows, r.rateHz);
        ++searches;
    }
    qInfo("%zu searches, the longest over %zu rows (%.1f s)", searches, longest,
          static_cast<double>(longest) / r.rateHz);
    QVERIFY(longest <= static_cast<std::size_t>((60.0 + 2.0) * r.rateHz) + step);
    const analysis::MotionReport& m = tracker.report();
    QVERIFY(m.examined);
    QCOMPARE(m.durationS, 300.0);
    compareSegments(m.moving, handled);
    QVERIFY(std::fabs(m.longestStill.startS - 151.5) <= 0.5);
    QVERIFY(m.summary().starts_with("the sensor moves in 3 segments ("));
    // A new recording: nothing found, the next search from its first row.
    tracker.clear();
    QVERIFY(!tracker.report().examined && tracker.report().moving.empty());
    QCOMPARE(tracker.nextSpan(step, r.rateHz).first, std::size_t{0});
}

void TestMotion::noSensorNoDetection() {
    analysis::DataSet data;
    data.sampleRateHz = 100.0;
    data.rows = 1000;
    std::vector<double> ramp(1000);
    for (std::size_t i = 0; i < ramp.size(); ++i) {
        ramp[i] = static_cast<double>(i); // would "move" if it were looked at
    }
    data.channels.push_back({"temp", "", analysis::Sensor::Other,
                             std::make_shared<const std::vector<double>>(ramp), nullptr, -1, 1.0});
    const analysis::MotionReport m = analysis::findMotion(data);
    QVERIFY(!m.examined);
    QVERIFY(m.moving.empty());
    QCOMPARE(m.longestStill.endS, 10.0);
    QVERIFY(m.summary().empty());
}

void TestMotion::handledPx4LogHasItsStillSegment() {
    // The foreign-log suites' ULog sample (tests/logs/LogWriters.h), 10 s at 250 Hz, handled from
    // 2 to 6 s: the gyro turns at 0.8 rad/s about x and gravity turns with it.
    std::vector<lw::ImuSample> samples = lw::makeSamples(2500, 250.0, 7);
    for (std::size_t k = 0; k < samples.size(); ++k) {
        const double t = static_cast<double>(k) / 250.0;
        if (t < 2.0) {
            continue;
        }
        const double angle = 0.8 * (std::min(t, 6.0) - 2.0);
        const double ay = samples[k].a[1];
        const double az = samples[k].a[2];
        samples[k].a[1] = std::cos(angle) * ay - std::sin(angle) * az;
        samples[k].a[2] = std::sin(angle) * ay + std::cos(angle) * az;
        if (t < 6.0) {
            samples[k].g[0] += 0.8;
        }
    }
    QTemporaryDir dir;
    const std::string path = (dir.path() + "/handled.ulg").toStdString();
    lw::writeFile(path, lw::ulog(samples));
    store::ImportOptions options;
    options.cacheFolder = dir.path().toStdString() + "/cache";
    const store::ImportedTable imported = logstore::importLog(path, {}, options);
    const analysis::DataSet data =
        analysis::makeDataSet(imported, analysis::defaultMapping(imported));
    const analysis::MotionReport m = analysis::findMotion(data);
    QVERIFY(m.examined);
    compareSegments(m.moving, {{2.0, 6.0}});
    QVERIFY(std::fabs(m.longestStill.startS - 6.0) <= 0.5);
    QVERIFY(std::fabs(m.longestStill.endS - 10.0) <= 0.01);
}

void TestMotion::rowRangeAnalysesTheSlice() {
    const Recording r = simulate(20.0, 4, {});
    auto all = std::make_shared<const std::vector<double>>(r.axes[3]);
    analysis::AllanSettings settings;
    settings.tau0 = 1.0 / r.rateHz;
    settings.oversampling = false;
    settings.firstRow = 3000;
    settings.endRow = 11000;
    analysis::AllanChannelInput input;
    input.name = "gx";
    input.unit = "deg/s";
    input.samples = all;
    input.sensor = analysis::Sensor::Gyroscope;
    const analysis::AllanJobResult job = analysis::runAllanJob(0, settings, {input}, nullptr);
    QCOMPARE(job.channels.size(), std::size_t{1});
    const std::vector<double> slice(all->begin() + 3000, all->begin() + 11000);
    const allan::DeviationResult direct = allan::computeDeviation(
        slice, allan::DataKind::Rate, settings.tau0, allan::parseAveragingGrid("octave"), {},
        allan::GridRange::Stable32);
    const allan::DeviationResult& d = job.channels[0].deviation;
    QCOMPARE(d.samples, std::size_t{8000});
    QCOMPARE(d.points.size(), direct.points.size());
    for (std::size_t i = 0; i < d.points.size(); ++i) {
        QCOMPARE(d.points[i].m, direct.points[i].m);
        QVERIFY(std::fabs(d.points[i].dev - direct.points[i].dev) <= 1e-12 * direct.points[i].dev);
    }
    QVERIFY(job.channels[0].fit.has_value());
    QCOMPARE(job.channels[0].fit->samples, std::size_t{8000});
}

void TestMotion::badRangesAreOneLineErrors_data() {
    QTest::addColumn<double>("from");
    QTest::addColumn<double>("to");
    QTest::addColumn<QString>("message");
    QTest::newRow("from after to") << 5.0 << 3.0 << "--from 5 s must come before --to 3 s";
    QTest::newRow("from equals to") << 4.0 << 4.0 << "--from 4 s must come before --to 4 s";
    QTest::newRow("from past the end")
        << 12.0 << -1.0 << "--from 12 s is outside the recording (0 to 10 s)";
    QTest::newRow("to past the end")
        << 1.0 << 10.5 << "--to 10.5 s is outside the recording (0 to 10 s)";
    QTest::newRow("negative from")
        << -1.0 << 2.0 << "--from -1 s is outside the recording (0 to 10 s)";
    QTest::newRow("too short") << 1.0 << 1.05
                               << "--from 1 --to 1.05: 5 rows, too few to analyse (16 at least)";
}

void TestMotion::badRangesAreOneLineErrors() {
    QFETCH(double, from);
    QFETCH(double, to);
    QFETCH(QString, message);
    try {
        (void)analysis::rowsBetween(from, to, 100.0, 1000);
        QFAIL("no error");
    } catch (const io::InputError& e) {
        QCOMPARE(QString::fromStdString(e.what()), message);
    }
    const analysis::RowSpan span = analysis::rowsBetween(2.0, 7.5, 100.0, 1000);
    QCOMPARE(span.first, std::size_t{200});
    QCOMPARE(span.end, std::size_t{750});
    QCOMPARE(analysis::rowsBetween(2.0, -1.0, 100.0, 1000).end, std::size_t{1000});
}

QTEST_GUILESS_MAIN(TestMotion)
#include "tst_motion.moc"
