// The engine's MDEV, TDEV and TOTDEV sweeps (prefix sums of the phase's third difference, the
// reflected ends read through an index map, blocks handed to threads as they come; issue #14)
// against SP 1065's formulas written out plainly here, term by term, in long double:
//  - at every factor of an "all" grid on short random series, up to the largest factor with a
//    term (GridRange::Full), which crosses every kernel boundary of a short run;
//  - at factors across the blocks and vector groups of a 20 000-point series;
//  - on a 1e7-point phase series with a large frequency offset (phase up to 5e6 sample periods
//    while its second differences are about 1), where sums of the phase itself would lose
//    digits.
#include "allan/Deviation.h"
#include "allan/Lanes.h"

#include <QtTest>

#include <cmath>
#include <cstring>
#include <random>

using namespace imutester::allan;

namespace {

// Phase points of a random series: white FM, random-walk FM of the given step (so the phase
// curves), and a frequency offset.
std::vector<double> randomPhase(std::size_t n, double offset, double walk, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    std::vector<double> x(n);
    double y = 0.0, phase = 0.0;
    for (double& v : x) {
        v = phase;
        if (walk > 0.0) {
            y += walk * normal(rng);
        }
        phase += offset + y + normal(rng);
    }
    return x;
}

// SP 1065 eq. (14): Mod sigma^2(tau) = 1 / (2 m^2 tau^2 (N-3m+1)) sum_{j=1}^{N-3m+1}
// [ sum_{i=j}^{j+m-1} (x_{i+2m} - 2 x_{i+m} + x_i) ]^2, each inner sum taken in full.
long double directMvar(const std::vector<double>& x, std::int64_t m, double tau0) {
    const auto n = static_cast<std::int64_t>(x.size());
    const auto at = [&](std::int64_t i) { return static_cast<long double>(x[std::size_t(i)]); };
    long double sum = 0.0L;
    for (std::int64_t j = 0; j + 3 * m <= n; ++j) {
        long double z = 0.0L;
        for (std::int64_t i = j; i < j + m; ++i) {
            z += at(i + 2 * m) - 2 * at(i + m) + at(i);
        }
        sum += z * z;
    }
    const long double tau = static_cast<long double>(m) * tau0;
    return sum / (2.0L * m * m * tau * tau * static_cast<long double>(n - 3 * m + 1));
}

// SP 1065 eq. (25): Tot sigma^2(tau) = 1 / (2 tau^2 (N-2)) sum_{i=2}^{N-1}
// (x*_{i-m} - 2 x*_i + x*_{i+m})^2 over the series extended by odd reflection at both ends,
// x*_{1-j} = 2 x_1 - x_{1+j} and x*_{N+j} = 2 x_N - x_{N-j} (1-based, as SP 1065 writes it).
long double directTotvar(const std::vector<double>& x, std::int64_t m, double tau0) {
    const auto n = static_cast<std::int64_t>(x.size());
    const auto at = [&](std::int64_t i) { return static_cast<long double>(x[std::size_t(i)]); };
    const auto reflected = [&](std::int64_t i) { // 0-based: x*(-j) = 2x(0) - x(j)
        if (i < 0) {
            return 2 * at(0) - at(-i);
        }
        if (i > n - 1) {
            return 2 * at(n - 1) - at(2 * (n - 1) - i);
        }
        return at(i);
    };
    long double sum = 0.0L;
    for (std::int64_t i = 1; i <= n - 2; ++i) {
        const long double d = reflected(i - m) - 2 * at(i) + reflected(i + m);
        sum += d * d;
    }
    const long double tau = static_cast<long double>(m) * tau0;
    return sum / (2.0L * tau * tau * static_cast<long double>(n - 2));
}

// The variance the engine reports through its public result (dev squared).
double expectedDev(Statistic s, const std::vector<double>& x, std::int64_t m, double tau0) {
    switch (s) {
    case Statistic::Mdev:
        return std::sqrt(static_cast<double>(directMvar(x, m, tau0)));
    case Statistic::Tdev: { // SP 1065 eq. (15): TVAR = tau^2 / 3 MVAR
        const long double tau = static_cast<long double>(m) * tau0;
        return std::sqrt(static_cast<double>(tau * tau / 3.0L * directMvar(x, m, tau0)));
    }
    case Statistic::Totdev:
        return std::sqrt(static_cast<double>(directTotvar(x, m, tau0)));
    default:
        return 0.0;
    }
}

DeviationResult engine(const std::vector<double>& phase, Statistic s, const AveragingGrid& grid,
                       double tau0, GridRange range = GridRange::Stable32, unsigned threads = 0) {
    DeviationOptions options;
    options.statistic = s;
    options.confidence = 0.0;
    options.threads = threads;
    return computeDeviation(phase, DataKind::Phase, tau0, grid, options, range);
}

AveragingGrid listGrid(std::initializer_list<std::int64_t> factors) {
    AveragingGrid grid;
    grid.kind = AveragingGrid::Kind::List;
    grid.factors = factors;
    return grid;
}

void compare(const DeviationResult& r, Statistic s, const std::vector<double>& x, double tau0,
             double tolerance) {
    for (const DeviationPoint& p : r.points) {
        const double expected = expectedDev(s, x, p.m, tau0);
        QVERIFY2(std::fabs(p.dev - expected) <= tolerance * expected,
                 qPrintable(QString("%1 m=%2: got %3, SP 1065 gives %4")
                                .arg(statisticName(s).data())
                                .arg(p.m)
                                .arg(p.dev, 0, 'g', 17)
                                .arg(expected, 0, 'g', 17)));
    }
}

} // namespace

class TestSweeps : public QObject {
    Q_OBJECT
private slots:
    void everyFactorOfAnAllGrid_data();
    void everyFactorOfAnAllGrid();
    void acrossBlocks_data();
    void acrossBlocks();
    void longSeriesKeepsDigits();
    void sharedSweepsEqualSingleFactors();
    void wideAndNarrowBuildsAgree_data();
    void wideAndNarrowBuildsAgree();
};

void TestSweeps::everyFactorOfAnAllGrid_data() {
    QTest::addColumn<int>("stat");
    QTest::addColumn<int>("points");
    for (const Statistic s : {Statistic::Mdev, Statistic::Tdev, Statistic::Totdev}) {
        for (const int n : {7, 64, 1201}) {
            QTest::addRow("%s N=%d", statisticName(s).data(), n) << static_cast<int>(s) << n;
        }
    }
}

// Every m from 1 to the last with a term: N/3 for MDEV and TDEV (one term), (N-1)/2 for TOTDEV
// (where a term's reflected tap reaches the other end of the series).
void TestSweeps::everyFactorOfAnAllGrid() {
    QFETCH(int, stat);
    QFETCH(int, points);
    const auto s = static_cast<Statistic>(stat);
    const double tau0 = 0.25;
    const std::vector<double> x = randomPhase(static_cast<std::size_t>(points), 0.3, 0.01, 11);
    AveragingGrid all;
    all.kind = AveragingGrid::Kind::All;
    const DeviationResult r = engine(x, s, all, tau0, GridRange::Full);
    QCOMPARE(static_cast<std::int64_t>(r.points.size()),
             largestValidFactor(s, static_cast<std::size_t>(points)));
    compare(r, s, x, tau0, 1e-13);
}

void TestSweeps::acrossBlocks_data() {
    QTest::addColumn<int>("stat");
    for (const Statistic s : {Statistic::Mdev, Statistic::Tdev, Statistic::Totdev}) {
        QTest::newRow(statisticName(s).data()) << static_cast<int>(s);
    }
}

// 20 000 points: MDEV's blocks are 4096 terms up to m = 64 and 64 m beyond (each starting from
// its own directly summed first term); TOTDEV's reflected ends run 16 terms to a vector group
// and the rest one by one. Factors either side of those lengths.
void TestSweeps::acrossBlocks() {
    QFETCH(int, stat);
    const auto s = static_cast<Statistic>(stat);
    const std::vector<double> x = randomPhase(20000, 2.0, 0.01, 5);
    const AveragingGrid grid = listGrid({1, 2, 3, 15, 16, 17, 33, 64, 65, 100, 129, 4095, 4097});
    const DeviationResult r = engine(x, s, grid, 1.0);
    QCOMPARE(r.points.size(), grid.factors.size());
    compare(r, s, x, 1.0, 1e-13);
    // Every factor (1e8 terms, enough for threads): one thread and two give the same bits.
    AveragingGrid all;
    all.kind = AveragingGrid::Kind::All;
    const DeviationResult one = engine(x, s, all, 1.0, GridRange::Stable32, 1);
    const DeviationResult two = engine(x, s, all, 1.0, GridRange::Stable32, 2);
    QCOMPARE(one.points.size(), two.points.size());
    for (std::size_t i = 0; i < one.points.size(); ++i) {
        QCOMPARE(one.points[i].dev, two.points[i].dev); // bit for bit
    }
}

// 1e7 phase points of white FM drifting at half a sample period per sample: the phase reaches
// 5e6 while MDEV's terms at m = 1 are about 2. MDEV's reference here sums each term's first value
// in full and then updates it exactly as SP 1065's inner sum moves by one (z_{j+1} = z_j + d_{j+m}
// - d_j), in long double (64-bit mantissa) from one end to the other; TOTDEV's is its plain sum.
// The engine agrees to 1e-12 relative at every factor checked, small and large.
void TestSweeps::longSeriesKeepsDigits() {
    const std::vector<double> x = randomPhase(10'000'000, 0.5, 0.0, 3);
    const auto n = static_cast<std::int64_t>(x.size());
    const auto at = [&](std::int64_t i) { return static_cast<long double>(x[std::size_t(i)]); };
    const PhaseSeries series = PhaseSeries::fromPhase(x, 1.0);
    DeviationOptions options;
    options.confidence = 0.0;
    options.statistic = Statistic::Mdev;
    const std::vector<std::int64_t> mdevFactors = {1, 3, 1000, 1 << 20};
    const DeviationResult mdev = computeDeviation(series, mdevFactors, options);
    QCOMPARE(mdev.points.size(), mdevFactors.size());
    for (const DeviationPoint& p : mdev.points) {
        const std::int64_t m = p.m;
        const auto d = [&](std::int64_t i) { return at(i + 2 * m) - 2 * at(i + m) + at(i); };
        long double z = 0.0L;
        for (std::int64_t i = 0; i < m; ++i) {
            z += d(i);
        }
        long double sum = 0.0L;
        const std::int64_t terms = n - 3 * m + 1;
        for (std::int64_t j = 0; j < terms; ++j) {
            sum += z * z;
            if (j + 1 < terms) {
                z += d(j + m) - d(j);
            }
        }
        const double expected = std::sqrt(
            static_cast<double>(sum / (2.0L * m * m * static_cast<long double>(m) * m * terms)));
        QVERIFY2(std::fabs(p.dev - expected) <= 1e-12 * expected,
                 qPrintable(QString("mdev m=%1: got %2, reference %3")
                                .arg(m)
                                .arg(p.dev, 0, 'g', 17)
                                .arg(expected, 0, 'g', 17)));
    }
    options.statistic = Statistic::Totdev;
    const std::vector<std::int64_t> totdevFactors = {1, 1 << 20};
    const DeviationResult totdev = computeDeviation(series, totdevFactors, options);
    QCOMPARE(totdev.points.size(), totdevFactors.size());
    for (const DeviationPoint& p : totdev.points) {
        const double expected = std::sqrt(static_cast<double>(directTotvar(x, p.m, 1.0)));
        QVERIFY2(std::fabs(p.dev - expected) <= 1e-12 * expected,
                 qPrintable(QString("totdev m=%1: got %2, reference %3")
                                .arg(p.m)
                                .arg(p.dev, 0, 'g', 17)
                                .arg(expected, 0, 'g', 17)));
    }
}

// The sweep shares work between factors: tiles of neighbouring factors, octave chains, OADEV's
// four consecutive factors in one pass. Each factor's variance must still be the one it gets
// alone, bit for bit.
void TestSweeps::sharedSweepsEqualSingleFactors() {
    const PhaseSeries series = PhaseSeries::fromPhase(randomPhase(40'000, 0.3, 0.02, 5), 1.0);
    for (const Statistic s : {Statistic::Oadev, Statistic::Ohdev, Statistic::Mdev}) {
        for (const char* grid : {"all", "octave"}) {
            const std::vector<std::int64_t> factors =
                averagingFactors(parseAveragingGrid(grid), s, series.size(), GridRange::Stable32);
            const std::vector<VariancePoint> together = computeVariances(series, s, factors, 2);
            QCOMPARE(together.size(), factors.size());
            // Every factor of an octave grid, every 7th of an "all" grid (and its neighbours).
            const std::size_t step = std::string_view(grid) == "all" ? 7 : 1;
            for (std::size_t i = 0; i < factors.size(); i += step) {
                const std::int64_t one[] = {factors[i]};
                const double alone = computeVariances(series, s, one, 1).front().variance;
                QVERIFY2(std::memcmp(&alone, &together[i].variance, sizeof alone) == 0,
                         qPrintable(QString("%1 %2 m=%3: %4 in the sweep, %5 alone")
                                        .arg(statisticName(s).data(), grid)
                                        .arg(factors[i])
                                        .arg(together[i].variance, 0, 'g', 17)
                                        .arg(alone, 0, 'g', 17)));
            }
        }
    }
}

void TestSweeps::wideAndNarrowBuildsAgree_data() {
    QTest::addColumn<int>("statistic");
    QTest::addColumn<QString>("grid");
    for (const Statistic s : {Statistic::Oadev, Statistic::Mdev, Statistic::Tdev, Statistic::Ohdev,
                              Statistic::Totdev}) {
        for (const char* grid : {"octave", "all"}) {
            QTest::addRow("%s %s", statisticName(s).data(), grid) << static_cast<int>(s) << grid;
        }
    }
}

// The 8-wide (AVX-512) kernels and the 4-wide ones (AVX2 here) give the same bits: deviations,
// and the noise identification's alphas and intervals, on a curved random series long enough for
// every kernel path (tiles, chains, restart segments, vector tails). On a processor without
// AVX-512 both runs take the 4-wide kernels and the test compares them with themselves.
void TestSweeps::wideAndNarrowBuildsAgree() {
    QFETCH(int, statistic);
    QFETCH(QString, grid);
    const bool all = grid == "all";
    const std::vector<double> y = randomPhase(all ? 20'000 : 300'000, 0.25, 0.01, 11);
    DeviationOptions options;
    options.statistic = static_cast<Statistic>(statistic);
    const AveragingGrid g = parseAveragingGrid(grid.toStdString());
    const auto run = [&](bool wide) {
        lanes::avx512Disabled().store(!wide);
        DeviationResult r = computeDeviation(y, DataKind::Rate, 0.01, g, options);
        lanes::avx512Disabled().store(false);
        return r;
    };
    const DeviationResult wide = run(true);
    const DeviationResult narrow = run(false);
    QCOMPARE(wide.points.size(), narrow.points.size());
    QVERIFY(wide.points.size() > (all ? 1000u : 10u));
    for (std::size_t i = 0; i < wide.points.size(); ++i) {
        const DeviationPoint& a = wide.points[i];
        const DeviationPoint& b = narrow.points[i];
        QVERIFY2(std::memcmp(&a.dev, &b.dev, sizeof a.dev) == 0 && a.alpha == b.alpha &&
                     std::memcmp(&a.devLow, &b.devLow, sizeof a.devLow) == 0 &&
                     std::memcmp(&a.devHigh, &b.devHigh, sizeof a.devHigh) == 0,
                 qPrintable(QString("m=%1: %2 (alpha %3) against %4 (alpha %5)")
                                .arg(a.m)
                                .arg(a.dev, 0, 'g', 17)
                                .arg(a.alpha)
                                .arg(b.dev, 0, 'g', 17)
                                .arg(b.alpha)));
        QVERIFY(std::isfinite(a.dev) && a.dev > 0.0);
    }
}

QTEST_APPLESS_MAIN(TestSweeps)
#include "tst_sweeps.moc"
