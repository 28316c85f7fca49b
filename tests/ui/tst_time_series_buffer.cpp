// The time-series decimation: per-pixel extremes from the min/max pyramid equal a plain scan.
#include "MinMaxPyramid.h"
#include "TimeSeriesBuffer.h"

#include <QTest>

#include <algorithm>
#include <random>

using namespace imutester;

class TestTimeSeriesBuffer : public QObject {
    Q_OBJECT
private slots:
    void pyramidEqualsScan_data();
    void pyramidEqualsScan();
    void decimationKeepsExtremes();
};

void TestTimeSeriesBuffer::pyramidEqualsScan_data() {
    QTest::addColumn<int>("size");
    QTest::newRow("15") << 15;
    QTest::newRow("16") << 16;
    QTest::newRow("257") << 257;
    QTest::newRow("70001") << 70001;
    QTest::newRow("16^5 + 1") << 1048577; // five levels
}

void TestTimeSeriesBuffer::pyramidEqualsScan() {
    QFETCH(int, size);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1000.0f, 1000.0f);
    std::vector<float> values(static_cast<std::size_t>(size));
    for (float& v : values) {
        v = u(rng);
    }
    ui::MinMaxPyramid pyramid;
    // Appended in uneven chunks, as display ticks deliver them.
    std::size_t at = 0;
    while (at < values.size()) {
        const std::size_t n = std::min<std::size_t>(values.size() - at, 1 + at % 977);
        pyramid.append(std::span<const float>(values).subspan(at, n));
        at += n;
    }
    QCOMPARE(pyramid.size(), values.size());
    std::uniform_int_distribution<std::size_t> pick(0, values.size() - 1);
    for (int trial = 0; trial < 500; ++trial) {
        std::size_t a = pick(rng);
        std::size_t b = pick(rng);
        if (a > b) {
            std::swap(a, b);
        }
        ++b;
        const auto [lo, hi] = pyramid.range(values, a, b);
        const auto [mn, mx] = std::minmax_element(values.begin() + static_cast<std::ptrdiff_t>(a),
                                                  values.begin() + static_cast<std::ptrdiff_t>(b));
        QCOMPARE(lo, *mn);
        QCOMPARE(hi, *mx);
    }
    // Every short range (up to three blocks) around block boundaries, and the whole series.
    for (std::size_t a = 0; a < values.size(); a += a < 600 ? 1 : 4093) {
        for (std::size_t b = a + 1; b <= std::min(values.size(), a + 48); ++b) {
            const auto [lo, hi] = pyramid.range(values, a, b);
            const auto [mn, mx] =
                std::minmax_element(values.begin() + static_cast<std::ptrdiff_t>(a),
                                    values.begin() + static_cast<std::ptrdiff_t>(b));
            QVERIFY2(lo == *mn && hi == *mx, qPrintable(QString("[%1, %2)").arg(a).arg(b)));
        }
    }
    const auto [lo, hi] = pyramid.range(values, 0, values.size());
    const auto [mn, mx] = std::minmax_element(values.begin(), values.end());
    QCOMPARE(lo, *mn);
    QCOMPARE(hi, *mx);
}

void TestTimeSeriesBuffer::decimationKeepsExtremes() {
    // One hour at 1 kHz of a slow sine with one spike: the spike must survive decimation.
    ui::TimeSeriesBuffer buffer;
    buffer.resetForBoard({});
    std::vector<protocol::Sample> samples(3'600'000);
    for (std::size_t i = 0; i < samples.size(); ++i) {
        samples[i].seq = i;
        samples[i].tUs = i * 1000;
        samples[i].axes[3] = std::round(100.0 * std::sin(static_cast<double>(i) * 1e-4));
    }
    samples[1'234'567].axes[3] = 5000.0;
    buffer.append(samples);
    QCOMPARE(buffer.size(), samples.size());
    QVector<QCPGraphData> out;
    buffer.decimate(buffer.columnIndex("gx"), 0.0, 3600.0, 1000, 1.0, out);
    QVERIFY(out.size() <= 2 * 1000 + 2);
    QVERIFY(out.size() >= 1000);
    double hi = -1e300;
    double lo = 1e300;
    for (const QCPGraphData& d : out) {
        hi = std::max(hi, d.value);
        lo = std::min(lo, d.value);
    }
    QCOMPARE(hi, 5000.0);
    QCOMPARE(lo, -100.0);
}

QTEST_APPLESS_MAIN(TestTimeSeriesBuffer)
#include "tst_time_series_buffer.moc"
