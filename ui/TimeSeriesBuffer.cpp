#include "TimeSeriesBuffer.h"

#include <qcustomplot.h>

#include "allan/LargePageAllocator.h"
#include "io/ParallelFor.h"
#include "store/Derived.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <optional>
#include <string>

namespace imutester::ui {
namespace {

constexpr std::size_t kBlock = display::BlockPyramid::kBlock;
// The time index keeps the time of every 1024th row (issue 24: 8 bytes per 1024 rows, not 64);
// a time is found within its 1024 rows by a binary search in the store's t_us column.
constexpr std::size_t kTimeStride = kBlock * display::BlockPyramid::kFanOut;
constexpr std::size_t kUpdateRows = 65536; // rows read from the store at once in update()
using Extremes = std::pair<double, double>;
// In large pages, not zeroed: a 30-million-row column's blocks are 7.5 MB, read straight in.
using ExtremesVector = std::vector<Extremes, allan::LargePageAllocator<Extremes>>;

// The derived-cache key of a column's (or of |B|'s) block extremes.
std::string extremesKey(const std::array<int, 3>& columns) {
    std::string key = "extremes 1 " + std::to_string(columns[0]);
    if (columns[1] >= 0) {
        key += " |B| " + std::to_string(columns[1]) + " " + std::to_string(columns[2]);
    }
    return key;
}

// The extremes of every complete block of 64 rows of a store column, or of |B| of three, from
// the derived cache, else computed from the rows (and then kept in the cache).
ExtremesVector storeExtremes(const store::SampleStore& store, const std::array<int, 3>& columns) {
    const std::size_t rows = store.rows();
    const std::size_t blocks = rows / kBlock;
    const std::string key = extremesKey(columns);
    ExtremesVector out(blocks);
    if (store::readDerivedInto(store, key, static_cast<void*>(out.data()),
                               blocks * sizeof(Extremes))) {
        return out;
    }
    out.clear();
    out.reserve(blocks);
    constexpr std::size_t kSlice = kBlock * 16384; // 1 Mi rows at a time
    std::vector<double> a;
    std::vector<double> b;
    std::vector<double> c;
    for (std::size_t begin = 0; begin < blocks * kBlock; begin += kSlice) {
        const std::size_t n = std::min(kSlice, blocks * kBlock - begin);
        a.resize(n);
        store.read(static_cast<std::size_t>(columns[0]), begin, std::span<double>(a));
        if (columns[1] >= 0) {
            b.resize(n);
            c.resize(n);
            store.read(static_cast<std::size_t>(columns[1]), begin, std::span<double>(b));
            store.read(static_cast<std::size_t>(columns[2]), begin, std::span<double>(c));
            for (std::size_t i = 0; i < n; ++i) {
                a[i] = std::sqrt(a[i] * a[i] + b[i] * b[i] + c[i] * c[i]);
            }
        }
        display::BlockPyramid::blockExtremes(a.data(), n, out);
    }
    (void)store::writeDerived(
        store, key,
        std::string_view(reinterpret_cast<const char*>(out.data()), out.size() * sizeof(Extremes)));
    return out;
}

} // namespace

void TimeSeriesBuffer::precomputeExtremes(const store::SampleStore& store,
                                          const std::vector<std::array<int, 3>>& columns,
                                          unsigned threads) {
    io::parallelFor(columns.size(), threads, [&](std::size_t i) {
        try {
            (void)storeExtremes(store, columns[i]);
        } catch (const std::exception&) {
            // A column that cannot be read now fails again, with its message, when shown.
        }
    });
}

void TimeSeriesBuffer::addColumn(std::string name, std::string unit, noise::Sensor sensor,
                                 double scale) {
    Column c;
    c.name = std::move(name);
    c.unit = std::move(unit);
    c.sensor = sensor;
    c.scale = scale;
    // Issue 24: the base blocks of 64 only for the newest rows, older ones derived again from
    // the rows when a range drawn needs them: memory grows by the coarse levels alone.
    c.pyramid.setBounded(true);
    columns_.push_back(std::move(c));
}

void TimeSeriesBuffer::clear() {
    views_.clear();
    store_.reset();
    columns_.clear();
    rows_ = 0;
    timeColumn_ = -1;
    rateHz_ = 0.0;
    t0Us_ = 0.0;
    blockTime_.clear();
    buckets_ = {};
}

void TimeSeriesBuffer::resetForBoard(std::shared_ptr<const store::SampleStore> store,
                                     const protocol::ScaleFactors& scale) {
    clear();
    store_ = std::move(store);
    for (std::size_t k = 0; k < protocol::kAxisCount; ++k) {
        const std::string name(protocol::kAxisNames[k]);
        const noise::Sensor sensor = analysis::sensorOf(name);
        addColumn(name, analysis::physicalUnit(sensor), sensor,
                  analysis::countScale(sensor, scale));
        columns_.back().storeColumn = store_ ? store_->columnIndex(name) : -1;
    }
    addColumn("|B|", "gauss", noise::Sensor::Magnetometer, scale.magGaussPerLsb);
    if (store_) {
        columns_.back().magnitudeOf = {store_->columnIndex("mx"), store_->columnIndex("my"),
                                       store_->columnIndex("mz")};
        timeColumn_ = store_->columnIndex("t_us");
        for (std::size_t k = 0; k < store_->columns().size(); ++k) {
            views_.emplace_back(store_, k);
        }
    }
}

void TimeSeriesBuffer::setBoardScale(const protocol::ScaleFactors& scale) {
    for (Column& c : columns_) {
        c.scale = analysis::countScale(c.sensor, scale);
    }
}

void TimeSeriesBuffer::resetFromDataSet(const analysis::DataSet& data) {
    clear();
    rateHz_ = data.sampleRateHz;
    bool anyMag = false;
    for (const analysis::Channel& c : data.channels) {
        if (c.store && !store_) {
            store_ = c.store;
        }
    }
    if (store_) {
        for (std::size_t k = 0; k < store_->columns().size(); ++k) {
            views_.emplace_back(store_, k);
        }
    }
    for (const analysis::Channel& c : data.channels) {
        const bool inStore = c.store && c.store == store_ && c.column >= 0;
        addColumn(c.name, c.unit, c.sensor, inStore ? c.scale : 1.0);
        Column& col = columns_.back();
        if (inStore) {
            col.storeColumn = c.column;
        } else {
            col.values = c.values;
        }
        anyMag = anyMag || c.sensor == noise::Sensor::Magnetometer;
    }
    // |B| when the three magnetometer axes are there, of one kind (all in the store, same scale).
    const analysis::Channel* m[3] = {data.channel("mx"), data.channel("my"), data.channel("mz")};
    if (anyMag && m[0] != nullptr && m[1] != nullptr && m[2] != nullptr) {
        const bool inStore = m[0]->store && m[0]->store == store_ && m[1]->store == store_ &&
                             m[2]->store == store_ && m[0]->scale == m[1]->scale &&
                             m[0]->scale == m[2]->scale;
        if (inStore) {
            addColumn("|B|", m[0]->unit, noise::Sensor::Magnetometer, m[0]->scale);
            columns_.back().magnitudeOf = {m[0]->column, m[1]->column, m[2]->column};
        } else if (m[0]->values && m[1]->values && m[2]->values) {
            auto values = std::make_shared<std::vector<double>>(data.rows);
            for (std::size_t i = 0; i < data.rows; ++i) {
                const double x = (*m[0]->values)[i];
                const double y = (*m[1]->values)[i];
                const double z = (*m[2]->values)[i];
                (*values)[i] = std::sqrt(x * x + y * y + z * z);
            }
            addColumn("|B|", m[0]->unit, noise::Sensor::Magnetometer, 1.0);
            columns_.back().values = std::move(values);
        }
    }
    // A file's rows are all there: whole blocks from the store's extremes (cached beside it once
    // computed), the rest of the rows read.
    const std::size_t blocks = availableRows() / kBlock;
    ExtremesVector extremes;
    for (Column& c : columns_) {
        extremes.clear();
        if (c.values) {
            display::BlockPyramid::blockExtremes(c.values->data(), blocks * kBlock, extremes);
        } else if (c.storeColumn >= 0) {
            extremes = storeExtremes(*store_, {c.storeColumn, -1, -1});
        } else if (c.magnitudeOf[0] >= 0) {
            extremes = storeExtremes(*store_, c.magnitudeOf);
        }
        c.pyramid.appendBlocks(std::span<const Extremes>(extremes).first(blocks));
    }
    for (std::size_t i = 0; i < blocks * kBlock; i += kTimeStride) {
        blockTime_.push_back(static_cast<double>(i) / rateHz_);
    }
    rows_ = blocks * kBlock;
    while (true) {
        const std::size_t before = rows_;
        (void)update();
        if (rows_ == before) {
            break;
        }
    }
}

std::size_t TimeSeriesBuffer::availableRows() const {
    std::size_t available = 0;
    if (rateHz_ > 0.0) {
        // A file: every row is there from the start.
        available = std::numeric_limits<std::size_t>::max();
        for (const Column& c : columns_) {
            if (c.values) {
                available = std::min(available, c.values->size());
            } else if (store_) {
                available = std::min(available, store_->rows());
            }
        }
        if (available == std::numeric_limits<std::size_t>::max()) {
            available = 0;
        }
    } else if (store_) {
        available = store_->rows();
    }
    return available;
}

std::size_t TimeSeriesBuffer::update() {
    const std::size_t available = availableRows();
    if (available <= rows_ || columns_.empty()) {
        return 0;
    }
    const std::size_t begin = rows_;
    const std::size_t end = std::min(available, begin + kUpdateRows);
    const std::size_t n = end - begin;
    // Time index: one entry per kTimeStride rows.
    if (timeColumn_ >= 0) {
        scratch_.resize(n);
        store_->read(static_cast<std::size_t>(timeColumn_), begin, std::span<double>(scratch_));
        if (begin == 0) {
            t0Us_ = scratch_.front();
        }
        for (std::size_t i = (begin + kTimeStride - 1) / kTimeStride * kTimeStride; i < end;
             i += kTimeStride) {
            blockTime_.push_back((scratch_[i - begin] - t0Us_) * 1e-6);
        }
    } else {
        for (std::size_t i = (begin + kTimeStride - 1) / kTimeStride * kTimeStride; i < end;
             i += kTimeStride) {
            blockTime_.push_back(static_cast<double>(i) / rateHz_);
        }
    }
    for (Column& c : columns_) {
        if (c.values) {
            c.pyramid.append(c.values->data() + begin, n);
        } else if (c.storeColumn >= 0) {
            scratch_.resize(n);
            store_->read(static_cast<std::size_t>(c.storeColumn), begin,
                         std::span<double>(scratch_));
            c.pyramid.append(scratch_.data(), n);
        } else if (c.magnitudeOf[0] >= 0) {
            scratch_.resize(n);
            scratch2_.resize(n);
            scratch3_.resize(n);
            store_->read(static_cast<std::size_t>(c.magnitudeOf[0]), begin,
                         std::span<double>(scratch_));
            store_->read(static_cast<std::size_t>(c.magnitudeOf[1]), begin,
                         std::span<double>(scratch2_));
            store_->read(static_cast<std::size_t>(c.magnitudeOf[2]), begin,
                         std::span<double>(scratch3_));
            for (std::size_t i = 0; i < n; ++i) {
                scratch_[i] = std::sqrt(scratch_[i] * scratch_[i] + scratch2_[i] * scratch2_[i] +
                                        scratch3_[i] * scratch3_[i]);
            }
            c.pyramid.append(scratch_.data(), n);
        }
    }
    rows_ = end;
    // More than one block of reads may be waiting (a file, or a long stall): the caller loops.
    return n;
}

std::size_t TimeSeriesBuffer::memoryBytes() const noexcept {
    std::size_t bytes = sizeof(*this) + blockTime_.capacity() * sizeof(double);
    for (const Column& c : columns_) {
        bytes += c.pyramid.memoryBytes();
    }
    return bytes;
}

std::vector<std::uint64_t> TimeSeriesBuffer::sequence() const {
    std::vector<std::uint64_t> out;
    const int column = store_ ? store_->columnIndex("seq") : -1;
    if (column < 0 || rows_ == 0) {
        return out;
    }
    std::vector<std::int64_t> seq(rows_);
    store_->read(static_cast<std::size_t>(column), 0, std::span<std::int64_t>(seq));
    out.assign(seq.begin(), seq.end());
    return out;
}

int TimeSeriesBuffer::columnIndex(const std::string& name) const noexcept {
    for (std::size_t i = 0; i < columns_.size(); ++i) {
        if (columns_[i].name == name) {
            return static_cast<int>(i);
        }
    }
    return -1;
}

double TimeSeriesBuffer::timeAt(std::size_t i) const {
    if (timeColumn_ < 0) {
        return rateHz_ > 0.0 ? static_cast<double>(i) / rateHz_ : 0.0;
    }
    if (i % kTimeStride == 0 && i / kTimeStride < blockTime_.size()) {
        return blockTime_[i / kTimeStride];
    }
    return (views_[static_cast<std::size_t>(timeColumn_)].at(i) - t0Us_) * 1e-6;
}

double TimeSeriesBuffer::valueAt(int column, std::size_t i) const {
    const Column& c = columns_[static_cast<std::size_t>(column)];
    if (c.values) {
        return (*c.values)[i];
    }
    if (c.storeColumn >= 0) {
        return views_[static_cast<std::size_t>(c.storeColumn)].at(i);
    }
    const double x = views_[static_cast<std::size_t>(c.magnitudeOf[0])].at(i);
    const double y = views_[static_cast<std::size_t>(c.magnitudeOf[1])].at(i);
    const double z = views_[static_cast<std::size_t>(c.magnitudeOf[2])].at(i);
    return std::sqrt(x * x + y * y + z * z);
}

std::pair<double, double> TimeSeriesBuffer::extremes(int column, std::size_t begin,
                                                     std::size_t end) const {
    const Column& c = columns_[static_cast<std::size_t>(column)];
    return c.pyramid.range(begin, end, [&](std::size_t i) { return valueAt(column, i); });
}

// The first row in [from, to) with time >= t (to when none): the time index narrows it to one
// stride of 1024 rows, searched in the rows.
std::size_t TimeSeriesBuffer::rowAtOrAfter(double t, std::size_t from, std::size_t to) const {
    if (from >= to) {
        return to;
    }
    if (timeColumn_ < 0) {
        const double r = std::ceil(t * rateHz_ - 1e-9);
        if (!(r > static_cast<double>(from))) {
            return from;
        }
        return r >= static_cast<double>(to) ? to : static_cast<std::size_t>(r);
    }
    // Blocks whose first row is before t: the answer is in the last of them or right after.
    const std::size_t firstBlock = from / kTimeStride;
    const std::size_t lastBlock = std::min(blockTime_.size(), (to + kTimeStride - 1) / kTimeStride);
    std::size_t block = firstBlock; // the first block in [firstBlock, lastBlock) at or after t
    for (std::size_t end = lastBlock; block < end;) {
        const std::size_t mid = block + (end - block) / 2;
        if (blockTime_[mid] < t) {
            block = mid + 1;
        } else {
            end = mid;
        }
    }
    std::size_t lo = block == 0 ? 0 : (block - 1) * kTimeStride;
    std::size_t hi = std::min(to, block * kTimeStride + 1);
    lo = std::max(lo, from);
    // Binary search within [lo, hi) for the first time >= t.
    while (lo < hi) {
        const std::size_t mid = lo + (hi - lo) / 2;
        if (timeAt(mid) < t) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    return lo;
}

std::pair<std::size_t, std::size_t> TimeSeriesBuffer::indexRange(double tBegin, double tEnd) const {
    const std::size_t b = rowAtOrAfter(tBegin, 0, rows_);
    // upper bound of tEnd: first row with time > tEnd.
    std::size_t e =
        rowAtOrAfter(std::nextafter(tEnd, std::numeric_limits<double>::infinity()), b, rows_);
    return {b, e};
}

void TimeSeriesBuffer::decimate(int column, double tBegin, double tEnd, int pixels, double factor,
                                QVector<QCPGraphData>& out) const {
    out.clear();
    if (column < 0 || static_cast<std::size_t>(column) >= columns_.size() || pixels <= 0 ||
        rows_ == 0) {
        return;
    }
    const Column& c = columns_[static_cast<std::size_t>(column)];
    auto [begin, end] = indexRange(tBegin, tEnd);
    // One sample beyond each edge, so the line runs to the border of the plot.
    begin = begin > 0 ? begin - 1 : begin;
    end = std::min(end + 1, rows_);
    if (begin >= end) {
        return;
    }
    const std::size_t count = end - begin;
    const auto buckets = static_cast<std::size_t>(pixels);
    if (count <= 2 * buckets) {
        out.reserve(static_cast<int>(count));
        for (std::size_t i = begin; i < end; ++i) {
            out.append(QCPGraphData(timeAt(i), valueAt(column, i) * factor));
        }
        return;
    }
    out.reserve(static_cast<int>(2 * buckets));
    if (buckets_.tBegin != tBegin || buckets_.tEnd != tEnd || buckets_.pixels != pixels ||
        buckets_.rows != rows_) {
        // Equal time spans per pixel; the boundaries are found once for all the columns. Wide
        // buckets start on a block boundary, so that the pyramid alone answers them.
        buckets_ = {tBegin, tEnd, pixels, rows_, {}, count >= buckets * 16 * kBlock};
        std::vector<std::size_t>& bounds = buckets_.bounds;
        bounds.reserve(buckets + 1);
        bounds.push_back(begin);
        const double t0 = timeAt(begin);
        const double width = (timeAt(end - 1) - t0) / static_cast<double>(buckets);
        std::size_t i = begin;
        for (std::size_t b = 1; b < buckets; ++b) {
            i = rowAtOrAfter(t0 + width * static_cast<double>(b), i, end);
            if (buckets_.snapped) {
                // Buckets of 16 level-1 blocks or more snap to those: no base block (which a
                // bounded pyramid may have to derive from the rows) is needed for them.
                const std::size_t grain =
                    count >= buckets * 16 * kTimeStride ? kTimeStride : kBlock;
                const std::size_t snapped = (i + grain / 2) / grain * grain;
                i = std::clamp(snapped, bounds.back(), end);
            }
            bounds.push_back(i);
        }
        bounds.push_back(end);
    }
    const std::vector<std::size_t>& bounds = buckets_.bounds;
    const auto rowAt = [&](std::size_t i) { return valueAt(column, i); };
    bool first = true;
    double last = 0.0; // where the line left the previous column
    for (std::size_t b = 0; b + 1 < bounds.size(); ++b) {
        const std::size_t i = bounds[b];
        const std::size_t j = bounds[b + 1];
        if (j <= i) {
            continue;
        }
        const auto [lo, hi] = c.pyramid.range(i, j, rowAt);
        const double t = timeAt(i);
        // Each column is drawn from the extreme nearer to where the line left the previous one
        // (the first column: from its first value's side). The step between columns stays
        // short, so a column of noise is painted once, not up to three times: the raster of
        // dense traces is what a replot spends most of its time on.
        const bool hiFirst =
            first ? rowAt(i) > (lo + hi) / 2 : std::abs(hi - last) < std::abs(lo - last);
        first = false;
        if (hiFirst) {
            out.append(QCPGraphData(t, hi * factor));
            out.append(QCPGraphData(t, lo * factor));
            last = lo;
        } else {
            out.append(QCPGraphData(t, lo * factor));
            out.append(QCPGraphData(t, hi * factor));
            last = hi;
        }
    }
}

} // namespace imutester::ui
