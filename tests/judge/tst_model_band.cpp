// ModelBand (issue 25): the band drawn around a unit's fitted model is checked against 200
// simulated recordings of that model and length: at every point, about 95 % of their OADEV
// values fall inside it.
#include "judge/ModelBand.h"

#include "allan/Deviation.h"
#include "allan/PhaseSeries.h"
#include "noise/ImuNoiseSimulator.h"

#include <QTest>

using namespace imutester;

class TestModelBand : public QObject {
    Q_OBJECT
private slots:
    void twoHundredSimulationsStayInside() {
        constexpr double kRate = 100.0;
        constexpr std::size_t kSamples = 18000; // three minutes
        noise::NoiseCoefficients truth;
        truth.N = 0.02;
        truth.B = 0.002;
        truth.K = 1e-4;
        const noise::NoiseModelFit fit =
            noise::fitNoiseModel(noise::simulateImuNoise(truth, kRate, kSamples, 7), 1.0 / kRate);
        const judge::ModelBand band = judge::modelBand(fit, 0.95);
        QVERIFY(band.tau.size() >= 8);
        std::vector<std::int64_t> factors;
        for (const noise::FitPoint& p : fit.points) {
            factors.push_back(p.m);
        }
        QCOMPARE(factors.size(), band.tau.size());
        std::vector<int> inside(factors.size(), 0);
        constexpr int kRuns = 200;
        for (int run = 0; run < kRuns; ++run) {
            const std::vector<double> x =
                noise::simulateImuNoise(fit.coefficients, kRate, kSamples, 1000 + run);
            const allan::PhaseSeries series = allan::PhaseSeries::fromRate(x, 1.0 / kRate);
            const std::vector<allan::VariancePoint> v =
                allan::computeVariances(series, allan::Statistic::Oadev, factors, 1);
            for (std::size_t i = 0; i < v.size(); ++i) {
                const double dev = std::sqrt(v[i].variance);
                inside[i] += dev >= band.low[i] && dev <= band.high[i] ? 1 : 0;
            }
        }
        int total = 0;
        for (std::size_t i = 0; i < inside.size(); ++i) {
            QVERIFY(band.low[i] < band.model[i] && band.model[i] < band.high[i]);
            // Binomial(200, 0.95): 2.6 % of runs per point below 181; the bound leaves room
            // for the EDF's approximation at the longest tau (few terms).
            QVERIFY2(inside[i] >= 170, qPrintable(QString("point %1 (tau %2): %3 of 200")
                                                      .arg(i)
                                                      .arg(band.tau[i])
                                                      .arg(inside[i])));
            total += inside[i];
        }
        const double fraction = double(total) / double(kRuns * inside.size());
        QVERIFY2(fraction > 0.92 && fraction < 0.98, qPrintable(QString::number(fraction)));
        qInfo("inside the 95 %% band: %.3f of %d points x 200 runs", fraction, int(inside.size()));
    }
};

QTEST_APPLESS_MAIN(TestModelBand)
#include "tst_model_band.moc"
