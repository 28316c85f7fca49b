#pragma once

#include "allan/AveragingGrid.h"
#include "allan/Deviation.h"
#include "allan/Statistic.h"
#include "store/SampleStore.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace imutester::streaming {

// A stability statistic of rate samples that arrive while a recording runs, kept up to date at
// a cost proportional to the new samples. The samples live in a store column (the history on
// disk); nothing here grows with the history. Each averaging factor m keeps the running sum of
// its squared terms and a few cursors that walk the column at i, i + m, i + 2m (and i + 3m),
// each carrying the phase x at its row (x_{k+1} = x_k + y_k - c), so a refresh adds only the
// terms the new samples complete, reading each sample once per cursor. MDEV and TDEV keep the
// inner sum of SP 1065 eq. (14) running as well (one term in, one out per step), so they cost
// per sample what OADEV costs. The sums are those of SP 1065 eqs. (7), (11), (14), (17) and
// (18): the result equals allan::computeDeviation on the same samples up to rounding (exactly,
// for integer counts, in the phase and the differences). TOTDEV (eq. 25 reflects the whole
// series) is recomputed over the most recent kTotdevWindow samples.
// Not thread-safe: one owner (the analysis worker).
class RunningDeviation {
public:
    // TOTDEV is recomputed from scratch at each result(): over at most this many samples.
    static constexpr std::size_t kTotdevWindow = std::size_t{1} << 21;

    RunningDeviation(allan::Statistic statistic, allan::AveragingGrid grid, double tau0,
                     std::shared_ptr<const store::SampleStore> store, std::size_t column);
    ~RunningDeviation();
    RunningDeviation(const RunningDeviation&) = delete;
    RunningDeviation& operator=(const RunningDeviation&) = delete;

    // Takes the column's rows [0, rows) into account (rows <= the store's rows()).
    void advanceTo(std::size_t rows);
    // The points at every factor of the grid that fits the samples so far, without confidence
    // intervals (devLow = devHigh = dev, edf 0); allan::addConfidence adds them cheaply.
    [[nodiscard]] allan::DeviationResult result();
    // The bare variances at the same factors (what the noise fit takes).
    [[nodiscard]] std::vector<allan::VariancePoint> variances();

    [[nodiscard]] std::size_t samples() const noexcept { return rows_; }
    [[nodiscard]] allan::Statistic statistic() const noexcept { return statistic_; }
    [[nodiscard]] double tau0() const noexcept { return tau0_; }
    // Bytes this object holds (cursor buffers and sums): does not grow with the history.
    [[nodiscard]] std::size_t memoryBytes() const noexcept;

private:
    class Cursor;
    struct Factor;
    void extend(Factor& f);
    Factor& factor(std::int64_t m);

    allan::Statistic statistic_;
    allan::AveragingGrid grid_;
    double tau0_;
    std::shared_ptr<const store::SampleStore> store_;
    std::size_t column_;
    std::size_t rows_ = 0;
    double offset_ = 0.0; // subtracted from every rate sample (the first one): keeps x small
    bool haveOffset_ = false;
    std::vector<std::unique_ptr<Factor>> factors_;
};

} // namespace imutester::streaming
