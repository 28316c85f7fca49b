#pragma once

#include "analysis/DataSet.h"
#include "display/BlockPyramid.h"
#include "display/ChunkedVector.h"
#include "protocol/Sample.h"
#include "protocol/ScaleFactors.h"
#include "store/SampleStore.h"

#include <QVector>

#include <qcustomplot.h>

#include <array>
#include <cstddef>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace imutester::ui {

// What the time-series plots draw, on the GUI thread. The rows live where they are: in the
// session's store (live, or a file imported into a store) or, for a small in-memory data set,
// in its vectors; this object keeps only a bounded min/max pyramid per channel (blocks of 1024
// rows and up, blocks of 64 for the newest rows, older ones derived again from the rows when
// drawn: display::BlockPyramid) and the time of every 1024th row, so memory grows by about 0.18
// bytes a row for ten channels (issue 24: 0.6 MiB an hour at 1 kHz) and any zoom of any length
// of history draws from the pixels, not the rows. Values are the stored
// ones (raw counts from the board); scale turns them into physical units.
class TimeSeriesBuffer {
public:
    struct Column {
        std::string name;
        std::string unit; // physical unit
        noise::Sensor sensor = noise::Sensor::Other;
        double scale = 1.0; // physical value per stored value
        // Where the values are: a store column, |B| of three store columns, or a vector.
        int storeColumn = -1;
        std::array<int, 3> magnitudeOf{-1, -1, -1};
        std::shared_ptr<const std::vector<double>> values;
        display::BlockPyramid pyramid;
    };

    // Columns ax..mz and |B| over the session's store (columns seq, t_us, ax..mz), with the
    // board's scale factors; call update() on every display tick.
    void resetForBoard(std::shared_ptr<const store::SampleStore> store,
                       const protocol::ScaleFactors& scale);
    // The channels of a loaded file (time from the sample rate): in its store when it has one,
    // else in the data set's vectors. A store column's pyramid comes from the store's derived
    // cache when precomputeExtremes (or an earlier opening) left it there.
    void resetFromDataSet(const analysis::DataSet& data);
    // Computes and keeps in the store's derived cache the block extremes of the given columns
    // (sets of three: |B| of those columns; {k, -1, -1}: column k), on up to `threads` threads:
    // the slow part of showing a big file, done by the loading worker, not the GUI thread.
    static void precomputeExtremes(const store::SampleStore& store,
                                   const std::vector<std::array<int, 3>>& columns,
                                   unsigned threads);
    void clear();
    // The board's scale factors, once its banner told them.
    void setBoardScale(const protocol::ScaleFactors& scale);

    // Takes the rows the store published since the last call; returns how many.
    std::size_t update();

    [[nodiscard]] std::size_t size() const noexcept { return rows_; }
    [[nodiscard]] const std::vector<Column>& columns() const noexcept { return columns_; }
    [[nodiscard]] int columnIndex(const std::string& name) const noexcept;
    [[nodiscard]] double lastTime() const noexcept { return rows_ == 0 ? 0.0 : timeAt(rows_ - 1); }
    // Seconds since the first row, of row i < size().
    [[nodiscard]] double timeAt(std::size_t i) const;
    // The stored value of a column at row i < size() (times scale for physical units).
    [[nodiscard]] double valueAt(int column, std::size_t i) const;
    // The store behind the rows, when there is one (the device sequence is its "seq" column).
    [[nodiscard]] const std::shared_ptr<const store::SampleStore>& store() const noexcept {
        return store_;
    }
    // The device sequence numbers of rows [0, size()) from the store's "seq" column (empty
    // without one): a copy, for checks that no row was lost.
    [[nodiscard]] std::vector<std::uint64_t> sequence() const;
    // Bytes this object holds in memory (pyramids and the time index).
    [[nodiscard]] std::size_t memoryBytes() const noexcept;

    // Index range of the rows with tBegin <= time < tEnd (time ascending).
    [[nodiscard]] std::pair<std::size_t, std::size_t> indexRange(double tBegin, double tEnd) const;
    // Per-pixel min/max decimation of a column over [tBegin, tEnd] into about `pixels` buckets:
    // two points (min, max) per bucket, or the samples themselves when there are fewer than two
    // per bucket. factor multiplies the values (1 for raw, scale for physical). Buckets wider
    // than 16 blocks of the pyramid start and end on block boundaries (less than 1/32 of a
    // bucket away from equal time spans: invisible), so they come from the pyramid alone; those
    // wider than 16 blocks of 1024 on boundaries of 1024, which need no base block derived.
    void decimate(int column, double tBegin, double tEnd, int pixels, double factor,
                  QVector<QCPGraphData>& out) const;
    // The extremes of a column over rows [begin, end), exact (for tests and readouts).
    [[nodiscard]] std::pair<double, double> extremes(int column, std::size_t begin,
                                                     std::size_t end) const;

private:
    void addColumn(std::string name, std::string unit, noise::Sensor sensor, double scale);
    [[nodiscard]] std::size_t rowAtOrAfter(double t, std::size_t from, std::size_t to) const;
    [[nodiscard]] std::size_t availableRows() const;

    std::shared_ptr<const store::SampleStore> store_;
    std::vector<Column> columns_;
    std::size_t rows_ = 0;
    // Time: from the store's t_us column (live), or row / rate (files).
    int timeColumn_ = -1;
    double rateHz_ = 0.0;
    double t0Us_ = 0.0;
    display::ChunkedVector<double> blockTime_;     // time of rows 0, 64, 128, ... taken so far
    mutable std::vector<store::ColumnView> views_; // per store column, for random access
    std::vector<double> scratch_;                  // one column of new rows in update()
    std::vector<double> scratch2_;
    std::vector<double> scratch3_;
    // Bucket boundaries of the last decimation, shared by every column of one redraw.
    struct Buckets {
        double tBegin = 0.0;
        double tEnd = 0.0;
        int pixels = 0;
        std::size_t rows = 0;
        std::vector<std::size_t> bounds;
        bool snapped = false;
    };
    mutable Buckets buckets_;
};

} // namespace imutester::ui
