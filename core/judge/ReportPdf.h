#pragma once

#include "judge/BatchReport.h"

#include <string>

namespace imutester::judge {

// The batch report a technician hands over, as PDF bytes: a cover page with the batch's table
// (unit, verdict, length, recording date, file, how much longer an undecided one needs), the
// spec, operator, date and software version, and the inputs skipped; then one page per unit
// with its board banner, timing and oversampling verdicts, its Allan curves drawn as vectors
// with the fitted model and the spec's limits as lines, and its terms against the spec.
[[nodiscard]] std::string reportPdf(const BatchReport& batch);

} // namespace imutester::judge
