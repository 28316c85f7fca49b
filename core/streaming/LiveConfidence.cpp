#include "streaming/LiveConfidence.h"

#include "allan/Confidence.h"

#include <algorithm>
#include <cmath>

namespace imutester::streaming {

void identifyFromSlopes(allan::DeviationResult& result) {
    std::vector<allan::DeviationPoint>& p = result.points;
    const allan::Statistic s = result.statistic;
    const bool hadamard = s == allan::Statistic::Hdev || s == allan::Statistic::Ohdev;
    const bool modified = s == allan::Statistic::Mdev || s == allan::Statistic::Tdev;
    for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.size() < 2) {
            p[i].alpha = 0; // one point: white FM, the sensors' usual floor
            continue;
        }
        const std::size_t a = i == 0 ? 0 : i - 1;
        const std::size_t b = i + 1 < p.size() ? i + 1 : i;
        if (!(p[a].dev > 0.0) || !(p[b].dev > 0.0) || p[a].tau == p[b].tau) {
            p[i].alpha = 0;
            continue;
        }
        // mu: the slope of the variance, twice that of the deviation.
        double mu = 2.0 * std::log(p[b].dev / p[a].dev) / std::log(p[b].tau / p[a].tau);
        if (s == allan::Statistic::Tdev) {
            mu -= 2.0; // TDEV^2 = tau^2 MVAR / 3
        }
        int alpha = static_cast<int>(std::lround(-mu - 1.0));
        if (hadamard) {
            alpha = std::clamp(alpha, -4, 1);
        } else if (modified) {
            alpha = std::clamp(alpha, -2, 2);
        } else {
            alpha = std::clamp(alpha, -2, 1);
        }
        p[i].alpha = alpha;
    }
}

void addConfidence(allan::DeviationResult& result, double confidence, std::size_t phasePoints) {
    result.confidence = confidence;
    if (!(confidence > 0.0)) {
        return;
    }
    identifyFromSlopes(result);
    for (allan::DeviationPoint& p : result.points) {
        p.edf = allan::equivalentDegreesOfFreedom(result.statistic, p.alpha, p.m, phasePoints);
        if (!(p.edf > 0.0) || !std::isfinite(p.edf)) {
            p.devLow = p.devHigh = p.dev;
            p.edf = 0.0;
            continue;
        }
        const allan::ConfidenceInterval ci = allan::deviationInterval(p.dev, p.edf, confidence);
        p.devLow = ci.low;
        p.devHigh = ci.high;
    }
}

} // namespace imutester::streaming
