#include "judge/ModelBand.h"

#include "allan/Confidence.h"

#include <cmath>

namespace imutester::judge {

ModelBand modelBand(const noise::NoiseModelFit& fit, double probability) {
    ModelBand band;
    const double tail = (1.0 - probability) / 2.0;
    for (const noise::FitPoint& p : fit.points) {
        if (!(p.model > 0.0) || !(p.edf > 0.0)) {
            continue;
        }
        const double dev = std::sqrt(p.model);
        band.tau.push_back(p.tau);
        band.model.push_back(dev);
        // A variance estimate of nu degrees of freedom: s^2 = sigma^2 chi^2(nu) / nu.
        band.low.push_back(dev * std::sqrt(allan::chiSquareQuantile(tail, p.edf) / p.edf));
        band.high.push_back(dev * std::sqrt(allan::chiSquareQuantile(1.0 - tail, p.edf) / p.edf));
    }
    return band;
}

} // namespace imutester::judge
