#pragma once

#include "allan/Statistic.h"

#include <QString>

namespace imutester::ui {

// The statistic as the Allan view names it on its axis, tooltips and readouts ("OADEV").
[[nodiscard]] QString statisticTitle(allan::Statistic statistic);
// A tau, a deviation or an interval's end to four significant digits (the readouts, the
// point tooltips).
[[nodiscard]] QString formatValue4(double value);

} // namespace imutester::ui
