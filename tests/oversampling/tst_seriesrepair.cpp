// Unit tests of oversampling::dedup, the repair of an oversampled series (issue #3).
#include "oversampling/HeldNoiseModel.h"
#include "oversampling/HeldNoiseSimulator.h"
#include "oversampling/SeriesRepair.h"

#include "allan/Deviation.h"

#include <QTest>

#include <cmath>
#include <stdexcept>
#include <vector>

using namespace imutester;
using namespace imutester::oversampling;

class TestSeriesRepair : public QObject {
    Q_OBJECT

private slots:
    // Runs are taken on the joint events: a sample where only one axis changed is kept for all
    // axes, so the axes stay aligned.
    void jointRunsKeepAxesAligned() {
        const std::vector<double> x = {1, 1, 2, 2, 2, 3, 3};
        const std::vector<double> y = {5, 5, 5, 6, 6, 7, 7};
        const std::span<const double> axes[] = {x, y};
        const DedupResult r = dedup(axes, 0.01);
        QCOMPARE(r.kept, (std::vector<std::size_t>{0, 2, 3, 5}));
        QCOMPARE(r.channels[0], (std::vector<double>{1, 2, 2, 3}));
        QCOMPARE(r.channels[1], (std::vector<double>{5, 5, 6, 7}));
        QCOMPARE(r.meanRunLength, 7.0 / 4.0);
        QCOMPARE(r.samplePeriod, 0.01 * 7.0 / 4.0);
    }

    void ratios_data() {
        QTest::addColumn<double>("ratio");
        for (double r : {1.0, 2.0, 2.5, 3.0, 5.0}) {
            QTest::addRow("X=%g", r) << r;
        }
    }
    // A 75 Hz poll of a 75 / X Hz sensor: one kept reading per refresh, the new period X / 75 s,
    // and (with 20 LSB of noise on 3 axes) next to no refresh merged by chance.
    void ratios() {
        QFETCH(double, ratio);
        HeldNoiseSettings s;
        s.samples = 20000;
        s.sigma = 20.0;
        s.ratio = ratio;
        s.quantum = 1.0;
        s.axes = 3;
        s.seed = 5;
        const auto data = simulateHeldWhiteNoise(s);
        const std::vector<std::span<const double>> axes(data.begin(), data.end());
        const DedupResult r = dedup(axes, 1.0 / 75.0);
        const auto refreshes = static_cast<std::size_t>(std::ceil(20000.0 / ratio));
        QVERIFY2(r.kept.size() <= refreshes && r.kept.size() + 2 >= refreshes,
                 qPrintable(QString("%1 kept, %2 refreshes").arg(r.kept.size()).arg(refreshes)));
        QVERIFY(std::abs(r.samplePeriod * 75.0 / ratio - 1.0) < 1e-3);
        QVERIFY(r.expectedMergedRefreshes < 1.0);
        // The fresh values, in order: the ratio-1 simulation of the same seed.
        s.ratio = 1.0;
        s.samples = r.kept.size();
        const auto fresh = simulateHeldWhiteNoise(s);
        for (std::size_t a = 0; a < 3; ++a) {
            QCOMPARE(r.channels[a], fresh[a]);
        }
    }

    // Non-integer ratio, unquantised: the repaired series is white again at the new period,
    // while the held one is not (its ADEV(1) is sigma / sqrt(X) there).
    void repairedSeriesIsWhite() {
        HeldNoiseSettings s;
        s.samples = 50000;
        s.sigma = 1.0;
        s.ratio = 2.5;
        s.seed = 11;
        const auto data = simulateHeldWhiteNoise(s);
        const std::span<const double> axes[] = {data[0]};
        const DedupResult r = dedup(axes, 1.0);
        QCOMPARE(r.samplePeriod, 50000.0 / static_cast<double>(r.kept.size()));
        allan::DeviationOptions options;
        options.confidence = 0.0;
        options.threads = 1;
        allan::AveragingGrid grid;
        grid.kind = allan::AveragingGrid::Kind::List;
        grid.factors = {1};
        const auto held =
            allan::computeDeviation(data[0], allan::DataKind::Rate, 1.0, grid, options);
        const auto repaired = allan::computeDeviation(r.channels[0], allan::DataKind::Rate,
                                                      r.samplePeriod, grid, options);
        // Expected 1 / sqrt(2.5) = 0.632 and 1; 20000 terms give about 1 % of spread.
        QVERIFY2(std::abs(held.points[0].dev - HeldNoiseModel(1.0, 2.5).allanDeviation(1)) < 0.03,
                 qPrintable(QString::number(held.points[0].dev)));
        QVERIFY2(std::abs(repaired.points[0].dev - 1.0) < 0.03,
                 qPrintable(QString::number(repaired.points[0].dev)));
        QCOMPARE(repaired.points[0].tau, r.samplePeriod);
    }

    // Low noise: chance repeats of all three axes at once would merge refreshes; the result says
    // how many to expect.
    void reportsMergedRefreshes() {
        HeldNoiseSettings s;
        s.samples = 30000;
        s.sigma = 0.3;
        s.ratio = 3.0;
        s.quantum = 1.0;
        s.offset = 0.25;
        s.axes = 3;
        s.seed = 3;
        const auto data = simulateHeldWhiteNoise(s);
        const std::vector<std::span<const double>> axes(data.begin(), data.end());
        const DedupResult r = dedup(axes, 1.0);
        // 10000 refreshes; about 30 % repeat on all axes by chance (0.667^3).
        const double merged = 10000.0 - static_cast<double>(r.kept.size());
        QVERIFY2(std::abs(r.expectedMergedRefreshes - merged) < 0.1 * merged,
                 qPrintable(
                     QString("expected %1, merged %2").arg(r.expectedMergedRefreshes).arg(merged)));
    }

    // Issue 27: the same held series as reportsMergedRefreshes, repaired by the board's flags
    // (one per refresh of the held simulator, every 3 samples): no refresh is merged by chance,
    // where equality of values merges about 30 % of them.
    void flagsKeepEveryRefresh() {
        HeldNoiseSettings s;
        s.samples = 30000;
        s.sigma = 0.3;
        s.ratio = 3.0;
        s.quantum = 1.0;
        s.offset = 0.25;
        s.axes = 3;
        s.seed = 3;
        const auto data = simulateHeldWhiteNoise(s);
        const std::vector<std::span<const double>> axes(data.begin(), data.end());
        std::vector<double> fresh(data[0].size());
        for (std::size_t i = 0; i < fresh.size(); ++i) {
            fresh[i] = i % 3 == 0 ? 1.0 : 0.0;
        }
        const DedupResult byFlags = dedupByFlags(axes, fresh, 0.01);
        QCOMPARE(byFlags.kept.size(), std::size_t{10000});
        QCOMPARE(byFlags.meanRunLength, 3.0);
        QCOMPARE(byFlags.samplePeriod, 0.03);
        QCOMPARE(byFlags.kept[1], std::size_t{3});
        QCOMPARE(byFlags.channels[2][1], data[2][3]);
        QVERIFY(dedup(axes, 0.01).kept.size() < 8000); // values merge chance repeats
        fresh[5] = -1.0;
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument, (void)dedupByFlags(axes, fresh, 0.01));
    }

    void rejectsBadInput() {
        const std::vector<double> x = {1, 2, 3};
        const std::span<const double> axes[] = {x};
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument, (void)dedup(axes, 0.0));
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument, (void)dedup(axes, NAN));
    }
};

QTEST_APPLESS_MAIN(TestSeriesRepair)
#include "tst_seriesrepair.moc"
