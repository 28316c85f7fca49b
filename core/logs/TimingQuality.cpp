#include "logs/TimingQuality.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace imutester::logs {
namespace {

std::string counted(std::size_t n, const char* one, const char* many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
}

std::string number(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.6g", v);
    return buffer;
}

} // namespace

bool TimingQuality::equidistant() const noexcept {
    return outOfOrder == 0 && duplicates == 0 && gaps == 0 && jitterRmsS <= 0.01 * medianIntervalS;
}

TimingQuality analyseTiming(std::span<const double> timesS) {
    TimingQuality q;
    q.samples = timesS.size();
    for (int k = 0; k <= 30; ++k) {
        q.histogramCentres.push_back(0.1 * k);
    }
    q.histogram.assign(31, 0);
    if (timesS.size() < 2) {
        return q;
    }
    for (std::size_t k = 1; k < timesS.size(); ++k) {
        if (timesS[k] < timesS[k - 1]) {
            ++q.outOfOrder;
        }
    }
    std::vector<double> sorted(timesS.begin(), timesS.end());
    if (q.outOfOrder > 0) {
        std::stable_sort(sorted.begin(), sorted.end());
    }
    std::vector<double> steps;
    steps.reserve(sorted.size() - 1);
    for (std::size_t k = 1; k < sorted.size(); ++k) {
        const double d = sorted[k] - sorted[k - 1];
        if (d > 0.0) {
            steps.push_back(d);
        }
    }
    q.meanIntervalS = (sorted.back() - sorted.front()) / static_cast<double>(sorted.size() - 1);
    if (steps.empty()) {
        q.duplicates = sorted.size() - 1;
        q.actions.push_back("every timestamp is the same: no rate can be measured");
        return q;
    }
    std::vector<double> tmp = steps;
    std::nth_element(tmp.begin(), tmp.begin() + static_cast<long>(tmp.size() / 2), tmp.end());
    // Log timestamps are whole nanoseconds; differences of their values in seconds carry
    // rounding of ~1e-15 s, which would show in the rate's last digits.
    q.medianIntervalS = tmp[tmp.size() / 2] >= 1e-6 ? std::round(tmp[tmp.size() / 2] * 1e9) / 1e9
                                                    : tmp[tmp.size() / 2];
    q.rateHz = 1.0 / q.medianIntervalS;
    double sum2 = 0.0;
    std::size_t normal = 0;
    for (std::size_t k = 1; k < sorted.size(); ++k) {
        const double d = sorted[k] - sorted[k - 1];
        const double ratio = d / q.medianIntervalS;
        q.histogram[static_cast<std::size_t>(std::min(30.0, std::round(ratio * 10.0)))]++;
        if (d == 0.0) {
            ++q.duplicates;
            continue;
        }
        if (ratio > 1.5) {
            ++q.gaps;
            q.longestGapS = std::max(q.longestGapS, d);
            const double missing = std::round(ratio) - 1.0;
            q.missingSamples += missing;
            if (q.gapList.size() < 100) {
                q.gapList.push_back({k, sorted[k - 1], d, missing});
            }
            continue;
        }
        if (ratio < 0.5) {
            ++q.bursts;
        }
        const double e = d - q.medianIntervalS;
        sum2 += e * e;
        q.jitterMaxS = std::max(q.jitterMaxS, std::fabs(e));
        ++normal;
    }
    q.jitterRmsS = normal > 0 ? std::sqrt(sum2 / static_cast<double>(normal)) : 0.0;
    if (q.outOfOrder > 0) {
        q.actions.push_back(counted(q.outOfOrder, "sample", "samples") +
                            " out of order: the samples are sorted by timestamp");
    }
    if (q.duplicates > 0) {
        q.actions.push_back(counted(q.duplicates, "duplicated timestamp", "duplicated timestamps") +
                            ": the later sample of each is dropped");
    }
    if (q.gaps > 0) {
        q.actions.push_back(counted(q.gaps, "gap", "gaps") + " (longest " + number(q.longestGapS) +
                            " s, about " + number(q.missingSamples) +
                            " samples missing): marked, not filled; the Allan analysis "
                            "treats the samples on both sides as consecutive");
    }
    if (q.bursts > 0) {
        q.actions.push_back(counted(q.bursts, "interval", "intervals") +
                            " shorter than half the nominal one (bursts): kept");
    }
    if (q.jitterRmsS > 0.01 * q.medianIntervalS) {
        q.actions.push_back("jitter " + number(q.jitterRmsS / q.medianIntervalS * 100.0) +
                            " % RMS of the interval: the analysis assumes tau0 = the median "
                            "interval " +
                            number(q.medianIntervalS) + " s");
    }
    return q;
}

TimingQuality analyseTable(const LogTable& table) {
    TimingQuality q = analyseTiming(table.time);
    for (const LogGap& g : table.gaps) {
        ++q.gaps;
        q.longestGapS = std::max(q.longestGapS, g.durationS);
        q.actions.push_back(g.reason + " at " + number(g.atS) + " s: marked as a gap");
    }
    return q;
}

TimingQuality repairTiming(LogTable& table) {
    const TimingQuality q = analyseTable(table);
    if (q.outOfOrder == 0 && q.duplicates == 0) {
        return q;
    }
    std::vector<std::size_t> order(table.time.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return table.time[a] < table.time[b]; });
    std::vector<std::size_t> kept;
    kept.reserve(order.size());
    for (const std::size_t k : order) {
        if (!kept.empty() && table.time[k] == table.time[kept.back()]) {
            continue;
        }
        kept.push_back(k);
    }
    auto apply = [&](std::vector<double>& v) {
        std::vector<double> out;
        out.reserve(kept.size());
        for (const std::size_t k : kept) {
            out.push_back(v[k]);
        }
        v = std::move(out);
    };
    apply(table.time);
    for (std::vector<double>& c : table.columns) {
        apply(c);
    }
    const double shift = table.time.front();
    for (double& t : table.time) {
        t -= shift;
    }
    const double shiftNs = std::min(std::max(shift * 1e9, -9e18), 9e18);
    if (__builtin_add_overflow(table.originNs, static_cast<std::int64_t>(shiftNs),
                               &table.originNs)) {
        table.originNs = 0; // only a damaged log's times get here
    }
    return q;
}

} // namespace imutester::logs
