// Issue 26 ("Still, warm and steady"): the thermal analysis against the simulated board's thermal
// model, whose coefficients, warm-up and temperature are known. The recordings are short (1-2 h
// at 20-100 Hz, the gyro axes straight from sim::Board's lines); the 8 h figures are
// imutester-cli bench-thermal's (docs/benchmarks.md).

#include "analysis/DataSet.h"
#include "analysis/Thermal.h"
#include "io/InputError.h"
#include "noise/NoiseModelFit.h"
#include "random/RandomSource.h"
#include "sim/GyroRecording.h"

#include <QTest>

#include <cmath>
#include <numbers>
#include <vector>

using namespace imutester;

namespace {

sim::BoardConfig thermalBoard(std::uint64_t seed, double pollHz, bool warmup, bool ambient) {
    sim::BoardConfig config;
    config.seed = seed;
    config.pollHz = pollHz;
    config.gyroOdrHz = 100.0;
    config.accelOdrHz = 100.0;
    config.biasWalk = false; // the only walk is thermal
    config.thermal.warmup = warmup;
    config.thermal.ambient = ambient;
    config.thermal.ambientPeriodS = 1800.0;
    return config;
}

// One sigma of a block mean of the board's gyro noise: 0.03 dps/sqrt(Hz) over the ODR's half
// band per conversion, plus the 8.75 mdps step's rounding, averaged over a block's polls.
double trueBlockNoise(double pollHz, double blockS) {
    const double perSample = std::hypot(0.03 * std::sqrt(50.0), 0.00875 / std::sqrt(12.0));
    return perSample / std::sqrt(pollHz * blockS);
}

analysis::DataSet dataSetOf(const sim::GyroRecording& rec) {
    analysis::DataSet data;
    data.source = "simulated";
    data.sampleRateHz = rec.rateHz;
    data.rows = rec.temperatureC.size();
    const char* names[3] = {"gx", "gy", "gz"};
    for (int a = 0; a < 3; ++a) {
        analysis::Channel c;
        c.name = names[a];
        c.unit = "deg/s";
        c.sensor = noise::Sensor::Gyroscope;
        c.values = std::make_shared<const std::vector<double>>(rec.gyroDps[a]);
        data.channels.push_back(std::move(c));
    }
    if (!rec.temperatureC.empty()) {
        data.temperature.name = "temp_c";
        data.temperature.unit = "degC";
        data.temperature.values = std::make_shared<const std::vector<double>>(rec.temperatureC);
    }
    return data;
}

} // namespace

class TestThermal : public QObject {
    Q_OBJECT
private slots:
    void coefficientCoveredByItsInterval();
    void warmupEndsWhereTheTransientFallsUnderTheNoise();
    void warmupFromTheDataAlone();
    void stationaryRecordingsFlagNoWarmup();
    void compensationRemovesTheThermalRandomWalk();
    void hysteresisBetweenHeatingAndCooling();
    void trimmedAndCompensatedSeries();
    void implausibleTemperatureNamesTheRow();
    void stationaryWithABiasWalkFlagNoWarmup();
    void coefficientBesideABiasWalkCoveredByItsInterval();
    void driftAtAStillTemperatureIsNoWarmup();
    void jointFitAcrossTheWarmup();
    void faintSlowTransientBesideAWalkCoveredByItsInterval();
};

// Five seeds, 2 h at 50 Hz with a warm-up and a 4 degC ambient cycle: every axis' coefficient
// within 5 % of the truth (the span is >= 3 degC), and its 2-sigma interval covering the truth
// in at least 12 of the 15 axes (a 95 % interval misses 4 or more of 15 with probability 0.5 %).
void TestThermal::coefficientCoveredByItsInterval() {
    int covered = 0;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        sim::BoardConfig config = thermalBoard(seed, 50.0, true, true);
        config.thermal.ambientAmplitudeC = 2.0;
        const sim::GyroRecording rec = sim::recordGyro(config, 7200.0);
        const sim::ThermalModel model(sim::ThermalConfig{config.thermal});
        const sim::Board board(config);
        const analysis::ThermalReport report = analysis::analyseThermal(dataSetOf(rec));
        QCOMPARE(report.axes.size(), std::size_t{3});
        for (int a = 0; a < 3; ++a) {
            const analysis::ThermalCoefficient& c = report.axes[a].coefficient;
            const double truth = board.thermal().gyroCoefficient()[a];
            QVERIFY2(c.valid, c.why.c_str());
            QVERIFY(c.spanC >= 3.0);
            QCOMPARE(c.unit, std::string("deg/s per degC"));
            QVERIFY2(
                std::fabs(c.value - truth) < 0.05 * std::fabs(truth),
                qPrintable(
                    QString("seed %1 axis %2: %3 vs %4").arg(seed).arg(a).arg(c.value).arg(truth)));
            QVERIFY(c.sigma > 0.0);
            covered += std::fabs(c.value - truth) <= 2.0 * c.sigma ? 1 : 0;
        }
    }
    QVERIFY2(covered >= 12, qPrintable(QString("covered %1 of 15").arg(covered)));
}

// With the temperature the warm-up's end is where the part the temperature does not explain
// (the transient) falls under one sigma of the bias noise: within 2 minutes of the model's.
void TestThermal::warmupEndsWhereTheTransientFallsUnderTheNoise() {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        const sim::BoardConfig config = thermalBoard(seed, 50.0, true, true);
        const sim::GyroRecording rec = sim::recordGyro(config, 7200.0);
        const sim::Board board(config);
        const analysis::ThermalOptions options;
        const analysis::ThermalReport report = analysis::analyseThermal(dataSetOf(rec), options);
        const double sigma = trueBlockNoise(50.0, options.blockS);
        for (int a = 0; a < 3; ++a) {
            const analysis::Warmup& w = report.axes[a].warmup;
            const double truth = board.thermal().gyroWarmupEndS(a, sigma, false);
            QVERIFY2(w.found, qPrintable(QString("seed %1 axis %2").arg(seed).arg(a)));
            QCOMPARE(w.method, std::string("temperature"));
            QVERIFY2(std::fabs(w.endS - truth) < 120.0,
                     qPrintable(QString("seed %1 axis %2: end %3 s, model %4 s")
                                    .arg(seed)
                                    .arg(a)
                                    .arg(w.endS)
                                    .arg(truth)));
            // How much the bias moved: the model's bias at the end less its bias at the start.
            const double moved =
                board.thermal().gyroBiasDps(a, w.endS) - board.thermal().gyroBiasDps(a, 0.0);
            QVERIFY2(std::fabs(w.biasDrift - moved) < 3.0 * w.driftSigma + 2.0 * sigma,
                     qPrintable(QString("drift %1 vs %2").arg(w.biasDrift).arg(moved)));
        }
    }
}

// Without a temperature (a warm-up, no ambient cycle): the warm-up found from the data alone,
// its end within 5 minutes of where the model's whole drift falls under one sigma.
void TestThermal::warmupFromTheDataAlone() {
    int faint = 0;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        const sim::BoardConfig config = thermalBoard(seed, 50.0, true, false);
        sim::GyroRecording rec = sim::recordGyro(config, 5400.0);
        rec.temperatureC.clear();
        const sim::Board board(config);
        const analysis::ThermalOptions options;
        const analysis::ThermalReport report = analysis::analyseThermal(dataSetOf(rec), options);
        QVERIFY(!report.hasTemperature);
        const double sigma = trueBlockNoise(50.0, options.blockS);
        for (int a = 0; a < 3; ++a) {
            const analysis::Warmup& w = report.axes[a].warmup;
            const double truth = board.thermal().gyroWarmupEndS(a, sigma, true);
            QVERIFY(!report.axes[a].coefficient.valid);
            // The model's largest drift: a warm-up whose rise and transient nearly cancel
            // (under 5 sigma at their peak) need not be found.
            double peak = 0.0;
            for (double t = 0.0; t < 2700.0; t += 10.0) {
                peak = std::max(peak, std::fabs(board.thermal().gyroWarmupDriftDps(a, t)));
            }
            if (peak < 5.0 * sigma) {
                ++faint;
                continue;
            }
            QVERIFY2(w.found, qPrintable(QString("seed %1 axis %2").arg(seed).arg(a)));
            QCOMPARE(w.method, std::string("data"));
            QVERIFY2(std::fabs(w.endS - truth) < 300.0,
                     qPrintable(QString("seed %1 axis %2: end %3 s, model %4 s")
                                    .arg(seed)
                                    .arg(a)
                                    .arg(w.endS)
                                    .arg(truth)));
        }
    }
    QVERIFY(faint <= 1); // seed 2's gy: its rise and transient cancel at the start
}

// Twenty still boards without a thermal effect (1 h at 20 Hz): no warm-up flagged on any axis.
void TestThermal::stationaryRecordingsFlagNoWarmup() {
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
        const sim::BoardConfig config = thermalBoard(100 + seed, 20.0, false, false);
        const sim::GyroRecording rec = sim::recordGyro(config, 3600.0);
        QVERIFY(rec.temperatureC.empty());
        const analysis::ThermalReport report = analysis::analyseThermal(dataSetOf(rec));
        for (const analysis::ThermalAxis& axis : report.axes) {
            QVERIFY2(!axis.warmup.found, qPrintable(QString("seed %1 %2: end %3 s")
                                                        .arg(seed)
                                                        .arg(axis.column.c_str())
                                                        .arg(axis.warmup.endS)));
            QVERIFY(axis.biasNoise > 0.0);
        }
    }
}

// A board whose only random walk is thermal (ambient cycle, no bias walk): the K the noise fit
// finds falls at least 5-fold once the fitted coefficient has removed the temperature.
void TestThermal::compensationRemovesTheThermalRandomWalk() {
    sim::BoardConfig config = thermalBoard(7, 50.0, true, true);
    config.thermal.ambientAmplitudeC = 2.0;
    const sim::GyroRecording rec = sim::recordGyro(config, 7200.0);
    const analysis::DataSet data = dataSetOf(rec);
    const analysis::ThermalReport report = analysis::analyseThermal(data);
    const analysis::DataSet compensated = analysis::correctedDataSet(data, report, {false, true});
    for (int a = 0; a < 3; ++a) {
        const noise::NoiseModelFit raw =
            noise::fitNoiseModel(*data.channels[a].values, data.tau0());
        const noise::NoiseModelFit comp =
            noise::fitNoiseModel(*compensated.channels[a].values, data.tau0());
        const double kRaw = raw[noise::NoiseTerm::K].value;
        const double kComp = comp[noise::NoiseTerm::K].value;
        // In 2 h the thermal K stands above its one sigma (the 8 h benchmark resolves it); once
        // compensated even the 97.7 % upper bound of K lies below it, and K falls 5-fold.
        const QString what = QString("axis %1: K %2 +- %3 -> %4 (upper %5)")
                                 .arg(a)
                                 .arg(kRaw)
                                 .arg(raw[noise::NoiseTerm::K].sigma)
                                 .arg(kComp)
                                 .arg(comp[noise::NoiseTerm::K].upperLimit);
        QVERIFY2(kRaw > raw[noise::NoiseTerm::K].sigma, qPrintable(what));
        QVERIFY2(kRaw >= 5.0 * kComp, qPrintable(what));
        QVERIFY2(comp[noise::NoiseTerm::K].upperLimit < kRaw, qPrintable(what));
        qInfo("%s", qPrintable(what));
    }
}

// Hysteresis: 0.01 deg/s between heating and cooling recovered within 3 sigma; none where the
// model has none (within 3 sigma of zero).
void TestThermal::hysteresisBetweenHeatingAndCooling() {
    for (const double h : {0.0, 0.01}) {
        sim::BoardConfig config = thermalBoard(11, 50.0, false, true);
        config.thermal.hysteresisDps = h;
        const sim::GyroRecording rec = sim::recordGyro(config, 7200.0);
        const analysis::ThermalReport report = analysis::analyseThermal(dataSetOf(rec));
        for (const analysis::ThermalAxis& axis : report.axes) {
            QVERIFY(axis.hysteresis.valid);
            QVERIFY(axis.hysteresis.sigma > 0.0 && axis.hysteresis.sigma < 0.003);
            QVERIFY2(std::fabs(axis.hysteresis.value - h) < 3.0 * axis.hysteresis.sigma,
                     qPrintable(QString("%1: %2 +/- %3 vs %4")
                                    .arg(axis.column.c_str())
                                    .arg(axis.hysteresis.value)
                                    .arg(axis.hysteresis.sigma)
                                    .arg(h)));
        }
    }
}

// The trimmed series starts at the latest warm-up end of the axes; the compensated one is the
// raw one less coefficient x (T - reference), row by row.
void TestThermal::trimmedAndCompensatedSeries() {
    const sim::BoardConfig config = thermalBoard(3, 50.0, true, true);
    const sim::GyroRecording rec = sim::recordGyro(config, 3600.0);
    const analysis::DataSet data = dataSetOf(rec);
    const analysis::ThermalReport report = analysis::analyseThermal(data);
    double latest = 0.0;
    for (const analysis::ThermalAxis& axis : report.axes) {
        QVERIFY(axis.warmup.found);
        latest = std::max(latest, axis.warmup.endS);
    }
    const auto trim = static_cast<std::size_t>(std::ceil(latest * data.sampleRateHz));
    const analysis::DataSet both = analysis::correctedDataSet(data, report, {true, true});
    QCOMPARE(both.rows, data.rows - trim);
    QCOMPARE(both.temperature.values->size(), data.rows - trim);
    for (std::size_t a = 0; a < 3; ++a) {
        const analysis::ThermalCoefficient& c = report.axes[a].coefficient;
        QCOMPARE(both.channels[a].values->size(), data.rows - trim);
        for (const std::size_t i : {std::size_t{0}, std::size_t{1000}, data.rows - trim - 1}) {
            const double expected = (*data.channels[a].values)[trim + i] -
                                    c.value * (rec.temperatureC[trim + i] - c.referenceC);
            QCOMPARE((*both.channels[a].values)[i], expected);
        }
    }
}

// A temperature no board has is an error naming the column and row, not a silent result.
void TestThermal::implausibleTemperatureNamesTheRow() {
    sim::GyroRecording rec = sim::recordGyro(thermalBoard(1, 20.0, false, true), 120.0);
    rec.temperatureC[41] = 400.0;
    try {
        (void)analysis::analyseThermal(dataSetOf(rec));
        QFAIL("no error");
    } catch (const io::InputError& e) {
        QCOMPARE(QString(e.what()),
                 QString("simulated: column 'temp_c', row 42: 400.000000 degC is not a board's "
                         "temperature (-60 to 150 degC)"));
    }
}

// The board's bias random walk, 2 mdps/sqrt(s), is stepped once per conversion read
// (sim/Board.cpp): polled at pollHz below the gyro's 100 Hz ODR it is K sqrt(pollHz / 100).
double effectiveGyroWalk(double pollHz) {
    return 2e-3 * std::sqrt(std::min(1.0, pollHz / 100.0));
}

// Issue 26, "still, warm and steady": still boards with the bias random walk every MEMS gyro has
// (six seeds, 2 h at 20 Hz: the walk moves a 30 s block mean by 4.9 mdps against its 8.7 mdps
// of white noise, about 0.08 dps over the recording), three without a temperature and three with
// the ambient cycle but no warm-up: no warm-up flagged on any axis (before the walk entered the
// warm-up test's noise, an 8 h run flagged 10 of 15 axes).
void TestThermal::stationaryWithABiasWalkFlagNoWarmup() {
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
        sim::BoardConfig config = thermalBoard(200 + seed, 20.0, false, seed > 3);
        config.biasWalk = true;
        const sim::GyroRecording rec = sim::recordGyro(config, 7200.0);
        QCOMPARE(rec.temperatureC.empty(), seed <= 3);
        const analysis::ThermalReport report = analysis::analyseThermal(dataSetOf(rec));
        for (const analysis::ThermalAxis& axis : report.axes) {
            QVERIFY2(!axis.warmup.found, qPrintable(QString("seed %1 %2: end %3 s, tau %4 s")
                                                        .arg(seed)
                                                        .arg(axis.column.c_str())
                                                        .arg(axis.warmup.endS)
                                                        .arg(axis.warmup.tauS)));
        }
    }
}

// The coefficient beside the bias random walk (six seeds, 2 h at 20 Hz, warm-up and a 4 degC
// ambient cycle): the walk moves the bias as much as the temperature does, so no method gets
// within 5 %; what must hold is an honest interval. Its 2-sigma interval covers the truth in at
// least 15 of 18 axes (a 95 % interval misses 4 or more of 18 with probability 1.1 %); its sigma
// lies within 0.6 to 1.6 times the Cramer-Rao bound of a walk alone, K / sqrt(sum dT^2 / blockS)
// over the blocks (no estimator does much better, and one much wider would cover by being
// vague; white noise alone would give a sigma a fraction of it); the fitted walk is the board's
// within 45 % (2 h are 240 blocks: measured 0.64 to 1.21 of it, sigma 0.75 to 1.37 of the bound).
void TestThermal::coefficientBesideABiasWalkCoveredByItsInterval() {
    int covered = 0;
    const double walk = effectiveGyroWalk(20.0);
    const analysis::ThermalOptions options;
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
        sim::BoardConfig config = thermalBoard(300 + seed, 20.0, true, true);
        config.biasWalk = true;
        config.thermal.ambientAmplitudeC = 2.0;
        const sim::GyroRecording rec = sim::recordGyro(config, 7200.0);
        const sim::Board board(config);
        const analysis::ThermalReport report = analysis::analyseThermal(dataSetOf(rec), options);
        const auto blockRows = static_cast<std::size_t>(20.0 * options.blockS);
        double sumDt2 = 0.0;
        double previous = std::nan("");
        for (std::size_t k = 0; (k + 1) * blockRows <= rec.temperatureC.size(); ++k) {
            double mean = 0.0;
            for (std::size_t i = k * blockRows; i < (k + 1) * blockRows; ++i) {
                mean += rec.temperatureC[i] / static_cast<double>(blockRows);
            }
            sumDt2 += std::isnan(previous) ? 0.0 : (mean - previous) * (mean - previous);
            previous = mean;
        }
        const double bound = walk / std::sqrt(sumDt2 / options.blockS);
        for (int a = 0; a < 3; ++a) {
            const analysis::ThermalAxis& axis = report.axes[a];
            const analysis::ThermalCoefficient& c = axis.coefficient;
            const double truth = board.thermal().gyroCoefficient()[a];
            const QString what = QString("seed %1 axis %2: %3 +- %4 vs %5 (bound %6, walk %7)")
                                     .arg(seed)
                                     .arg(a)
                                     .arg(c.value)
                                     .arg(c.sigma)
                                     .arg(truth)
                                     .arg(bound)
                                     .arg(axis.biasWalk);
            QVERIFY2(c.valid, c.why.c_str());
            QVERIFY2(c.sigma > 0.6 * bound && c.sigma < 1.6 * bound, qPrintable(what));
            QVERIFY2(std::fabs(axis.biasWalk - walk) < 0.45 * walk, qPrintable(what));
            covered += std::fabs(c.value - truth) <= 2.0 * c.sigma ? 1 : 0;
        }
    }
    QVERIFY2(covered >= 15, qPrintable(QString("covered %1 of 18").arg(covered)));
}

// With a temperature the warm-up must follow it: a bias drift of 0.1 deg/s (tau 600 s, 26 sigma
// of a block mean) while the temperature stands at 25.0 degC is no warm-up; from the data alone
// (--no-temperature) the same series has one.
void TestThermal::driftAtAStillTemperatureIsNoWarmup() {
    const double rateHz = 10.0;
    const auto rows = static_cast<std::size_t>(7200.0 * rateHz);
    random::RandomSource random(26);
    std::vector<double> values(rows);
    random.fillNormal(values, 0.07);
    for (std::size_t i = 0; i < rows; ++i) {
        values[i] += 0.1 * std::exp(-static_cast<double>(i) / rateHz / 600.0);
    }
    const std::vector<double> temperature(rows, 25.0);
    const analysis::ThermalAxis with = analysis::analyseThermalAxis(values, temperature, rateHz);
    QVERIFY(!with.coefficient.valid);
    QCOMPARE(with.warmup.method, std::string("temperature"));
    QVERIFY2(!with.warmup.found, qPrintable(QString("end %1 s").arg(with.warmup.endS)));
    analysis::ThermalOptions dataAlone;
    dataAlone.useTemperature = false;
    const analysis::ThermalAxis without =
        analysis::analyseThermalAxis(values, temperature, rateHz, dataAlone);
    QCOMPARE(without.warmup.method, std::string("data"));
    QVERIFY(without.warmup.found);
    QVERIFY2(std::fabs(without.warmup.biasDrift + 0.1) < 0.02,
             qPrintable(QString("drift %1").arg(without.warmup.biasDrift)));
}

// Issue 26: where the stationary part's temperature spans under 1 degC and the warm-up's several
// (a fast rise, tau 120 s, beside a slower bias transient, tau 300 s, and a 0.3 degC room cycle),
// the coefficient fitted jointly over the warm-up (its transient a nuisance term) covers the
// truth within its 2-sigma interval on every axis of the fixed seeds, with a smaller sigma than
// the stationary part's fit alone (ThermalOptions::jointWarmupFit off).
void TestThermal::jointFitAcrossTheWarmup() {
    analysis::ThermalOptions stationaryOnly;
    stationaryOnly.jointWarmupFit = false;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        sim::BoardConfig config = thermalBoard(seed, 20.0, true, true);
        config.thermal.warmupTauS = 120.0;
        config.thermal.transientTauS = 300.0;
        config.thermal.ambientAmplitudeC = 0.3;
        config.thermal.transientScale = 2.0; // a warm-up that stands out of the noise
        const sim::GyroRecording rec = sim::recordGyro(config, 5400.0);
        const sim::Board board(config);
        const analysis::DataSet data = dataSetOf(rec);
        const analysis::ThermalReport joint = analysis::analyseThermal(data);
        const analysis::ThermalReport alone = analysis::analyseThermal(data, stationaryOnly);
        for (int a = 0; a < 3; ++a) {
            const analysis::ThermalCoefficient& j = joint.axes[a].coefficient;
            const analysis::ThermalCoefficient& s = alone.axes[a].coefficient;
            const double truth = board.thermal().gyroCoefficient()[a];
            const QString where = QString("seed %1 axis %2").arg(seed).arg(a);
            QVERIFY2(joint.axes[a].warmup.found, qPrintable(where));
            QVERIFY2(j.valid && s.valid, qPrintable(where + ": " + QString::fromStdString(s.why)));
            QCOMPARE(s.fit, std::string("stationary"));
            QCOMPARE(j.fit, std::string("joint"));
            QVERIFY2(s.spanC < 1.0, qPrintable(where + QString(": span %1").arg(s.spanC)));
            QVERIFY2(j.spanC > 3.0, qPrintable(where + QString(": span %1").arg(j.spanC)));
            QVERIFY2(std::fabs(j.value - truth) <= 2.0 * j.sigma,
                     qPrintable(where +
                                QString(": %1 +- %2 vs %3").arg(j.value).arg(j.sigma).arg(truth)));
            QVERIFY2(j.sigma < s.sigma,
                     qPrintable(where + QString(": sigma %1 vs %2").arg(j.sigma).arg(s.sigma)));
        }
    }
}

// Issue 26: a warm-up transient too faint to be flagged (tau 300 s beside a fast rise of the
// temperature, tau 120 s: nearly collinear) and a bias random walk, on 30 axes of 4 h at 1 Hz
// written here (c (T - T0) + a exp(-t / 300) + walk + white, a 0.3 degC room cycle; 480 blocks
// each). The coefficient is fitted from the start with a transient whose time constant the
// likelihood hardly pins; its interval must still cover the truth as a 2-sigma interval
// should. The best time constant alone (with its Gauss-Newton share in the sigma) gave 26 of 30
// within 2 sigma and z rms 1.24 here (100 of 120 and 1.53 in bench-thermal's 8 h case);
// averaged over the time constants, 30 of 30 and 0.89.
void TestThermal::faintSlowTransientBesideAWalkCoveredByItsInterval() {
    const double rateHz = 1.0;
    const std::size_t rows = 4 * 3600;
    random::RandomSource random(3002);
    double sumZ2 = 0.0;
    int covered = 0;
    const int axes = 30;
    for (int axis = 0; axis < axes; ++axis) {
        std::vector<double> draws(4);
        random.fillNormal(draws, 1.0);
        const double c =
            (draws[0] > 0.0 ? 1.0 : -1.0) * (0.01 + 0.02 * std::erf(std::fabs(draws[1])));
        const double a = (draws[2] > 0.0 ? 1.0 : -1.0) * 0.08;
        std::vector<double> white(rows);
        std::vector<double> steps(rows);
        random.fillNormal(white, 0.0466);  // 8.5 mdps over a 30 s block
        random.fillNormal(steps, 0.00089); // 0.89 mdps/sqrt(s), the board's at 20 Hz
        std::vector<double> values(rows);
        std::vector<double> temperature(rows);
        double walk = 0.0;
        for (std::size_t i = 0; i < rows; ++i) {
            const double t = static_cast<double>(i) / rateHz;
            walk += steps[i];
            temperature[i] = 24.0 + 4.0 * (1.0 - std::exp(-t / 120.0)) +
                             0.3 * std::sin(2.0 * std::numbers::pi * t / 3600.0);
            values[i] = c * (temperature[i] - 28.0) + a * std::exp(-t / 300.0) + walk + white[i];
        }
        const analysis::ThermalAxis fit = analysis::analyseThermalAxis(values, temperature, rateHz);
        QVERIFY2(fit.coefficient.valid, fit.coefficient.why.c_str());
        const double z = (fit.coefficient.value - c) / fit.coefficient.sigma;
        sumZ2 += z * z;
        covered += std::fabs(z) <= 2.0 ? 1 : 0;
    }
    const double zRms = std::sqrt(sumZ2 / axes);
    qInfo("%d of %d within 2 sigma, z rms %.2f", covered, axes, zRms);
    QVERIFY2(
        covered >= 28 && zRms < 1.1,
        qPrintable(QString("%1 of %2 within 2 sigma, z rms %3").arg(covered).arg(axes).arg(zRms)));
}

QTEST_APPLESS_MAIN(TestThermal)
#include "tst_thermal.moc"
