#pragma once

#include "allan/Deviation.h"

#include <cstddef>

namespace imutester::streaming {

// The noise exponent alpha at each point of a curve from its local log-log slope, cheaply (the
// live refresh cannot afford the batch identification, which reads the whole series): the
// variance goes as tau^mu with mu = -alpha - 1 for the Allan and total families (alpha 1 and 2
// both give mu = -2: taken as 1), mu = -alpha - 1 for MDEV over alpha -2..2 (TDEV one more, as
// it carries tau^2), and the Hadamard family down to alpha = -4 (SP 1065 Table 5 and sec. 5.2).
// Each point's slope is taken between its neighbours (one-sided at the ends), rounded.
void identifyFromSlopes(allan::DeviationResult& result);

// Fills dev_low, dev_high and edf of every point with the EDF of its statistic at its factor
// (allan::equivalentDegreesOfFreedom: Greenhall & Riley 2003; SP 1065 Table 11 for TOTDEV)
// over phasePoints, for the alpha identifyFromSlopes gave, and the interval of SP 1065 eq. (45).
void addConfidence(allan::DeviationResult& result, double confidence, std::size_t phasePoints);

} // namespace imutester::streaming
