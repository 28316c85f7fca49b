#include "logs/TimingQuality.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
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

// The median of positive intervals, to the nanosecond.
double medianOf(std::vector<double> steps) {
    std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2),
                     steps.end());
    const double median = steps[steps.size() / 2];
    // Log timestamps are whole nanoseconds; differences of their values in seconds carry
    // rounding of ~1e-15 s, which would show in the rate's last digits.
    return median >= 1e-6 ? std::round(median * 1e9) / 1e9 : median;
}

// The positive intervals of sorted timestamps.
std::vector<double> positiveSteps(std::span<const double> sorted) {
    std::vector<double> steps;
    steps.reserve(sorted.size() > 0 ? sorted.size() - 1 : 0);
    for (std::size_t k = 1; k < sorted.size(); ++k) {
        const double d = sorted[k] - sorted[k - 1];
        if (d > 0.0) {
            steps.push_back(d);
        }
    }
    return steps;
}

// What the app does about each problem of q, one line each (TimingQuality::actions).
void describeActions(TimingQuality& q) {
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
    if (q.jitterMatters()) {
        q.actions.push_back("jitter " + number(q.jitterRmsS / q.medianIntervalS * 100.0) +
                            " % RMS of the interval, which changes the first Allan points by " +
                            number(q.jitterAllanChange * 100.0) +
                            " %: the analysis assumes tau0 = the median interval " +
                            number(q.medianIntervalS) + " s");
    }
}

} // namespace

bool TimingQuality::jitterMatters() const noexcept {
    return jitterAllanChange >= 0.01;
}

bool TimingQuality::equidistant() const noexcept {
    return outOfOrder == 0 && duplicates == 0 && gaps == 0 && !jitterMatters();
}

double jitterAllanChange(std::span<const double> sortedS, double tau0) {
    const std::size_t n = std::min<std::size_t>(sortedS.size(), (std::size_t{1} << 17) + 1);
    if (n < 64 || !(tau0 > 0.0)) {
        return 0.0;
    }
    // A reference white rate noise (a fixed LCG, uniform: its variance does not matter), the
    // noise that rules the first points of an IMU's plot. Its phase two ways: tau0 per sample
    // (what the analysis assumes) and the sample's own interval (what the timestamps say).
    std::vector<double> nominal(n, 0.0);
    std::vector<double> timed(n, 0.0);
    std::uint64_t state = 0x9E3779B97F4A7C15ULL;
    for (std::size_t k = 1; k < n; ++k) {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        const double y = static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5;
        const double d = sortedS[k] - sortedS[k - 1];
        const double dt = d > 0.0 && d <= 1.5 * tau0 ? d : tau0;
        nominal[k] = nominal[k - 1] + y * tau0;
        timed[k] = timed[k - 1] + y * dt;
    }
    // Overlapping Allan variance from phase (SP 1065 eq. 11); the common 1/(2 tau^2) cancels.
    auto oavar = [n](const std::vector<double>& x, std::size_t m) {
        double sum = 0.0;
        for (std::size_t i = 0; i + 2 * m < n; ++i) {
            const double e = x[i + 2 * m] - 2.0 * x[i + m] + x[i];
            sum += e * e;
        }
        return sum;
    };
    double change = 0.0;
    for (const std::size_t m : {1, 2, 4}) {
        const double a = oavar(nominal, m);
        if (a > 0.0) {
            change = std::max(change, std::fabs(std::sqrt(oavar(timed, m) / a) - 1.0));
        }
    }
    return change;
}

double nominalIntervalS(std::span<const double> timesS) {
    std::vector<double> sorted(timesS.begin(), timesS.end());
    if (!std::is_sorted(sorted.begin(), sorted.end())) {
        std::stable_sort(sorted.begin(), sorted.end());
    }
    std::vector<double> steps = positiveSteps(sorted);
    return steps.empty() ? 0.0 : medianOf(std::move(steps));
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
    std::vector<double> steps = positiveSteps(sorted);
    q.meanIntervalS = (sorted.back() - sorted.front()) / static_cast<double>(sorted.size() - 1);
    if (steps.empty()) {
        q.duplicates = sorted.size() - 1;
        q.actions.push_back("every timestamp is the same: no rate can be measured");
        return q;
    }
    q.medianIntervalS = medianOf(std::move(steps));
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
    q.jitterAllanChange = jitterAllanChange(sorted, q.medianIntervalS);
    describeActions(q);
    return q;
}

TimingQuality analyseTable(const LogTable& table) {
    TimingQuality q = analyseTiming(table.time);
    // A dropout the log reports is one gap with the stretch its timestamps skip there, not a
    // second one (issue 23: "2 gaps", then "1 gap" and the dropout); one where the timestamps
    // run on is a gap of its own.
    std::vector<std::string> dropouts;
    for (const LogGap& g : table.gaps) {
        const double slack = q.medianIntervalS;
        const auto same = std::find_if(q.gapList.begin(), q.gapList.end(), [&](const TimingGap& t) {
            return g.atS >= t.atS - slack && g.atS <= t.atS + t.durationS + slack;
        });
        if (same == q.gapList.end()) {
            ++q.gaps;
            q.longestGapS = std::max(q.longestGapS, g.durationS);
            dropouts.push_back(g.reason + " at " + number(g.atS) + " s: marked as a gap");
        } else {
            dropouts.push_back(g.reason + " at " + number(g.atS) +
                               " s: the gap of the timestamps there");
        }
    }
    if (q.medianIntervalS > 0.0) { // else the one line that no rate can be measured stays
        q.actions.clear();
        describeActions(q);
    }
    q.actions.insert(q.actions.end(), dropouts.begin(), dropouts.end());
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
