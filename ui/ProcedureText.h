#pragma once

#include "procedure/ProcedureAnalysis.h"

#include <QString>

namespace imutester::ui {

// The words the procedure's wizard and its report share.

// "15 Hz".
[[nodiscard]] QString hzLabel(double hz);
// "36 min", "1 h 05 min", "45 s".
[[nodiscard]] QString durationText(double seconds);
// "1:05"
[[nodiscard]] QString clockText(double seconds);
// True when some sample frequency is applicable, so the result has a best cell.
[[nodiscard]] bool hasApplicableRow(const procedure::ProcedureResult& result);
// The verdict of each sample frequency and the best cell, a line each.
[[nodiscard]] QString verdictText(const procedure::ProcedureResult& result);

} // namespace imutester::ui
