#include "oversampling/BoardFlags.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace imutester::oversampling {

BoardRepeats compareBoardFlags(std::span<const double> flags,
                               const OversamplingAnalysis& statistical,
                               const OversamplingOptions& options) {
    BoardRepeats b;
    for (std::size_t i = 0; i < flags.size(); ++i) {
        const double f = flags[i];
        if (f == 1.0) {
            ++b.fresh;
        } else if (f == 0.0) {
            ++b.repeats;
        } else if (f != -1.0) {
            throw std::invalid_argument("fresh flag " + std::to_string(f) + " at sample " +
                                        std::to_string(i + 1) + " is not 1, 0 or -1");
        }
    }
    b.flagged = b.fresh + b.repeats;
    if (b.fresh > 0) {
        b.refreshRatio = static_cast<double>(b.flagged) / static_cast<double>(b.fresh);
    }
    b.oversampled = b.fresh > 0 && b.refreshRatio >= options.minimumRatio;
    const double tolerance = std::max(3.0 * statistical.refreshRatioError, 0.05 * b.refreshRatio);
    b.agrees = b.fresh > 0 && statistical.determined && statistical.oversampled == b.oversampled &&
               std::abs(statistical.refreshRatio - b.refreshRatio) <= tolerance;
    return b;
}

} // namespace imutester::oversampling
