#include "streaming/RunningDeviation.h"

#include "allan/PhaseSeries.h"

#include <algorithm>
#include <cmath>

namespace imutester::streaming {
namespace {

bool isModified(allan::Statistic s) noexcept {
    return s == allan::Statistic::Mdev || s == allan::Statistic::Tdev;
}
bool isHadamard(allan::Statistic s) noexcept {
    return s == allan::Statistic::Hdev || s == allan::Statistic::Ohdev;
}
// Non-overlapping estimators take one term every m samples.
bool isStrided(allan::Statistic s) noexcept {
    return s == allan::Statistic::Adev || s == allan::Statistic::Hdev;
}

constexpr std::size_t kCursorBlock = 1024; // values a cursor reads at once (8 KiB)

} // namespace

// Walks the column forward, carrying the phase at its position: x_p = sum_{k<p} (y_k - c).
class RunningDeviation::Cursor {
public:
    Cursor(const std::shared_ptr<const store::SampleStore>& store, std::size_t column,
           double offset)
        : values_(store, column, 0, kCursorBlock)
        , offset_(offset) {}

    // Moves to row p (p <= the rows taken so far), reading the samples in between.
    void advanceTo(std::size_t p) {
        while (position_ < p) {
            x_ += values_.next() - offset_;
            ++position_;
        }
    }
    [[nodiscard]] double x() const noexcept { return x_; }

private:
    store::ColumnCursor<double> values_;
    double offset_;
    double x_ = 0.0;
    std::size_t position_ = 0;
};

struct RunningDeviation::Factor {
    std::int64_t m = 0;
    double sum = 0.0;
    std::int64_t terms = 0;
    std::size_t next = 0; // the start index of the next term
    std::vector<Cursor> cursors;
    // MDEV/TDEV: the inner sum S_i of eq. (14) for the last term added, and how far its first
    // term (S_0, built sample by sample) has come.
    double inner = 0.0;
    std::size_t innerBuilt = 0;
};

RunningDeviation::RunningDeviation(allan::Statistic statistic, allan::AveragingGrid grid,
                                   double tau0, std::shared_ptr<const store::SampleStore> store,
                                   std::size_t column)
    : statistic_(statistic)
    , grid_(std::move(grid))
    , tau0_(tau0)
    , store_(std::move(store))
    , column_(column) {}

RunningDeviation::~RunningDeviation() = default;

void RunningDeviation::advanceTo(std::size_t rows) {
    rows = std::min(rows, store_->rows());
    if (rows > rows_ && !haveOffset_) {
        double first = 0.0;
        store_->read(column_, 0, std::span<double>(&first, 1));
        offset_ = std::round(first);
        haveOffset_ = true;
    }
    rows_ = std::max(rows_, rows);
}

std::size_t RunningDeviation::memoryBytes() const noexcept {
    std::size_t bytes = sizeof(*this);
    for (const auto& f : factors_) {
        bytes += sizeof(Factor) + f->cursors.size() * (sizeof(Cursor) + kCursorBlock * 8);
    }
    return bytes;
}

RunningDeviation::Factor& RunningDeviation::factor(std::int64_t m) {
    for (const auto& f : factors_) {
        if (f->m == m) {
            return *f;
        }
    }
    auto f = std::make_unique<Factor>();
    f->m = m;
    const std::size_t cursors = isModified(statistic_) || isHadamard(statistic_) ? 4 : 3;
    for (std::size_t j = 0; j < cursors; ++j) {
        f->cursors.emplace_back(store_, column_, offset_);
    }
    factors_.push_back(std::move(f));
    return *factors_.back();
}

void RunningDeviation::extend(Factor& f) {
    const auto m = static_cast<std::size_t>(f.m);
    std::vector<Cursor>& c = f.cursors;
    if (isModified(statistic_)) {
        // Term i needs x up to i + 3m - 1, so i + 3m <= rows + 1 (as SP 1065 eq. 14 sums).
        // S_0 = sum_{j<m} d2(j), d2(j) = x_{j+2m} - 2 x_{j+m} + x_j, with cursors 1..3 at
        // j, j + m, j + 2m; then S_{i+1} = S_i - d2(i) + d2(i + m) with cursors 0..3 at i,
        // i + m, i + 2m, i + 3m.
        while (f.innerBuilt < m && f.innerBuilt + 2 * m <= rows_) {
            const std::size_t j = f.innerBuilt;
            c[1].advanceTo(j);
            c[2].advanceTo(j + m);
            c[3].advanceTo(j + 2 * m);
            f.inner += c[3].x() - 2.0 * c[2].x() + c[1].x();
            ++f.innerBuilt;
        }
        if (f.innerBuilt < m) {
            return;
        }
        if (f.terms == 0) {
            f.sum = f.inner * f.inner;
            f.terms = 1;
            f.next = 1;
        }
        while (f.next + 3 * m <= rows_ + 1) {
            const std::size_t i = f.next - 1;
            c[0].advanceTo(i);
            c[1].advanceTo(i + m);
            c[2].advanceTo(i + 2 * m);
            c[3].advanceTo(i + 3 * m);
            const double out = c[2].x() - 2.0 * c[1].x() + c[0].x();
            const double in = c[3].x() - 2.0 * c[2].x() + c[1].x();
            f.inner += in - out;
            f.sum += f.inner * f.inner;
            ++f.terms;
            ++f.next;
        }
        return;
    }
    const std::size_t span = isHadamard(statistic_) ? 3 * m : 2 * m;
    const std::size_t stride = isStrided(statistic_) ? m : 1;
    while (f.next + span <= rows_) {
        const std::size_t i = f.next;
        for (std::size_t j = 0; j < c.size(); ++j) {
            c[j].advanceTo(i + j * m);
        }
        double d = 0.0;
        if (isHadamard(statistic_)) {
            d = c[3].x() - 3.0 * c[2].x() + 3.0 * c[1].x() - c[0].x();
        } else {
            d = c[2].x() - 2.0 * c[1].x() + c[0].x();
        }
        f.sum += d * d;
        ++f.terms;
        f.next = i + stride;
    }
}

std::vector<allan::VariancePoint> RunningDeviation::variances() {
    std::vector<allan::VariancePoint> out;
    if (rows_ < 2) {
        return out;
    }
    std::vector<std::int64_t> wanted;
    try {
        wanted = allan::averagingFactors(grid_, statistic_, rows_ + 1);
    } catch (const std::exception&) {
        return out; // too short for the grid yet
    }
    if (statistic_ == allan::Statistic::Totdev) {
        // Not incremental: eq. (25) reflects the series at both ends.
        const std::size_t n = std::min(rows_, kTotdevWindow);
        std::vector<double> rate(n);
        store_->read(column_, rows_ - n, std::span<double>(rate));
        const allan::PhaseSeries series = allan::PhaseSeries::fromRate(rate, tau0_);
        try {
            wanted = allan::averagingFactors(grid_, statistic_, n + 1);
        } catch (const std::exception&) {
            return out;
        }
        return allan::computeVariances(series, statistic_, wanted, 1);
    }
    for (const std::int64_t m : wanted) {
        Factor& f = factor(m);
        extend(f);
        if (f.terms == 0) {
            continue;
        }
        const auto md = static_cast<double>(m);
        const auto n = static_cast<double>(f.terms);
        double variance = 0.0;
        if (isModified(statistic_)) {
            variance = f.sum / (2.0 * md * md * md * md * n);
        } else if (isHadamard(statistic_)) {
            variance = f.sum / (6.0 * md * md * n);
        } else {
            variance = f.sum / (2.0 * md * md * n);
        }
        out.push_back({m, f.terms, variance});
    }
    return out;
}

allan::DeviationResult RunningDeviation::result() {
    allan::DeviationResult r;
    r.statistic = statistic_;
    r.data = allan::DataKind::Rate;
    r.tau0 = tau0_;
    r.samples = statistic_ == allan::Statistic::Totdev ? std::min(rows_, kTotdevWindow) : rows_;
    r.confidence = 0.0;
    for (const allan::VariancePoint& v : variances()) {
        allan::DeviationPoint p;
        p.m = v.m;
        p.n = v.n;
        p.tau = static_cast<double>(v.m) * tau0_;
        p.dev = std::sqrt(v.variance);
        if (statistic_ == allan::Statistic::Tdev) {
            p.dev *= p.tau / std::sqrt(3.0);
        }
        p.devLow = p.devHigh = p.dev;
        r.points.push_back(p);
    }
    return r;
}

} // namespace imutester::streaming
