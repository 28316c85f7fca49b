// RunningDeviation (the live Allan view's engine) against allan::computeDeviation.
#include "streaming/RunningDeviation.h"

#include "allan/Deviation.h"
#include "store/SampleStore.h"

#include <QTemporaryDir>
#include <QTest>

#include <cmath>
#include <random>

using namespace imutester;

class TestRunningDeviation : public QObject {
    Q_OBJECT
private slots:
    void equalsTheEngine_data();
    void equalsTheEngine();
    void memoryDoesNotGrowWithTheHistory();
};

void TestRunningDeviation::equalsTheEngine_data() {
    QTest::addColumn<int>("statistic");
    QTest::addColumn<QString>("grid");
    for (const allan::Statistic s : allan::kAllStatistics) {
        const std::string name(allan::statisticName(s));
        QTest::newRow((name + " octave").c_str()) << int(s) << "octave";
        QTest::newRow((name + " log:10").c_str()) << int(s) << "log:10";
    }
}

void TestRunningDeviation::equalsTheEngine() {
    QFETCH(int, statistic);
    QFETCH(QString, grid);
    const auto stat = static_cast<allan::Statistic>(statistic);
    // Integer counts around an offset, as the board sends: white noise plus a slow random walk.
    std::mt19937_64 rng(6);
    std::normal_distribution<double> normal(0.0, 1.0);
    std::vector<double> samples(5000);
    double walk = 0.0;
    for (double& s : samples) {
        walk += 0.05 * normal(rng);
        s = std::round(812.0 + 20.0 * normal(rng) + walk);
    }
    const double tau0 = 0.001;
    // The samples go to a store as the acquisition writes it (int32 counts), published in
    // uneven blocks; the engine takes each published prefix with a refresh, as the live view.
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    store::StoreWriter writer(dir.filePath("s").toStdString(), {{"gx", store::ValueType::Int32}},
                              /*blockRows=*/100000);
    streaming::RunningDeviation running(stat, allan::parseAveragingGrid(grid.toStdString()), tau0,
                                        writer.store(), 0);
    std::size_t at = 0;
    for (const std::size_t chunk : {7u, 300u, 1u, 1200u, 2492u, 1000u}) {
        for (std::size_t i = at; i < at + chunk; ++i) {
            writer.put(0, static_cast<std::int64_t>(samples[i]));
            writer.endRow();
        }
        writer.flush();
        at += chunk;
        running.advanceTo(writer.store()->rows());
        (void)running.result();
    }
    QCOMPARE(at, samples.size());
    const allan::DeviationResult live = running.result();
    allan::DeviationOptions options;
    options.statistic = stat;
    options.confidence = 0.0;
    const allan::DeviationResult full =
        allan::computeDeviation(samples, allan::DataKind::Rate, tau0,
                                allan::parseAveragingGrid(grid.toStdString()), options);
    QCOMPARE(live.samples, samples.size());
    QCOMPARE(live.points.size(), full.points.size());
    for (std::size_t i = 0; i < full.points.size(); ++i) {
        QCOMPARE(live.points[i].m, full.points[i].m);
        QCOMPARE(live.points[i].n, full.points[i].n);
        QVERIFY2(std::abs(live.points[i].dev - full.points[i].dev) <= 1e-9 * full.points[i].dev,
                 qPrintable(QStringLiteral("m=%1 live %2 engine %3")
                                .arg(full.points[i].m)
                                .arg(live.points[i].dev, 0, 'g', 17)
                                .arg(full.points[i].dev, 0, 'g', 17)));
    }
}

// Issue #12: the engine reads its history from the store; what it holds itself (the sums and
// the cursors' blocks) must not grow with the samples. 1e5 and 1e6 samples of the same noise:
// the same octave factors up to 2^14 exist in both, a few more in the longer one.
void TestRunningDeviation::memoryDoesNotGrowWithTheHistory() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    store::StoreWriter writer(dir.filePath("s").toStdString(), {{"ax", store::ValueType::Int32}});
    streaming::RunningDeviation running(allan::Statistic::Mdev, allan::parseAveragingGrid("octave"),
                                        0.001, writer.store(), 0);
    std::size_t atShort = 0;
    for (std::int64_t i = 0; i < 1000000; ++i) {
        writer.put(0, std::int64_t{812 + (i * 7919) % 13});
        writer.endRow();
        if (i + 1 == 100000) {
            writer.flush();
            running.advanceTo(writer.store()->rows());
            QVERIFY(!running.result().points.empty());
            atShort = running.memoryBytes();
        }
    }
    writer.flush();
    running.advanceTo(writer.store()->rows());
    const auto r = running.result();
    QCOMPARE(running.samples(), std::size_t{1000000});
    QVERIFY(!r.points.empty());
    // Four cursors of 8 KiB per factor, and only three more octave factors in the longer series.
    QVERIFY2(running.memoryBytes() < 2 * atShort,
             qPrintable(QStringLiteral("%1 -> %2 bytes").arg(atShort).arg(running.memoryBytes())));
    QVERIFY2(running.memoryBytes() < 1000000, qPrintable(QString::number(running.memoryBytes())));
}

QTEST_APPLESS_MAIN(TestRunningDeviation)
#include "tst_running_deviation.moc"
