#pragma once

#include "procedure/ProcedureAnalysis.h"

#include <QWizardPage>

class QCPColorScale;
class QCustomPlot;
class QLabel;
class QTableWidget;

namespace imutester::ui {

// The procedure wizard's results page: the verdict of each sample frequency, the Results table
// (the best cell in bold) and its heat map, the prediction check with its key, and Save Report.
class ProcedureResultsPage : public QWizardPage {
    Q_OBJECT
public:
    ProcedureResultsPage();

    // Fills the tables, the heat map and the verdicts from result.
    void showResult(const procedure::ProcedureResult& result);

    [[nodiscard]] QTableWidget* resultsTable() const noexcept { return resultsTable_; }
    [[nodiscard]] QCustomPlot* heatMap() const noexcept { return heatMap_; }

    void initializePage() override { emit entered(); }

signals:
    void entered();
    // The user asked for the report (Save Report).
    void saveRequested();

private:
    void fillTables(const procedure::ProcedureResult& result, const QStringList& rowNames);
    void drawHeatMap(const procedure::ProcedureResult& result, const QStringList& rowNames);

    QTableWidget* resultsTable_ = nullptr;
    QTableWidget* predictionTable_ = nullptr;
    QCustomPlot* heatMap_ = nullptr;
    QCPColorScale* heatScale_ = nullptr;
    QLabel* verdicts_ = nullptr;
};

} // namespace imutester::ui
