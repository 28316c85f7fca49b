// Invariants of the engine on synthetic noise, and the fast kernels against a plain
// transcription of the SP 1065 formulas.
#include "allan/Deviation.h"

#include <QtTest>

#include <cmath>
#include <cstring>
#include <random>

using namespace imutester::allan;

namespace {

std::vector<double> whiteNoise(std::size_t n, double sigma, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal(0.0, sigma);
    std::vector<double> v(n);
    for (double& x : v) {
        x = normal(rng);
    }
    return v;
}

// SP 1065 equations written out directly on phase x (true phase units), long double sums.
double referenceDeviation(const std::vector<double>& x, Statistic s, std::int64_t mm, double tau0) {
    const auto n = static_cast<std::int64_t>(x.size());
    const long double tau = static_cast<long double>(mm) * tau0;
    long double sum = 0.0L;
    std::int64_t terms = 0;
    const auto at = [&](std::int64_t i) {
        return static_cast<long double>(x[static_cast<std::size_t>(i)]);
    };
    switch (s) {
    case Statistic::Adev:
        for (std::int64_t j = 0; (j + 2) * mm < n; ++j, ++terms) {
            const long double d = at((j + 2) * mm) - 2 * at((j + 1) * mm) + at(j * mm);
            sum += d * d;
        }
        return std::sqrt(static_cast<double>(sum / (2 * tau * tau * terms)));
    case Statistic::Oadev:
        for (std::int64_t i = 0; i + 2 * mm < n; ++i, ++terms) {
            const long double d = at(i + 2 * mm) - 2 * at(i + mm) + at(i);
            sum += d * d;
        }
        return std::sqrt(static_cast<double>(sum / (2 * tau * tau * terms)));
    case Statistic::Mdev:
    case Statistic::Tdev: {
        for (std::int64_t j = 0; j + 3 * mm <= n; ++j, ++terms) {
            long double z = 0;
            for (std::int64_t i = j; i < j + mm; ++i) {
                z += at(i + 2 * mm) - 2 * at(i + mm) + at(i);
            }
            sum += z * z;
        }
        const double mdev = std::sqrt(static_cast<double>(sum / (2 * mm * mm * tau * tau * terms)));
        return s == Statistic::Mdev ? mdev : static_cast<double>(tau) * mdev / std::sqrt(3.0);
    }
    case Statistic::Hdev:
        for (std::int64_t j = 0; (j + 3) * mm < n; ++j, ++terms) {
            const long double d =
                at((j + 3) * mm) - 3 * at((j + 2) * mm) + 3 * at((j + 1) * mm) - at(j * mm);
            sum += d * d;
        }
        return std::sqrt(static_cast<double>(sum / (6 * tau * tau * terms)));
    case Statistic::Ohdev:
        for (std::int64_t i = 0; i + 3 * mm < n; ++i, ++terms) {
            const long double d = at(i + 3 * mm) - 3 * at(i + 2 * mm) + 3 * at(i + mm) - at(i);
            sum += d * d;
        }
        return std::sqrt(static_cast<double>(sum / (6 * tau * tau * terms)));
    case Statistic::Totdev: {
        const auto ext = [&](std::int64_t i) {
            if (i < 0) {
                return 2 * at(0) - at(-i);
            }
            if (i >= n) {
                return 2 * at(n - 1) - at(2 * (n - 1) - i);
            }
            return at(i);
        };
        for (std::int64_t i = 1; i <= n - 2; ++i, ++terms) {
            const long double d = ext(i - mm) - 2 * at(i) + ext(i + mm);
            sum += d * d;
        }
        return std::sqrt(static_cast<double>(sum / (2 * tau * tau * terms)));
    }
    }
    return 0.0;
}

std::vector<double> integrate(const std::vector<double>& rate, double tau0) {
    std::vector<double> x(rate.size() + 1, 0.0);
    for (std::size_t i = 0; i < rate.size(); ++i) {
        x[i + 1] = x[i] + rate[i] * tau0;
    }
    return x;
}

DeviationResult run(const std::vector<double>& samples, DataKind kind, double tau0, Statistic s,
                    const char* grid = "octave", double confidence = 0.683, unsigned threads = 0) {
    DeviationOptions options;
    options.statistic = s;
    options.confidence = confidence;
    options.threads = threads;
    return computeDeviation(samples, kind, tau0, parseAveragingGrid(grid), options);
}

double slope(const DeviationResult& r, std::int64_t mMax) {
    // Least-squares slope of log dev against log tau.
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int k = 0;
    for (const DeviationPoint& p : r.points) {
        if (p.m > mMax) {
            break;
        }
        const double lx = std::log(p.tau), ly = std::log(p.dev);
        sx += lx;
        sy += ly;
        sxx += lx * lx;
        sxy += lx * ly;
        ++k;
    }
    return (k * sxy - sx * sy) / (k * sxx - sx * sx);
}

} // namespace

class TestDeviation : public QObject {
    Q_OBJECT
private slots:
    void kernelsMatchReference_data();
    void kernelsMatchReference();
    void whiteRateNoiseSlope();
    void randomWalkRateSlope();
    void phaseAndRateAgree();
    void offsetChangesNothing();
    void largeOffsetKeepsAccuracy();
    void integerCountsIntegrateExactly();
    void threadsDoNotChangeResults();
    void tdevIsScaledMdev();
    void tooFewSamplesIsAnError();
    void inPlaceIntegrationIsTheSame();
};

void TestDeviation::kernelsMatchReference_data() {
    QTest::addColumn<int>("stat");
    for (const Statistic s : kAllStatistics) {
        QTest::newRow(statisticName(s).data()) << static_cast<int>(s);
    }
}

// Several factors cross the engine's internal boundaries: the tiled/untiled split (3m = 24576),
// MDEV's restart segments (64 m) and TOTDEV's reflected ends.
void TestDeviation::kernelsMatchReference() {
    QFETCH(int, stat);
    const auto s = static_cast<Statistic>(stat);
    const double tau0 = 0.01;
    const std::vector<double> rate = whiteNoise(60000, 3.0, 7);
    const std::vector<double> x = integrate(rate, tau0);
    const std::int64_t valid = largestValidFactor(s, x.size());
    AveragingGrid grid;
    grid.kind = AveragingGrid::Kind::List;
    for (const std::int64_t m : {1, 2, 3, 7, 64, 100, 1000, 8191, 8192, 9000, 19999}) {
        if (m <= valid) {
            grid.factors.push_back(m);
        }
    }
    DeviationOptions options;
    options.statistic = s;
    options.confidence = 0.0;
    const DeviationResult r = computeDeviation(rate, DataKind::Rate, tau0, grid, options);
    QCOMPARE(r.points.size(), grid.factors.size());
    for (const DeviationPoint& p : r.points) {
        const double expected = referenceDeviation(x, s, p.m, tau0);
        QVERIFY2(std::fabs(p.dev - expected) <= 1e-9 * expected,
                 qPrintable(QString("m=%1 got %2 expected %3")
                                .arg(p.m)
                                .arg(p.dev, 0, 'g', 15)
                                .arg(expected, 0, 'g', 15)));
    }
}

// White rate noise of variance sigma^2 per sample: AVAR(m) = sigma^2 / m, slope -1/2. The true
// value lies inside each point's 99.9 % interval, and the fitted slope is -1/2 within 0.03.
void TestDeviation::whiteRateNoiseSlope() {
    const double sigma = 0.5;
    const std::vector<double> y = whiteNoise(200000, sigma, 11);
    for (const Statistic s : {Statistic::Adev, Statistic::Oadev, Statistic::Hdev, Statistic::Ohdev,
                              Statistic::Totdev}) {
        const DeviationResult r = run(y, DataKind::Rate, 1.0, s, "octave", 0.999);
        for (const DeviationPoint& p : r.points) {
            const double truth = sigma / std::sqrt(static_cast<double>(p.m));
            QVERIFY2(p.devLow <= truth && truth <= p.devHigh,
                     qPrintable(QString("%1 m=%2").arg(statisticName(s).data()).arg(p.m)));
            QCOMPARE(p.alpha, 0);
        }
        QVERIFY(std::fabs(slope(r, 1024) + 0.5) < 0.03);
    }
}

// Random-walk rate y_k = y_{k-1} + w_k: AVAR(m) = sigma_w^2 (2 m^2 + 1) / (6 m) exactly
// (the sum of the squared weights of w in the difference of two adjacent m-averages).
void TestDeviation::randomWalkRateSlope() {
    const double sigmaW = 0.01;
    std::vector<double> y = whiteNoise(200000, sigmaW, 5);
    for (std::size_t i = 1; i < y.size(); ++i) {
        y[i] += y[i - 1];
    }
    const DeviationResult r = run(y, DataKind::Rate, 1.0, Statistic::Oadev, "octave", 0.999);
    for (const DeviationPoint& p : r.points) {
        const double m = static_cast<double>(p.m);
        const double truth = sigmaW * std::sqrt((2 * m * m + 1) / (6 * m));
        QVERIFY2(p.devLow <= truth && truth <= p.devHigh, qPrintable(QString("m=%1").arg(p.m)));
        if (p.m >= 4 && p.m <= 1024) {
            QCOMPARE(p.alpha, -2);
        }
    }
    QVERIFY(std::fabs(slope(r, 4096) - 0.5) < 0.05);
}

void TestDeviation::phaseAndRateAgree() {
    const double tau0 = 0.004;
    const std::vector<double> y = whiteNoise(20000, 2.0, 3);
    const std::vector<double> x = integrate(y, tau0);
    for (const Statistic s : kAllStatistics) {
        const DeviationResult fromRate = run(y, DataKind::Rate, tau0, s, "octave", 0.0);
        const DeviationResult fromPhase = run(x, DataKind::Phase, tau0, s, "octave", 0.0);
        QCOMPARE(fromRate.points.size(), fromPhase.points.size());
        for (std::size_t i = 0; i < fromRate.points.size(); ++i) {
            QCOMPARE(fromRate.points[i].tau, fromPhase.points[i].tau);
            QCOMPARE(fromRate.points[i].n, fromPhase.points[i].n);
            QVERIFY(std::fabs(fromRate.points[i].dev - fromPhase.points[i].dev) <=
                    1e-9 * fromPhase.points[i].dev);
        }
    }
}

void TestDeviation::offsetChangesNothing() {
    std::vector<double> y = whiteNoise(50000, 1.0, 9);
    const DeviationResult plain = run(y, DataKind::Rate, 1.0, Statistic::Oadev);
    for (double& v : y) {
        v += 1e6;
    }
    const DeviationResult shifted = run(y, DataKind::Rate, 1.0, Statistic::Oadev);
    for (std::size_t i = 0; i < plain.points.size(); ++i) {
        QVERIFY(std::fabs(plain.points[i].dev - shifted.points[i].dev) <=
                1e-8 * plain.points[i].dev);
        QCOMPARE(plain.points[i].alpha, shifted.points[i].alpha);
    }
}

// A magnetometer at 0.45 G with 1 mG noise: the offset costs no digits (the benchmark repeats
// this at 1e8 samples).
void TestDeviation::largeOffsetKeepsAccuracy() {
    std::vector<double> noise = whiteNoise(4000000, 1e-3, 21);
    const DeviationResult plain =
        run(noise, DataKind::Rate, 1.0 / 75.0, Statistic::Oadev, "octave", 0.0);
    for (double& v : noise) {
        v += 0.45;
    }
    const DeviationResult offset =
        run(noise, DataKind::Rate, 1.0 / 75.0, Statistic::Oadev, "octave", 0.0);
    for (std::size_t i = 0; i < plain.points.size(); ++i) {
        QVERIFY2(std::fabs(plain.points[i].dev - offset.points[i].dev) <=
                     1e-9 * plain.points[i].dev,
                 qPrintable(QString("m=%1").arg(plain.points[i].m)));
    }
}

void TestDeviation::integerCountsIntegrateExactly() {
    std::mt19937_64 rng(17);
    std::uniform_int_distribution<int> counts(-40, 40);
    std::vector<double> y(100001);
    long long total = 0;
    for (double& v : y) {
        v = 512 + counts(rng);
        total += static_cast<long long>(v);
    }
    const PhaseSeries series = PhaseSeries::fromRate(y, 1.0);
    QCOMPARE(series.rateOffset(), std::round(series.rateOffset()));
    const auto offset = static_cast<long long>(series.rateOffset());
    long long acc = 0;
    for (std::size_t i = 0; i < y.size(); ++i) {
        acc += static_cast<long long>(y[i]) - offset;
        QCOMPARE(series.x()[i + 1], static_cast<double>(acc));
    }
    QCOMPARE(series.x().back(),
             static_cast<double>(total - offset * static_cast<long long>(y.size())));
}

void TestDeviation::threadsDoNotChangeResults() {
    const std::vector<double> y = whiteNoise(3000000, 1.0, 2);
    for (const Statistic s :
         {Statistic::Oadev, Statistic::Mdev, Statistic::Ohdev, Statistic::Totdev}) {
        const DeviationResult one = run(y, DataKind::Rate, 1.0, s, "octave", 0.0, 1);
        const DeviationResult two = run(y, DataKind::Rate, 1.0, s, "octave", 0.0, 2);
        const DeviationResult five = run(y, DataKind::Rate, 1.0, s, "octave", 0.0, 5);
        for (std::size_t i = 0; i < one.points.size(); ++i) {
            QCOMPARE(one.points[i].dev, two.points[i].dev); // bit for bit
            QCOMPARE(one.points[i].dev, five.points[i].dev);
        }
    }
}

void TestDeviation::tdevIsScaledMdev() {
    const std::vector<double> y = whiteNoise(10000, 1.0, 4);
    const DeviationResult mdev = run(y, DataKind::Rate, 0.5, Statistic::Mdev);
    const DeviationResult tdev = run(y, DataKind::Rate, 0.5, Statistic::Tdev);
    for (std::size_t i = 0; i < mdev.points.size(); ++i) {
        const double expected = mdev.points[i].tau / std::sqrt(3.0) * mdev.points[i].dev;
        QVERIFY(std::fabs(tdev.points[i].dev - expected) <= 1e-12 * expected);
    }
}

void TestDeviation::tooFewSamplesIsAnError() {
    const std::vector<double> two = {1.0, 2.0};
    QVERIFY_THROWS_EXCEPTION(std::exception,
                             (void)run(two, DataKind::Phase, 1.0, Statistic::Oadev));
    QVERIFY_THROWS_EXCEPTION(std::exception, (void)run(two, DataKind::Rate, 0.0, Statistic::Oadev));
}

// PhaseSeries::fromRateInPlace integrates in the samples' own buffer (the window's analysis of
// a store column): the phase, the offset and the result must be those of fromRate, bit for
// bit, for lengths around the four quarters' boundaries and long enough for two threads, on
// integer counts and on real values.
void TestDeviation::inPlaceIntegrationIsTheSame() {
    for (const std::size_t n :
         {std::size_t{1}, std::size_t{2}, std::size_t{3}, std::size_t{4}, std::size_t{5},
          std::size_t{7}, std::size_t{4099}, (std::size_t{1} << 20) + 3}) {
        for (const bool counts : {true, false}) {
            std::vector<double> y = whiteNoise(n, 3.0, 11 + n);
            for (double& v : y) {
                v = counts ? std::round(812.0 + 20.0 * v) : 0.4 + v;
            }
            for (const unsigned threads : {1u, 2u}) {
                const PhaseSeries copied = PhaseSeries::fromRate(y, 0.01, threads);
                LargeVector samples;
                samples.reserve(n + 1);
                samples.assign(y.begin(), y.end());
                const PhaseSeries inPlace =
                    PhaseSeries::fromRateInPlace(std::move(samples), 0.01, threads);
                QCOMPARE(inPlace.size(), n + 1);
                QCOMPARE(inPlace.inputSamples(), n);
                const double offsets[2] = {inPlace.rateOffset(), copied.rateOffset()};
                QVERIFY(std::memcmp(&offsets[0], &offsets[1], sizeof(double)) == 0);
                QVERIFY2(std::memcmp(inPlace.x().data(), copied.x().data(),
                                     (n + 1) * sizeof(double)) == 0,
                         qPrintable(QString("n=%1 %2, %3 threads")
                                        .arg(n)
                                        .arg(counts ? "counts" : "real")
                                        .arg(threads)));
            }
        }
    }
}

QTEST_APPLESS_MAIN(TestDeviation)
#include "tst_deviation.moc"
