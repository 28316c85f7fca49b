#pragma once

#include "noise/NoiseModelFit.h"

#include <vector>

namespace imutester::judge {

// A unit's fitted noise model drawn over its points, with how far a recording of that model and
// length may honestly wander from it.
struct ModelBand {
    std::vector<double> tau;
    std::vector<double> model; // the model's deviation at tau
    std::vector<double> low;   // the band a recording's OADEV falls in with the probability asked
    std::vector<double> high;
};

// At the fit's octave points: the model's deviation and the central `probability` range of the
// OADEV of a recording of that model and length, sigma^2 * chi^2(nu) / nu with nu the point's
// EDF under the model (FitPoint::edf, from the OAVAR covariance of AllanCovariance).
// tst_model_band checks it against 200 simulated recordings of the model.
[[nodiscard]] ModelBand modelBand(const noise::NoiseModelFit& fit, double probability = 0.95);

} // namespace imutester::judge
