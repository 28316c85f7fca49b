// Timing quality of timestamps (logs::analyseTiming, repairTiming): the rate, jitter,
// duplicates, out-of-order samples, gaps and bursts counted exactly on constructed series, and
// what the app does about each said in an action line (issue 13: "never silently").
#include "logs/TimingQuality.h"

#include <QtTest>

#include <cmath>

using namespace imutester;

namespace {

std::vector<double> regular(std::size_t n, double period) {
    std::vector<double> t(n);
    for (std::size_t k = 0; k < n; ++k) {
        t[k] = static_cast<double>(k) * period;
    }
    return t;
}

bool anyActionHas(const logs::TimingQuality& q, const char* text) {
    for (const std::string& a : q.actions) {
        if (a.find(text) != std::string::npos) {
            return true;
        }
    }
    return false;
}

} // namespace

class TestLogTiming : public QObject {
    Q_OBJECT
private slots:
    void regularSeriesIsEquidistant();
    void problemsCounted();
    void jitterMeasured();
    void repairSortsAndDropsDuplicates();
    void logDropoutsCountAsGaps();
    void dropoutInATimestampGapIsOneGap();
};

void TestLogTiming::regularSeriesIsEquidistant() {
    const logs::TimingQuality q = logs::analyseTiming(regular(1001, 0.005));
    QCOMPARE(q.samples, std::size_t{1001});
    QVERIFY(std::fabs(q.rateHz - 200.0) < 1e-9);
    QVERIFY(std::fabs(q.meanIntervalS - 0.005) < 1e-15);
    QVERIFY(q.jitterRmsS < 1e-15);
    QCOMPARE(q.outOfOrder + q.duplicates + q.gaps + q.bursts, std::size_t{0});
    QVERIFY(q.equidistant());
    QVERIFY(q.actions.empty());
    QCOMPARE(q.histogram[10], std::size_t{1000}); // every interval 1.0 nominal
}

void TestLogTiming::problemsCounted() {
    std::vector<double> t = regular(100, 0.01);
    std::swap(t[10], t[11]);                 // one sample out of order
    t[20] = t[19];                           // one duplicate (the original t[20] is lost)
    t.erase(t.begin() + 50, t.begin() + 53); // a gap of 3 missing samples: 0.04 s
    t.insert(t.begin() + 80, t[79] + 0.002); // a burst: 0.002 s then 0.008 s
    const logs::TimingQuality q = logs::analyseTiming(t);
    QCOMPARE(q.outOfOrder, std::size_t{1});
    QCOMPARE(q.duplicates, std::size_t{1});
    QCOMPARE(q.gaps,
             std::size_t{2}); // the erased stretch, and the hole the duplicate left (0.02 s)
    QCOMPARE(q.bursts, std::size_t{1});
    QVERIFY(std::fabs(q.longestGapS - 0.04) < 1e-12);
    QVERIFY(std::fabs(q.missingSamples - 4.0) < 1e-12); // 3 + 1
    QVERIFY(std::fabs(q.rateHz - 100.0) < 1e-6);
    QVERIFY(!q.equidistant());
    QVERIFY(anyActionHas(q, "1 sample out of order: the samples are sorted by timestamp"));
    QVERIFY(anyActionHas(q, "1 duplicated timestamp: the later sample of each is dropped"));
    QVERIFY(anyActionHas(q, "2 gaps (longest 0.04 s, about 4 samples missing): marked"));
    QVERIFY(anyActionHas(q, "bursts"));
    QCOMPARE(q.gapList.size(), std::size_t{2});
}

void TestLogTiming::jitterMeasured() {
    // Intervals alternating 0.0099 and 0.0101 s: median one of them, RMS deviation 1e-4 or 0.
    std::vector<double> t(201);
    for (std::size_t k = 1; k < t.size(); ++k) {
        t[k] = t[k - 1] + (k % 2 == 0 ? 0.0101 : 0.0099);
    }
    const logs::TimingQuality q = logs::analyseTiming(t);
    QVERIFY(std::fabs(q.medianIntervalS - 0.0101) < 1e-12); // 100 of each: the upper median
    // Half the intervals are 2e-4 off the median: RMS = 2e-4 / sqrt(2).
    QVERIFY(std::fabs(q.jitterRmsS - 2e-4 / std::sqrt(2.0)) < 1e-12);
    QVERIFY(std::fabs(q.jitterMaxS - 2e-4) < 1e-12);
    // The median is one of the two intervals, 1 % above the mean: the analysis's tau0 is 1 % off
    // what the timestamps say, and white noise integrated over them 1 % lower.
    QVERIFY2(std::fabs(q.jitterAllanChange - 0.01) < 0.002,
             qPrintable(QString::number(q.jitterAllanChange)));

    // Issue 23: 1.4 % RMS about a median that is the mean moves the first Allan points by far
    // under 1 %: no warning.
    std::vector<double> even(201);
    const double cycle[] = {0.0098, 0.0100, 0.0102, 0.0100};
    for (std::size_t k = 1; k < even.size(); ++k) {
        even[k] = even[k - 1] + cycle[k % 4];
    }
    const logs::TimingQuality e = logs::analyseTiming(even);
    QVERIFY(std::fabs(e.jitterRmsS - 1.4142e-4) < 1e-7);
    // Expected 1 - sqrt(1 + 2e-4) = 1e-4, and the scatter of 200 reference samples, about
    // 2 j sqrt(2 / 200) = 3e-3 at most.
    QVERIFY2(e.jitterAllanChange < 4e-3, qPrintable(QString::number(e.jitterAllanChange)));
    QVERIFY(e.equidistant());
    QVERIFY(!anyActionHas(e, "jitter"));

    // Intervals alternating 0.007 and 0.013 s (tau0 the upper median, 0.013): the white noise
    // integrated over them has mean(dt^2) / tau0^2 = (0.538^2 + 1) / 2 of the variance at
    // m = 1, its deviation about 1 - sqrt(0.645) = 20 % lower.
    std::vector<double> wide(201);
    for (std::size_t k = 1; k < wide.size(); ++k) {
        wide[k] = wide[k - 1] + (k % 2 == 0 ? 0.013 : 0.007);
    }
    const logs::TimingQuality w = logs::analyseTiming(wide);
    const double expected = 1.0 - std::sqrt((std::pow(0.007 / 0.013, 2) + 1.0) / 2.0);
    QVERIFY2(std::fabs(w.jitterAllanChange - expected) < 0.05,
             qPrintable(QString::number(w.jitterAllanChange)));
    QVERIFY(!w.equidistant());
    QVERIFY(anyActionHas(w, "which changes the first Allan points by"));
}

void TestLogTiming::repairSortsAndDropsDuplicates() {
    logs::LogTable table;
    table.time = {0.0, 0.02, 0.01, 0.02, 0.03};
    table.columns = {{1, 3, 2, 4, 5}};
    table.info = {{"gx", "rad/s", "gx"}};
    table.originNs = 1000;
    const logs::TimingQuality q = logs::repairTiming(table);
    QCOMPARE(q.outOfOrder, std::size_t{1});
    QCOMPARE(q.duplicates, std::size_t{1});
    QCOMPARE(table.time, (std::vector<double>{0.0, 0.01, 0.02, 0.03}));
    QCOMPARE(table.columns[0], (std::vector<double>{1, 2, 3, 5})); // the first of 0.02 kept
}

void TestLogTiming::logDropoutsCountAsGaps() {
    logs::LogTable table;
    table.time = regular(50, 0.01);
    table.columns = {std::vector<double>(50, 1.0)};
    table.gaps = {{0.25, 0.15, "ULog dropout of 150 ms at byte 900"}};
    const logs::TimingQuality q = logs::analyseTable(table);
    QCOMPARE(q.gaps, std::size_t{1});
    QCOMPARE(q.longestGapS, 0.15);
    QVERIFY(anyActionHas(q, "ULog dropout of 150 ms at byte 900 at 0.25 s: marked as a gap"));
}

// Issue 23: a dropout where the timestamps skip too is one gap ("2 gaps", then "1 gap" and the
// dropout before), at a time since the first sample.
void TestLogTiming::dropoutInATimestampGapIsOneGap() {
    logs::LogTable table;
    table.time = regular(50, 0.01);
    for (std::size_t k = 25; k < table.time.size(); ++k) {
        table.time[k] += 0.15;
    }
    table.columns = {std::vector<double>(50, 1.0)};
    table.gaps = {{0.24, 0.15, "ULog dropout of 150 ms at byte 900"}};
    const logs::TimingQuality q = logs::analyseTable(table);
    QCOMPARE(q.gaps, std::size_t{1});
    QVERIFY(anyActionHas(q, "1 gap (longest 0.16 s"));
    QVERIFY(!anyActionHas(q, "2 gaps"));
    QVERIFY(anyActionHas(q, "ULog dropout of 150 ms at byte 900 at 0.24 s: the gap of the "
                            "timestamps there"));
}

QTEST_GUILESS_MAIN(TestLogTiming)
#include "tst_log_timing.moc"
