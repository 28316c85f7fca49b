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
    QVERIFY(!q.equidistant()); // 1.4 % RMS
    QVERIFY(anyActionHas(q, "jitter"));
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

QTEST_GUILESS_MAIN(TestLogTiming)
#include "tst_log_timing.moc"
