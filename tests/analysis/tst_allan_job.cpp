// The window's Allan job on a big file's store columns (issue 12): channels side by side, the
// noise fit from the deviation's own sweep, and the results kept in the store's derived cache.
// Every way, the points are computeDeviation's and the fit is fitNoiseModel's of the same
// samples, to the last bit.

#include "allan/AveragingGrid.h"
#include "allan/Deviation.h"
#include "analysis/AllanJob.h"
#include "noise/NoiseModelFit.h"
#include "store/SampleStore.h"

#include <QDir>
#include <QTemporaryDir>
#include <QTest>

#include <cmath>
#include <random>

using namespace imutester;

class TestAllanJob : public QObject {
    Q_OBJECT
private slots:
    void storeColumnsAreTheEnginesAndCached_data();
    void storeColumnsAreTheEnginesAndCached();
};

namespace {

constexpr double kScale = 0.0125; // physical units per stored count
constexpr double kTau0 = 0.01;

// Three int32 columns: white noise, white noise plus a random walk, and a held (repeated) one.
std::shared_ptr<const store::SampleStore> writeStore(const std::string& folder, std::size_t rows,
                                                     std::vector<std::vector<double>>& physical) {
    std::vector<store::ColumnSpec> columns{{"a", store::ValueType::Int32},
                                           {"b", store::ValueType::Int32},
                                           {"c", store::ValueType::Int32}};
    std::mt19937_64 rng(3);
    std::normal_distribution<double> noise(0.0, 40.0);
    physical.assign(3, std::vector<double>(rows));
    store::StoreWriter w(folder, columns, 8192);
    double walk = 0.0;
    std::int64_t held = 0;
    for (std::size_t i = 0; i < rows; ++i) {
        walk += noise(rng) * 0.05;
        if (i % 5 == 0) {
            held = std::llround(noise(rng));
        }
        const std::int64_t v[3] = {std::llround(noise(rng)), std::llround(noise(rng) + walk), held};
        for (std::size_t k = 0; k < 3; ++k) {
            w.put(k, v[k]);
            physical[k][i] = static_cast<double>(v[k]) * kScale;
        }
        w.endRow();
    }
    w.finish({"/nowhere/x.csv", 1, 2, {}});
    return store::SampleStore::open(folder);
}

bool samePoints(const allan::DeviationResult& x, const allan::DeviationResult& y) {
    if (x.points.size() != y.points.size() || x.samples != y.samples || x.tau0 != y.tau0) {
        return false;
    }
    for (std::size_t i = 0; i < x.points.size(); ++i) {
        const allan::DeviationPoint& p = x.points[i];
        const allan::DeviationPoint& q = y.points[i];
        if (p.m != q.m || p.n != q.n || p.tau != q.tau || p.dev != q.dev || p.devLow != q.devLow ||
            p.devHigh != q.devHigh || p.edf != q.edf || p.alpha != q.alpha) {
            return false;
        }
    }
    return !x.points.empty();
}

bool sameFit(const noise::NoiseModelFit& x, const noise::NoiseModelFit& y) {
    for (std::size_t t = 0; t < x.terms.size(); ++t) {
        if (x.terms[t].value != y.terms[t].value || x.terms[t].sigma != y.terms[t].sigma ||
            x.terms[t].resolved != y.terms[t].resolved) {
            return false;
        }
    }
    if (x.points.size() != y.points.size() || x.samples != y.samples ||
        x.chiSquare != y.chiSquare || x.iterations != y.iterations) {
        return false;
    }
    for (std::size_t i = 0; i < x.points.size(); ++i) {
        if (x.points[i].m != y.points[i].m || x.points[i].variance != y.points[i].variance ||
            x.points[i].model != y.points[i].model) {
            return false;
        }
    }
    return true;
}

} // namespace

void TestAllanJob::storeColumnsAreTheEnginesAndCached_data() {
    QTest::addColumn<int>("statistic");
    QTest::addColumn<QString>("grid");
    QTest::newRow("oadev octave") << static_cast<int>(allan::Statistic::Oadev) << "octave";
    QTest::newRow("oadev decade") << static_cast<int>(allan::Statistic::Oadev) << "decade";
    QTest::newRow("mdev octave") << static_cast<int>(allan::Statistic::Mdev) << "octave";
}

void TestAllanJob::storeColumnsAreTheEnginesAndCached() {
    QFETCH(int, statistic);
    QFETCH(QString, grid);
    QTemporaryDir dir;
    const std::string folder = dir.filePath("s").toStdString();
    std::vector<std::vector<double>> physical;
    const auto store = writeStore(folder, 300001, physical);
    std::vector<analysis::AllanChannelInput> inputs;
    for (const char* name : {"a", "b", "c"}) {
        analysis::AllanChannelInput c;
        c.name = name;
        c.store = store;
        c.column = store->columnIndex(name);
        c.scale = kScale;
        inputs.push_back(c);
    }
    analysis::AllanSettings settings;
    settings.statistic = static_cast<allan::Statistic>(statistic);
    settings.grid = grid.toStdString();
    settings.tau0 = kTau0;
    // The engine and the fit, each on the samples in physical units.
    allan::DeviationOptions options;
    options.statistic = settings.statistic;
    options.confidence = settings.confidence;
    std::vector<allan::DeviationResult> engine;
    std::vector<noise::NoiseModelFit> fits;
    for (const std::vector<double>& samples : physical) {
        engine.push_back(allan::computeDeviation(samples, allan::DataKind::Rate, kTau0,
                                                 allan::parseAveragingGrid(settings.grid), options,
                                                 settings.range));
        fits.push_back(noise::fitNoiseModel(samples, kTau0));
    }
    const auto check = [&](const analysis::AllanJobResult& result) {
        QCOMPARE(result.channels.size(), std::size_t{3});
        for (std::size_t k = 0; k < 3; ++k) {
            const analysis::AllanChannelResult& r = result.channels[k];
            QCOMPARE(r.name, std::string(1, static_cast<char>('a' + k)));
            QVERIFY2(r.error.empty(), r.error.c_str());
            QVERIFY2(samePoints(r.deviation, engine[k]), r.name.c_str());
            QVERIFY2(r.fit.has_value(), r.fitError.c_str());
            QVERIFY2(sameFit(*r.fit, fits[k]), r.name.c_str());
        }
    };
    // Computed (both cores), then kept: one derived file per column. The curves are handed
    // over once, as soon as the last channel is done, before the oversampling verdicts.
    std::vector<analysis::AllanJobResult> early;
    const analysis::AllanJobResult whole =
        analysis::runAllanJob(1, settings, inputs, nullptr,
                              [&](analysis::AllanJobResult r) { early.push_back(std::move(r)); });
    check(whole);
    QCOMPARE(early.size(), std::size_t{1});
    check(early[0]);
    QCOMPARE(early[0].generation, std::uint64_t{1});
    QVERIFY(early[0].sensors.empty());
    QCOMPARE(whole.sensors.size(), std::size_t{3}); // one verdict per channel of no known sensor
    const QDir derived(QString::fromStdString(folder) + "/derived");
    QCOMPARE(derived.entryList({"*.bin"}, QDir::Files).size(), 3);
    // From the cache, and on one thread.
    check(analysis::runAllanJob(2, settings, inputs, nullptr));
    settings.threads = 1;
    check(analysis::runAllanJob(3, settings, inputs, nullptr));
    // Other settings are other results: another confidence computes three more files.
    settings.confidence = 0.95;
    const analysis::AllanJobResult wider = analysis::runAllanJob(4, settings, inputs, nullptr);
    QCOMPARE(derived.entryList({"*.bin"}, QDir::Files).size(), 6);
    QCOMPARE(wider.channels.size(), std::size_t{3});
    QVERIFY(wider.channels[0].deviation.points[0].devHigh > engine[0].points[0].devHigh);
}

QTEST_APPLESS_MAIN(TestAllanJob)
#include "tst_allan_job.moc"
