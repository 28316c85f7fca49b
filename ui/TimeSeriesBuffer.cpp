#include "TimeSeriesBuffer.h"

#include <qcustomplot.h>

#include <algorithm>
#include <cmath>

namespace imutester::ui {

void TimeSeriesBuffer::addColumn(std::string name, std::string unit, Sensor sensor, double scale) {
    Column c;
    c.name = std::move(name);
    c.unit = std::move(unit);
    c.sensor = sensor;
    c.scale = scale;
    columns_.push_back(std::move(c));
}

void TimeSeriesBuffer::clear() {
    time_.clear();
    seq_.clear();
    columns_.clear();
    haveT0_ = false;
}

void TimeSeriesBuffer::resetForBoard(const protocol::ScaleFactors& scale) {
    clear();
    for (std::size_t k = 0; k < protocol::kAxisCount; ++k) {
        const std::string name(protocol::kAxisNames[k]);
        const Sensor sensor = sensorOf(name);
        addColumn(name, physicalUnit(sensor), sensor, countScale(sensor, scale));
    }
    addColumn("|B|", "gauss", Sensor::Magnetometer, scale.magGaussPerLsb);
}

void TimeSeriesBuffer::setBoardScale(const protocol::ScaleFactors& scale) {
    for (Column& c : columns_) {
        c.scale = countScale(c.sensor, scale);
    }
}

void TimeSeriesBuffer::resetFromDataSet(const DataSet& data) {
    clear();
    bool anyMag = false;
    for (const Channel& c : data.channels) {
        addColumn(c.name, c.unit, c.sensor, 1.0);
        Column& col = columns_.back();
        col.values.assign(c.values->begin(), c.values->end());
        col.pyramid.append(col.values);
        anyMag = anyMag || c.sensor == Sensor::Magnetometer;
    }
    time_.resize(data.rows);
    for (std::size_t i = 0; i < data.rows; ++i) {
        time_[i] = static_cast<double>(i) / data.sampleRateHz;
    }
    // |B| when the three magnetometer axes are there.
    const Channel* mx = data.channel("mx");
    const Channel* my = data.channel("my");
    const Channel* mz = data.channel("mz");
    if (anyMag && mx != nullptr && my != nullptr && mz != nullptr) {
        addColumn("|B|", mx->unit, Sensor::Magnetometer, 1.0);
        Column& col = columns_.back();
        col.values.resize(data.rows);
        for (std::size_t i = 0; i < data.rows; ++i) {
            col.values[i] = static_cast<float>(std::sqrt((*mx->values)[i] * (*mx->values)[i] +
                                                         (*my->values)[i] * (*my->values)[i] +
                                                         (*mz->values)[i] * (*mz->values)[i]));
        }
        col.pyramid.append(col.values);
    }
}

void TimeSeriesBuffer::append(std::span<const protocol::Sample> samples) {
    if (samples.empty() || columns_.size() < protocol::kAxisCount + 1) {
        return;
    }
    const std::size_t first = time_.size();
    if (!haveT0_) {
        t0Us_ = samples.front().tUs;
        haveT0_ = true;
    }
    for (const protocol::Sample& s : samples) {
        time_.push_back(static_cast<double>(s.tUs - t0Us_) * 1e-6);
        seq_.push_back(s.seq);
        for (std::size_t k = 0; k < protocol::kAxisCount; ++k) {
            columns_[k].values.push_back(static_cast<float>(s.axes[k]));
        }
        columns_[protocol::kAxisCount].values.push_back(static_cast<float>(
            std::sqrt(s.axes[6] * s.axes[6] + s.axes[7] * s.axes[7] + s.axes[8] * s.axes[8])));
    }
    for (Column& c : columns_) {
        c.pyramid.append(std::span<const float>(c.values).subspan(first));
    }
}

int TimeSeriesBuffer::columnIndex(const std::string& name) const noexcept {
    for (std::size_t i = 0; i < columns_.size(); ++i) {
        if (columns_[i].name == name) {
            return static_cast<int>(i);
        }
    }
    return -1;
}

std::pair<std::size_t, std::size_t> TimeSeriesBuffer::indexRange(double tBegin,
                                                                 double tEnd) const noexcept {
    const auto b = std::lower_bound(time_.begin(), time_.end(), tBegin);
    const auto e = std::upper_bound(b, time_.end(), tEnd);
    return {static_cast<std::size_t>(b - time_.begin()),
            static_cast<std::size_t>(e - time_.begin())};
}

void TimeSeriesBuffer::decimate(int column, double tBegin, double tEnd, int pixels, double factor,
                                QVector<QCPGraphData>& out) const {
    out.clear();
    if (column < 0 || static_cast<std::size_t>(column) >= columns_.size() || pixels <= 0) {
        return;
    }
    const Column& c = columns_[static_cast<std::size_t>(column)];
    auto [begin, end] = indexRange(tBegin, tEnd);
    // One sample beyond each edge, so the line runs to the border of the plot.
    begin = begin > 0 ? begin - 1 : begin;
    end = std::min(end + 1, time_.size());
    if (begin >= end) {
        return;
    }
    const std::size_t count = end - begin;
    const auto buckets = static_cast<std::size_t>(pixels);
    if (count <= 2 * buckets) {
        out.reserve(static_cast<int>(count));
        for (std::size_t i = begin; i < end; ++i) {
            out.append(QCPGraphData(time_[i], c.values[i] * factor));
        }
        return;
    }
    out.reserve(static_cast<int>(2 * buckets));
    if (buckets_.tBegin != tBegin || buckets_.tEnd != tEnd || buckets_.pixels != pixels ||
        buckets_.rows != time_.size()) {
        // Equal time spans per pixel; the boundaries are found once for all the columns.
        buckets_ = {tBegin, tEnd, pixels, time_.size(), {}};
        buckets_.bounds.reserve(buckets + 1);
        buckets_.bounds.push_back(begin);
        const double t0 = time_[begin];
        const double width = (time_[end - 1] - t0) / static_cast<double>(buckets);
        std::size_t i = begin;
        for (std::size_t b = 1; b < buckets; ++b) {
            const double bucketEnd = t0 + width * static_cast<double>(b);
            i = static_cast<std::size_t>(
                std::upper_bound(time_.begin() + static_cast<std::ptrdiff_t>(i),
                                 time_.begin() + static_cast<std::ptrdiff_t>(end), bucketEnd) -
                time_.begin());
            buckets_.bounds.push_back(i);
        }
        buckets_.bounds.push_back(end);
    }
    const std::vector<std::size_t>& bounds = buckets_.bounds;
    bool first = true;
    double last = 0.0; // where the line left the previous column
    for (std::size_t b = 0; b + 1 < bounds.size(); ++b) {
        const std::size_t i = bounds[b];
        const std::size_t j = bounds[b + 1];
        if (j <= i) {
            continue;
        }
        const auto [lo, hi] = c.pyramid.range(c.values, i, j);
        const double t = time_[i];
        // Each column is drawn from the extreme nearer to where the line left the previous one
        // (the first column: from its first value's side). The step between columns stays
        // short, so a column of noise is painted once, not up to three times: the raster of
        // dense traces is what a replot spends most of its time on.
        const bool hiFirst =
            first ? c.values[i] > (lo + hi) / 2 : std::abs(hi - last) < std::abs(lo - last);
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
