// The time-series decimation over the store (issue 12): the block pyramid's extremes equal a
// plain scan, and the buffer reading the rows from a store keeps every extreme.
#include "TimeSeriesBuffer.h"

#include "display/BlockPyramid.h"
#include "store/Derived.h"
#include "store/SampleStore.h"

#include <QDir>
#include <QFile>
#include <QTemporaryDir>
#include <QTest>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>

using namespace imutester;

class TestTimeSeriesBuffer : public QObject {
    Q_OBJECT
private slots:
    void pyramidEqualsScan_data();
    void pyramidEqualsScan();
    void storeBufferEqualsScan();
    void decimationKeepsExtremes();
    void fileExtremesFromDerivedCache();
};

void TestTimeSeriesBuffer::pyramidEqualsScan_data() {
    QTest::addColumn<int>("size");
    QTest::newRow("15") << 15;
    QTest::newRow("64") << 64;
    QTest::newRow("1025") << 1025;
    QTest::newRow("70001") << 70001;
    QTest::newRow("64 * 16^3 + 1") << 262145; // four levels
}

void TestTimeSeriesBuffer::pyramidEqualsScan() {
    QFETCH(int, size);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1000.0, 1000.0);
    std::vector<double> values(static_cast<std::size_t>(size));
    for (double& v : values) {
        v = u(rng);
    }
    display::BlockPyramid pyramid;
    // Appended in uneven chunks, as display ticks deliver them.
    std::size_t at = 0;
    while (at < values.size()) {
        const std::size_t n = std::min<std::size_t>(values.size() - at, 1 + at % 977);
        pyramid.append(values.data() + at, n);
        at += n;
    }
    QCOMPARE(pyramid.size(), values.size());
    QCOMPARE(pyramid.blocks(), values.size() / display::BlockPyramid::kBlock);
    const auto rowAt = [&](std::size_t i) { return values[i]; };
    const auto check = [&](std::size_t a, std::size_t b) {
        const auto [lo, hi] = pyramid.range(a, b, rowAt);
        const auto [mn, mx] = std::minmax_element(values.begin() + static_cast<std::ptrdiff_t>(a),
                                                  values.begin() + static_cast<std::ptrdiff_t>(b));
        return lo == *mn && hi == *mx;
    };
    std::uniform_int_distribution<std::size_t> pick(0, values.size() - 1);
    for (int trial = 0; trial < 500; ++trial) {
        std::size_t a = pick(rng);
        std::size_t b = pick(rng);
        if (a > b) {
            std::swap(a, b);
        }
        QVERIFY2(check(a, b + 1), qPrintable(QString("[%1, %2)").arg(a).arg(b + 1)));
    }
    // Every short range around block boundaries, and the whole series.
    for (std::size_t a = 0; a < values.size(); a += a < 300 ? 1 : 4093) {
        for (std::size_t b = a + 1; b <= std::min(values.size(), a + 200); b += 7) {
            QVERIFY2(check(a, b), qPrintable(QString("[%1, %2)").arg(a).arg(b)));
        }
    }
    QVERIFY(check(0, values.size()));
}

namespace {

// A store as a session writes it: seq, t_us, the nine axes (int32), rows at 1 kHz. With a
// source it is finished and opened again, as a file's store is; else left growing.
std::shared_ptr<const store::SampleStore>
writeSession(const QString& folder, std::size_t rows,
             const std::function<std::int64_t(std::size_t, std::size_t)>& axis,
             const std::optional<store::StoreSource>& finished = std::nullopt) {
    std::vector<store::ColumnSpec> columns{{"seq", store::ValueType::Int64},
                                           {"t_us", store::ValueType::Int64}};
    for (const std::string_view name : protocol::kAxisNames) {
        columns.push_back({std::string(name), store::ValueType::Int32});
    }
    store::StoreWriter w(folder.toStdString(), columns, 8192);
    for (std::size_t i = 0; i < rows; ++i) {
        w.put(0, static_cast<std::int64_t>(i));
        w.put(1, static_cast<std::int64_t>(5'000'000 + i * 1000));
        for (std::size_t k = 0; k < protocol::kAxisCount; ++k) {
            w.put(2 + k, axis(i, k));
        }
        w.endRow();
    }
    if (finished) {
        w.finish(*finished);
        return store::SampleStore::open(folder.toStdString());
    }
    w.flush();
    return w.store();
}

// Whether the buffer's extremes of gx (axis 3) and |B| (axes 6-8) over `trials` random ranges
// of the rows equal a plain scan of axes.
bool extremesEqualAScan(const ui::TimeSeriesBuffer& buffer,
                        const std::vector<std::array<std::int64_t, 9>>& axes, std::mt19937& rng,
                        int trials) {
    const int gx = buffer.columnIndex("gx");
    const int mag = buffer.columnIndex("|B|");
    if (gx < 0 || mag < 0 || buffer.size() != axes.size()) {
        return false;
    }
    std::uniform_int_distribution<std::size_t> pick(0, axes.size() - 1);
    for (int trial = 0; trial < trials; ++trial) {
        std::size_t a = pick(rng);
        std::size_t z = pick(rng);
        if (a > z) {
            std::swap(a, z);
        }
        ++z;
        double lo = 1e300, hi = -1e300, blo = 1e300, bhi = -1e300;
        for (std::size_t i = a; i < z; ++i) {
            lo = std::min(lo, static_cast<double>(axes[i][3]));
            hi = std::max(hi, static_cast<double>(axes[i][3]));
            const double m = std::sqrt(static_cast<double>(
                axes[i][6] * axes[i][6] + axes[i][7] * axes[i][7] + axes[i][8] * axes[i][8]));
            blo = std::min(blo, m);
            bhi = std::max(bhi, m);
        }
        if (buffer.extremes(gx, a, z) != std::make_pair(lo, hi) ||
            buffer.extremes(mag, a, z) != std::make_pair(blo, bhi)) {
            return false;
        }
    }
    return true;
}

} // namespace

// The buffer over a store (the live path): rows taken in display-tick chunks while the store
// grows, then exact extremes over random ranges against a scan of the store's rows, |B|
// included, and times from the t_us column.
void TestTimeSeriesBuffer::storeBufferEqualsScan() {
    QTemporaryDir dir;
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> noise(-3000, 3000);
    std::vector<std::array<std::int64_t, 9>> axes(200000);
    for (auto& row : axes) {
        for (auto& v : row) {
            v = noise(rng);
        }
    }
    const auto store = writeSession(dir.filePath("s"), axes.size(),
                                    [&](std::size_t i, std::size_t k) { return axes[i][k]; });
    ui::TimeSeriesBuffer buffer;
    buffer.resetForBoard(store, {});
    std::size_t taken = 0;
    while (const std::size_t n = buffer.update()) {
        taken += n;
    }
    QCOMPARE(taken, axes.size());
    QCOMPARE(buffer.size(), axes.size());
    QCOMPARE(buffer.timeAt(0), 0.0);
    QCOMPARE(buffer.timeAt(12345), 12.345);
    QCOMPARE(buffer.lastTime(), 199.999);
    const auto [b, e] = buffer.indexRange(10.0, 20.0);
    QCOMPARE(b, std::size_t{10000});
    QCOMPARE(e, std::size_t{20001});
    QVERIFY(extremesEqualAScan(buffer, axes, rng, 300));
    // The memory it holds: the pyramids and the time index, not the rows (200000 rows x 10
    // columns would be 16 MB as doubles). Bounded (issue 24), the pyramids count whole chunks
    // allocated (16 KiB per level and column at least) and the base blocks derived again for
    // the 300 ranges asked above (at most 2048 x 272 bytes a column): more than the 533 KB of
    // the unbounded pyramid of so few rows, but not growing by 0.25 bytes a row.
    QVERIFY2(buffer.memoryBytes() < 1'500'000, qPrintable(QString::number(buffer.memoryBytes())));
}

void TestTimeSeriesBuffer::decimationKeepsExtremes() {
    // 20 minutes at 1 kHz of a slow sine with one spike in a store: the spike must survive
    // decimation into 1000 columns, drawn from the pyramid alone (wide buckets), and into 200
    // columns of a 40 s zoom (narrow buckets, read from the rows).
    QTemporaryDir dir;
    const std::size_t rows = 1'200'000;
    const auto store = writeSession(dir.filePath("s"), rows, [](std::size_t i, std::size_t k) {
        if (k == 3 && i == 1'034'567) {
            return std::int64_t{5000};
        }
        return k == 3 ? static_cast<std::int64_t>(
                            std::lround(100.0 * std::sin(static_cast<double>(i) * 1e-4)))
                      : std::int64_t{0};
    });
    ui::TimeSeriesBuffer buffer;
    buffer.resetForBoard(store, {});
    while (buffer.update() > 0) {
    }
    QCOMPARE(buffer.size(), rows);
    for (const auto& [t0, t1, pixels] :
         {std::tuple{0.0, 1200.0, 1000}, std::tuple{1020.0, 1060.0, 200}}) {
        QVector<QCPGraphData> out;
        buffer.decimate(buffer.columnIndex("gx"), t0, t1, pixels, 1.0, out);
        QVERIFY(out.size() <= 2 * pixels + 2);
        QVERIFY(out.size() >= pixels);
        double hi = -1e300;
        double lo = 1e300;
        for (const QCPGraphData& d : out) {
            hi = std::max(hi, d.value);
            lo = std::min(lo, d.value);
            QVERIFY(d.key >= t0 - 1.0 && d.key <= t1 + 1.0);
        }
        QCOMPARE(hi, 5000.0);
        // The decimation takes one row beyond each end, so the line runs to the border.
        auto [first, last] = buffer.indexRange(t0, t1);
        first = first > 0 ? first - 1 : first;
        last = std::min(last + 1, buffer.size());
        const auto [slo, shi] = buffer.extremes(buffer.columnIndex("gx"), first, last);
        QCOMPARE(lo, slo);
        QCOMPARE(shi, 5000.0);
    }
}

// A big file's time series (issue 12): its block extremes are computed once, by the loading
// worker (precomputeExtremes) or at the first showing, and kept in the store's derived cache;
// every later showing takes them from there. Each way, and with the cache files damaged, the
// extremes of random ranges equal a scan of the rows, |B| included.
void TestTimeSeriesBuffer::fileExtremesFromDerivedCache() {
    QTemporaryDir dir;
    std::mt19937 rng(5);
    std::uniform_int_distribution<int> noise(-3000, 3000);
    const std::size_t rows = 200003; // not a whole number of blocks
    std::vector<std::array<std::int64_t, 9>> axes(rows);
    for (auto& row : axes) {
        for (auto& v : row) {
            v = noise(rng);
        }
    }
    const QString folder = dir.filePath("s");
    const std::shared_ptr<const store::SampleStore> store = writeSession(
        folder, rows, [&](std::size_t i, std::size_t k) { return axes[i][k]; },
        store::StoreSource{"/nowhere/file.csv", 1234, 5678, {}});
    analysis::DataSet data;
    data.sampleRateHz = 1000.0;
    data.rows = rows;
    for (const char* name : {"gx", "mx", "my", "mz"}) {
        analysis::Channel c;
        c.name = name;
        c.sensor = analysis::sensorOf(name);
        c.store = store;
        c.column = store->columnIndex(name);
        data.channels.push_back(c);
    }
    const auto scanEquals = [&](const ui::TimeSeriesBuffer& buffer) {
        if (buffer.size() != rows) {
            return false;
        }
        if (!extremesEqualAScan(buffer, axes, rng, 200)) {
            return false;
        }
        const int gx = buffer.columnIndex("gx");
        double lo = 1e300, hi = -1e300;
        for (const auto& row : axes) {
            lo = std::min(lo, static_cast<double>(row[3]));
            hi = std::max(hi, static_cast<double>(row[3]));
        }
        return buffer.extremes(gx, 0, rows) == std::make_pair(lo, hi);
    };
    const QDir derived(folder + "/derived");
    // First showing: computed, and kept (gx, mx, my, mz and |B|).
    ui::TimeSeriesBuffer first;
    first.resetFromDataSet(data);
    QVERIFY(scanEquals(first));
    QCOMPARE(derived.entryList({"*.bin"}, QDir::Files).size(), 5);
    // Second: from the cache. Its files are what the first computed: the blocks of gx.
    const auto gxBlocks =
        store::readDerived(*store, "extremes 1 " + std::to_string(store->columnIndex("gx")));
    QVERIFY(gxBlocks.has_value());
    QCOMPARE(gxBlocks->size(), (rows / 64) * 2 * sizeof(double));
    ui::TimeSeriesBuffer second;
    second.resetFromDataSet(data);
    QVERIFY(scanEquals(second));
    // Damaged cache files (cut, or garbage) read as absent and are computed again.
    for (const QString& name : derived.entryList({"*.bin"}, QDir::Files)) {
        QFile f(derived.filePath(name));
        QVERIFY(f.open(QIODevice::ReadWrite));
        QVERIFY(f.resize(f.size() / 2));
    }
    ui::TimeSeriesBuffer third;
    third.resetFromDataSet(data);
    QVERIFY(scanEquals(third));
    // The loading worker's precomputation leaves the same files (removed first).
    QVERIFY(QDir(folder + "/derived").removeRecursively());
    ui::TimeSeriesBuffer::precomputeExtremes(
        *store,
        {{store->columnIndex("gx"), -1, -1},
         {store->columnIndex("mx"), store->columnIndex("my"), store->columnIndex("mz")}},
        2);
    QCOMPARE(derived.entryList({"*.bin"}, QDir::Files).size(), 2);
    ui::TimeSeriesBuffer fourth;
    fourth.resetFromDataSet(data);
    QVERIFY(scanEquals(fourth));
}

QTEST_APPLESS_MAIN(TestTimeSeriesBuffer)
#include "tst_time_series_buffer.moc"
