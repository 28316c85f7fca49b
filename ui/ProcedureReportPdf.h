#pragma once

#include "procedure/ProcedureAnalysis.h"

#include <QCoreApplication>
#include <QPixmap>
#include <QString>

#include <vector>

namespace imutester::ui {

// The procedure's one-page report.pdf (A4, 150 dpi): the title, the verdicts, the heat map with
// the Results and the prediction ratios at m = 1 as numbers beside it, and the first four Allan
// plots.
class ProcedureReportPdf {
    Q_DECLARE_TR_FUNCTIONS(ProcedureReportPdf)
public:
    // Writes the page to path; false when the file cannot be opened for painting.
    [[nodiscard]] static bool write(const QString& path, const procedure::ProcedureResult& result,
                                    const QPixmap& heatMap, const std::vector<QPixmap>& allan);

private:
    // The Results and the prediction ratio at m = 1, as text beside the heat map.
    [[nodiscard]] static QString numbersText(const procedure::ProcedureResult& result);
};

} // namespace imutester::ui
