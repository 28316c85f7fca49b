// display::BlockPyramid bounded (issue 24): the base blocks of 64 are kept for the newest rows
// only and derived again from the rows for older ranges; the extremes of any range are still
// exact, and memory grows by the coarse levels alone.
#include "display/BlockPyramid.h"

#include <QtTest>

#include <algorithm>
#include <cstddef>
#include <random>
#include <vector>

using imutester::display::BlockPyramid;

class TestBlockPyramid : public QObject {
    Q_OBJECT

private slots:
    void extremesEqualABruteForceScan_data();
    void extremesEqualABruteForceScan();
    void memoryGrowsByTheCoarseLevelsAlone();
};

namespace {

std::vector<double> randomSeries(std::size_t n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1000.0, 1000.0);
    std::vector<double> values(n);
    for (double& v : values) {
        v = u(rng);
    }
    return values;
}

// Appended in uneven pieces, as display ticks deliver the rows.
void appendUnevenly(BlockPyramid& pyramid, const std::vector<double>& values) {
    std::size_t at = 0;
    while (at < values.size()) {
        const std::size_t n = std::min<std::size_t>(values.size() - at, 1 + at % 4099);
        pyramid.append(values.data() + at, n);
        at += n;
    }
}

} // namespace

void TestBlockPyramid::extremesEqualABruteForceScan_data() {
    QTest::addColumn<int>("rows");
    QTest::addColumn<bool>("bounded");
    QTest::newRow("bounded, 300000 rows: old blocks released") << 300000 << true;
    QTest::newRow("bounded, 131071 rows: nothing released yet") << 131071 << true;
    QTest::newRow("unbounded, 300000 rows") << 300000 << false;
}

void TestBlockPyramid::extremesEqualABruteForceScan() {
    QFETCH(int, rows);
    QFETCH(bool, bounded);
    const std::vector<double> values = randomSeries(static_cast<std::size_t>(rows), 7);
    BlockPyramid pyramid;
    pyramid.setBounded(bounded);
    appendUnevenly(pyramid, values);
    QCOMPARE(pyramid.size(), values.size());
    QCOMPARE(pyramid.blocks(), values.size() / BlockPyramid::kBlock);
    std::size_t reads = 0;
    const auto rowAt = [&](std::size_t i) {
        ++reads;
        return values[i];
    };
    // A range over old rows asked twice reads the rows once: the derived blocks are kept.
    const std::size_t oldA = 64 * 5 + 3;
    const std::size_t oldB = 64 * 900 + 17;
    reads = 0;
    const auto first = pyramid.range(oldA, oldB, rowAt);
    const std::size_t firstReads = reads;
    reads = 0;
    const auto second = pyramid.range(oldA, oldB, rowAt);
    QCOMPARE(second, first);
    QVERIFY(reads <= 2 * BlockPyramid::kBlock); // the two partial blocks at the ends
    if (!bounded || values.size() < 2 * BlockPyramid::kHeldBlocks * BlockPyramid::kBlock) {
        QCOMPARE(firstReads, reads); // everything held: no block derived
    } else {
        // The base blocks at both ends derived, a chunk of 1024 rows each.
        QVERIFY(firstReads >= 2 * BlockPyramid::kChunkBlocks * BlockPyramid::kBlock);
    }
    std::mt19937 rng(11);
    std::uniform_int_distribution<std::size_t> pick(0, values.size() - 1);
    std::uniform_int_distribution<std::size_t> shortLength(1, 5000);
    for (int trial = 0; trial < 400; ++trial) {
        std::size_t a = pick(rng);
        std::size_t b = pick(rng);
        if (trial % 2 == 1) { // short ranges, where the base blocks matter most
            b = std::min(values.size(), a + shortLength(rng));
        }
        if (a > b) {
            std::swap(a, b);
        }
        if (a == b) {
            b = a + 1;
        }
        const auto [lo, hi] = pyramid.range(a, b, rowAt);
        const auto [mn, mx] = std::minmax_element(values.begin() + static_cast<std::ptrdiff_t>(a),
                                                  values.begin() + static_cast<std::ptrdiff_t>(b));
        if (lo != *mn || hi != *mx) {
            QFAIL(qPrintable(QStringLiteral("rows [%1, %2): %3..%4, scan %5..%6")
                                 .arg(a)
                                 .arg(b)
                                 .arg(lo)
                                 .arg(hi)
                                 .arg(*mn)
                                 .arg(*mx)));
        }
    }
}

// Bounded, 4 Mi more rows add the coarse levels' 0.017 bytes a row, not the base level's 0.25;
// unbounded they add the base level.
void TestBlockPyramid::memoryGrowsByTheCoarseLevelsAlone() {
    const std::vector<double> values = randomSeries(std::size_t{8} << 20, 5);
    const std::vector<double> half(values.begin(),
                                   values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2));
    for (const bool bounded : {true, false}) {
        BlockPyramid a;
        a.setBounded(bounded);
        a.append(half.data(), half.size());
        BlockPyramid b;
        b.setBounded(bounded);
        b.append(values.data(), values.size());
        const double perRow = static_cast<double>(b.memoryBytes() - a.memoryBytes()) /
                              static_cast<double>(values.size() - half.size());
        if (bounded) {
            QVERIFY2(perRow < 0.02, qPrintable(QString::number(perRow)));
        } else {
            QVERIFY2(perRow > 0.25, qPrintable(QString::number(perRow)));
        }
    }
}

QTEST_APPLESS_MAIN(TestBlockPyramid)
#include "tst_block_pyramid.moc"
