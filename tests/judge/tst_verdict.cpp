// Verdicts (issue 25): simulated units of known N, B, K held against a spec; pass, fail and
// undecided, and the "how much longer" estimate checked by simulating that length.
#include "judge/Verdict.h"

#include "io/InputError.h"
#include "noise/ImuNoiseSimulator.h"
#include "noise/NoiseModelFit.h"

#include <QTest>

#include <cmath>

using namespace imutester;
using judge::Verdict;

namespace {

constexpr double kRate = 100.0;
// Three minutes at 100 Hz: enough to pin N to about 1 %.
constexpr std::size_t kSamples = 18000;

// A MEMS gyro in deg/s: the spec's N limit is 0.03 (deg/s)/sqrt(Hz) (the L3G4200D's), B and K
// limits generous enough that the three minutes' unresolved bounds stay under them.
const judge::Spec& spec() {
    static const judge::Spec s = judge::parseSpec(R"json({"name": "test gyro", "sensor": "gyro",
        "limits": {"N": {"max": 0.03, "unit": "deg/s/sqrt(Hz)"},
                   "B": {"max": 200, "unit": "deg/h"},
                   "K": {"max": 2000, "unit": "deg/h^(3/2)"}}})json",
                                                  "test.json");
    return s;
}

noise::NoiseModelFit fitUnit(double n, std::size_t samples, std::uint64_t seed) {
    noise::NoiseCoefficients c;
    c.N = n;
    c.B = 0.002; // 7.2 deg/h
    c.K = 1e-4;  // 21.6 deg/h^(3/2)
    return noise::fitNoiseModel(noise::simulateImuNoise(c, kRate, samples, seed), 1.0 / kRate);
}

judge::AxisVerdict judgeUnit(double n, std::size_t samples, std::uint64_t seed,
                             double confidence = 0.6827) {
    return judge::judgeAxis(spec(), "gx", fitUnit(n, samples, seed), noise::RateUnit::DegPerSecond,
                            confidence);
}

const judge::TermVerdict& termN(const judge::AxisVerdict& a) {
    for (const judge::TermVerdict& t : a.terms) {
        if (t.term == judge::SpecTerm::N) {
            return t;
        }
    }
    qFatal("no N verdict");
}

} // namespace

class TestVerdict : public QObject {
    Q_OBJECT

private slots:
    void coverageFactors() {
        QVERIFY(std::abs(judge::coverageFactor(0.6827) - 1.0) < 1e-3);
        QVERIFY(std::abs(judge::coverageFactor(0.95) - 1.95996) < 1e-4);
    }

    void passFailUndecided() {
        // N 20 % under the limit, 30 % over it, and 0.3 % over it (within the 68 % interval of
        // three minutes, about +-0.7 %).
        const judge::AxisVerdict pass = judgeUnit(0.024, kSamples, 11);
        const judge::AxisVerdict fail = judgeUnit(0.039, kSamples, 12);
        const judge::AxisVerdict undecided = judgeUnit(0.0301, kSamples, 13);
        QCOMPARE(pass.verdict, Verdict::Pass);
        QCOMPARE(fail.verdict, Verdict::Fail);
        QCOMPARE(termN(fail).verdict, Verdict::Fail);
        QCOMPARE(termN(undecided).verdict, Verdict::Undecided);
        QCOMPARE(undecided.verdict, Verdict::Undecided);
        // The interval is the estimate +- 1 sigma, in the limit's unit, and holds the limit.
        const judge::TermVerdict& u = termN(undecided);
        QVERIFY(std::abs(u.upper - (u.value + u.sigma)) < 1e-3 * u.sigma);
        QVERIFY(u.lower <= 0.03 && u.upper >= 0.03);
        QVERIFY(u.neededSeconds > 180.0 && std::isfinite(u.neededSeconds));
        // B and K are judged too: unresolved in three minutes, their bounds under 200 deg/h and
        // 2000 deg/h^(3/2).
        QCOMPARE(pass.terms.size(), std::size_t{3});
        for (const judge::TermVerdict& t : pass.terms) {
            QVERIFY2(t.verdict == Verdict::Pass, t.key.c_str());
        }
        // The pass's truth is within three of its sigmas, the fail's lower bound over the limit.
        QVERIFY(std::abs(termN(pass).value - 0.024) < 3.0 * termN(pass).sigma);
        QVERIFY(termN(fail).lower > 0.03);
    }

    void widerIntervalAtNinetyFive() {
        // The same unit at 95 %: the interval is 1.96 times wider.
        const judge::TermVerdict a = termN(judgeUnit(0.0301, kSamples, 13, 0.6827));
        const judge::TermVerdict b = termN(judgeUnit(0.0301, kSamples, 13, 0.95));
        QVERIFY(std::abs((b.upper - b.value) / (a.upper - a.value) - 1.96) < 0.01);
        QVERIFY(b.neededSeconds > 3.5 * a.neededSeconds);
    }

    void howMuchLongerIsChecked() {
        // The undecided unit recorded for the length the verdict asks for (new seed): its
        // interval's half-width has shrunk to the distance the short recording saw, as the
        // 1/sqrt(length) law predicts (within 20 %: sigma itself is estimated).
        const double truth = 0.0301;
        const judge::TermVerdict shortRun = termN(judgeUnit(truth, kSamples, 13));
        QCOMPARE(shortRun.verdict, Verdict::Undecided);
        const double needed = shortRun.neededSeconds;
        QVERIFY2(needed < 3600.0, qPrintable(QString::number(needed)));
        const auto samples = static_cast<std::size_t>(std::ceil(needed * kRate));
        const judge::TermVerdict atNeeded = termN(judgeUnit(truth, samples, 14));
        const double predictedHalfWidth = std::abs(shortRun.value - 0.03);
        QVERIFY2(std::abs(atNeeded.sigma / predictedHalfWidth - 1.0) < 0.2,
                 qPrintable(QString::number(atNeeded.sigma / predictedHalfWidth)));
        // Recorded four times that long, the unit is decided, and decided right: its true N is
        // over the limit. (Its half-width is then half the distance.)
        qInfo("short %g +- %g, needs %g s; at that length sigma %g (distance %g)", shortRun.value,
              shortRun.sigma, needed, atNeeded.sigma, predictedHalfWidth);
        const judge::TermVerdict longRun = termN(judgeUnit(truth, 4 * samples, 15));
        QCOMPARE(longRun.verdict, Verdict::Fail);
    }

    void unresolvedTermPassesOnlyUnderItsBound() {
        // K of a white-noise gyro is not resolved in three minutes; against a K limit under its
        // upper bound it is undecided, never failed; against one above, it passes.
        const noise::NoiseModelFit fit = fitUnit(0.02, kSamples, 21);
        const noise::TermEstimate& k = fit[noise::NoiseTerm::K];
        QVERIFY(!k.resolved);
        const double bound = k.upperLimit * 216000.0; // deg/h^(3/2)
        for (const double limit : {0.5 * bound, 2.0 * bound}) {
            const judge::Spec s = judge::parseSpec(
                "{\"name\": \"k\", \"sensor\": \"gyro\", \"limits\": {\"K\": {\"max\": " +
                    std::to_string(limit) + ", \"unit\": \"deg/h^(3/2)\"}}}",
                "k.json");
            const judge::AxisVerdict a =
                judge::judgeAxis(s, "gx", fit, noise::RateUnit::DegPerSecond, 0.6827);
            QCOMPARE(a.verdict, limit > bound ? Verdict::Pass : Verdict::Undecided);
        }
    }

    void radiansAreConvertedBeforeJudging() {
        // The same unit fitted in rad/s gives the same verdict numbers in deg/s/sqrt(Hz).
        noise::NoiseCoefficients c;
        c.N = 0.024 * 3.14159265358979323846 / 180.0;
        const noise::NoiseModelFit fit =
            noise::fitNoiseModel(noise::simulateImuNoise(c, kRate, kSamples, 11), 1.0 / kRate);
        const judge::AxisVerdict a =
            judge::judgeAxis(spec(), "gz", fit, noise::RateUnit::RadPerSecond, 0.6827);
        QCOMPARE(a.axis, std::string("z"));
        QVERIFY(std::abs(termN(a).value / 0.024 - 1.0) < 0.03);
    }

    void limitLinesOnTheAllanPlot() {
        // The spec's N of 0.03 (deg/s)/sqrt(Hz) for a gyro fitted in rad/s: 0.03 pi/180, and its
        // line 0.03 pi/180 / sqrt(tau) (IEEE 952 C.5); the ADXL345's z sigma of 4.29 mg at
        // 100 Hz is the density 4.29e-3 / sqrt(100) g/sqrt(Hz).
        const judge::SpecLimit& n = *spec().limit(judge::SpecTerm::N, "x");
        const double c = judge::limitCoefficient(spec(), n, noise::RateUnit::RadPerSecond);
        QVERIFY(std::abs(c / (0.03 * 3.14159265358979323846 / 180.0) - 1.0) < 1e-12);
        QVERIFY(std::abs(judge::limitDeviation(judge::SpecTerm::N, c, 4.0) - c / 2.0) < 1e-15);
        QCOMPARE(judge::limitDeviation(judge::SpecTerm::B, 1.0, 100.0),
                 noise::kBiasInstabilityFactor);
        QVERIFY(std::abs(judge::limitDeviation(judge::SpecTerm::K, 1.0, 3.0) - 1.0) < 1e-15);
        const judge::Spec a = judge::parseSpec(R"json({"name": "a", "sensor": "accel", "limits":
            {"sigma_z": {"max": 4.29, "unit": "mg", "odr_hz": 100}}})json",
                                               "a.json");
        const double s = judge::limitCoefficient(a, a.limits[0], noise::RateUnit::G);
        QVERIFY(std::abs(s / (4.29e-3 / 10.0) - 1.0) < 1e-12);
    }

    void unitOfAnotherSensorIsRefused() {
        const noise::NoiseModelFit fit = fitUnit(0.02, kSamples, 21);
        QVERIFY_THROWS_EXCEPTION(
            io::InputError, (void)judge::judgeAxis(spec(), "ax", fit, noise::RateUnit::G, 0.68));
    }
};

QTEST_APPLESS_MAIN(TestVerdict)
#include "tst_verdict.moc"
