#include "ProcedureResultsPage.h"

#include "PlotStyle.h"
#include "ProcedureText.h"

#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>

#include <qcustomplot.h>

#include <cmath>

namespace imutester::ui {

ProcedureResultsPage::ProcedureResultsPage() {
    setTitle(tr("Rotation test: results"));
    auto* layout = new QVBoxLayout(this);
    verdicts_ = new QLabel;
    verdicts_->setObjectName(QStringLiteral("verdicts"));
    verdicts_->setWordWrap(true);
    verdicts_->setTextInteractionFlags(Qt::TextSelectableByMouse);
    auto* tables = new QHBoxLayout;
    resultsTable_ = new QTableWidget;
    resultsTable_->setObjectName(QStringLiteral("results"));
    resultsTable_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    predictionTable_ = new QTableWidget;
    predictionTable_->setObjectName(QStringLiteral("prediction"));
    predictionTable_->setEditTriggers(QAbstractItemView::NoEditTriggers);
    heatMap_ = new QCustomPlot;
    heatMap_->setObjectName(QStringLiteral("heatMap"));
    heatMap_->setMinimumSize(320, 220);
    heatMap_->setAccessibleName(tr("Heat map of the Results"));
    heatScale_ = new QCPColorScale(heatMap_);
    heatScale_->setType(QCPAxis::atRight);
    heatScale_->axis()->setLabel(tr("log\u2081\u2080 Results (gauss\u00b2)"));
    heatMap_->plotLayout()->addElement(0, 1, heatScale_);
    auto* group = new QCPMarginGroup(heatMap_);
    heatMap_->axisRect()->setMarginGroup(QCP::msBottom | QCP::msTop, group);
    heatScale_->setMarginGroup(QCP::msBottom | QCP::msTop, group);
    PlotStyle::apply(heatMap_);
    auto* left = new QVBoxLayout;
    left->addWidget(new QLabel(tr("Results: variance of |B - d| over the poses (gauss²)")));
    left->addWidget(resultsTable_);
    left->addWidget(new QLabel(tr("Prediction check: observed / predicted spread")));
    left->addWidget(predictionTable_);
    auto* key = new QLabel(tr("<span style='color:#c82828'>Red</span>: the observed spread lies "
                              "outside the interval white noise predicts [low, high] \u2014 the "
                              "Allan deviation at that m does not describe the pose-to-pose "
                              "scatter. Bold in Results: the best cell."));
    key->setObjectName(QStringLiteral("predictionKey"));
    key->setWordWrap(true);
    left->addWidget(key);
    tables->addLayout(left, 3);
    tables->addWidget(heatMap_, 2);
    auto* save = new QPushButton(tr("Save Report"));
    save->setObjectName(QStringLiteral("saveReport"));
    connect(save, &QPushButton::clicked, this, &ProcedureResultsPage::saveRequested);
    layout->addWidget(verdicts_);
    layout->addLayout(tables, 1);
    layout->addWidget(save, 0, Qt::AlignRight);
}

void ProcedureResultsPage::showResult(const procedure::ProcedureResult& r) {
    QStringList rowNames;
    for (const double f : r.frequenciesHz) {
        rowNames << hzLabel(f);
    }
    fillTables(r, rowNames);
    drawHeatMap(r, rowNames);
    verdicts_->setText(verdictText(r));
}

void ProcedureResultsPage::fillTables(const procedure::ProcedureResult& r,
                                      const QStringList& rowNames) {
    const int rows = static_cast<int>(r.frequenciesHz.size());
    const int cols = static_cast<int>(r.factors.size()) + 1;
    QStringList colNames;
    for (const std::int64_t m : r.factors) {
        colNames << QStringLiteral("m = %1").arg(m);
    }
    resultsTable_->setRowCount(rows);
    resultsTable_->setColumnCount(cols);
    resultsTable_->setVerticalHeaderLabels(rowNames);
    resultsTable_->setHorizontalHeaderLabels(colNames + QStringList{tr("max")});
    predictionTable_->setRowCount(rows);
    predictionTable_->setColumnCount(cols - 1);
    predictionTable_->setVerticalHeaderLabels(rowNames);
    predictionTable_->setHorizontalHeaderLabels(colNames);
    for (int i = 0; i < rows; ++i) {
        for (int j = 0; j < cols; ++j) {
            auto* item = new QTableWidgetItem(QString::number(
                r.results[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)], 'g', 3));
            if (hasApplicableRow(r) && static_cast<std::size_t>(i) == r.best.row &&
                static_cast<std::size_t>(j) == r.best.col) {
                QFont bold = item->font();
                bold.setBold(true);
                item->setFont(bold);
                item->setToolTip(tr("best cell"));
            }
            resultsTable_->setItem(i, j, item);
        }
        for (int j = 0; j + 1 < cols; ++j) {
            const auto& c = r.prediction[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
            auto* item = new QTableWidgetItem(QStringLiteral("%1 [%2, %3]")
                                                  .arg(c.ratio, 0, 'f', 3)
                                                  .arg(c.low, 0, 'f', 3)
                                                  .arg(c.high, 0, 'f', 3));
            item->setForeground(c.within ? palette().text().color() : QColor(200, 40, 40));
            predictionTable_->setItem(i, j, item);
        }
    }
    resultsTable_->resizeColumnsToContents();
    predictionTable_->resizeColumnsToContents();
}

void ProcedureResultsPage::drawHeatMap(const procedure::ProcedureResult& r,
                                       const QStringList& rowNames) {
    const int rows = static_cast<int>(r.frequenciesHz.size());
    const int cols = static_cast<int>(r.factors.size()) + 1;
    heatMap_->clearPlottables();
    auto* map = new QCPColorMap(heatMap_->xAxis, heatMap_->yAxis);
    map->setName(QStringLiteral("results"));
    map->data()->setSize(cols, rows);
    map->data()->setRange(QCPRange(0, cols - 1), QCPRange(1, rows));
    for (int i = 0; i < rows; ++i) {
        for (int j = 0; j < cols; ++j) {
            // log10: the cells span decades; the darkest is the best
            map->data()->setCell(
                j, i,
                std::log10(r.results[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)]));
        }
    }
    map->setGradient(QCPColorGradient(QCPColorGradient::gpThermal));
    map->setInterpolate(false);
    map->setColorScale(heatScale_); // the scale shows what a colour means
    map->rescaleDataRange(true);
    // Ticks named as the table's rows and columns.
    QSharedPointer<QCPAxisTickerText> columnTicks(new QCPAxisTickerText);
    for (int j = 0; j < cols; ++j) {
        columnTicks->addTick(
            j, j + 1 < cols ? QString::number(r.factors[static_cast<std::size_t>(j)]) : tr("max"));
    }
    QSharedPointer<QCPAxisTickerText> rowTicks(new QCPAxisTickerText);
    for (int i = 0; i < rows; ++i) {
        rowTicks->addTick(i + 1, rowNames[i]);
    }
    heatMap_->xAxis->setTicker(columnTicks);
    heatMap_->yAxis->setTicker(rowTicks);
    heatMap_->xAxis->setLabel(tr("averaging factor m"));
    heatMap_->yAxis->setLabel(tr("sample frequency"));
    heatMap_->rescaleAxes();
    heatMap_->xAxis->setRange(-0.5, cols - 0.5);
    heatMap_->yAxis->setRange(0.5, rows + 0.5);
    heatMap_->replot();
}

} // namespace imutester::ui
