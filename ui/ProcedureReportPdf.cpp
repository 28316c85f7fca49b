#include "ProcedureReportPdf.h"

#include "ProcedureText.h"

#include <QPageSize>
#include <QPainter>
#include <QPdfWriter>

namespace imutester::ui {

bool ProcedureReportPdf::write(const QString& path, const procedure::ProcedureResult& result,
                               const QPixmap& heatMap, const std::vector<QPixmap>& allan) {
    QPdfWriter writer(path);
    writer.setPageSize(QPageSize(QPageSize::A4));
    writer.setResolution(150);
    writer.setTitle(tr("IMUTester applicability procedure"));
    QPainter painter;
    if (!painter.begin(&writer)) {
        return false;
    }
    const QRect page = painter.viewport();
    const int margin = page.width() / 20;
    QRect area = page.adjusted(margin, margin, -margin, -margin);
    QFont title = painter.font();
    title.setPointSize(16);
    title.setBold(true);
    painter.setFont(title);
    painter.drawText(
        area, Qt::AlignTop | Qt::AlignLeft,
        tr("Applicability of the Allan plot — rotation test (%1 poses)").arg(result.poses));
    QFont body = painter.font();
    body.setPointSize(10); // 8 pt read as tiny on paper (issue 15)
    body.setBold(false);
    painter.setFont(body);
    const int titleHeight = area.height() / 20;
    const QRect text(area.left(), area.top() + titleHeight, area.width(), area.height() / 6);
    painter.drawText(text, Qt::AlignTop | Qt::AlignLeft | Qt::TextWordWrap, verdictText(result));
    int y = text.bottom() + margin / 2;
    const int heatWidth = area.width() / 2;
    painter.drawPixmap(QRect(area.left(), y, heatWidth, heatWidth * 2 / 3), heatMap);
    // Next to the heat map: Results and the prediction ratio at m = 1 as numbers.
    painter.drawText(QRect(area.left() + heatWidth + margin / 2, y,
                           area.width() - heatWidth - margin / 2, heatWidth * 2 / 3),
                     Qt::AlignTop | Qt::AlignLeft | Qt::TextWordWrap, numbersText(result));
    y += heatWidth * 2 / 3 + margin / 2;
    const int cell = area.width() / 2;
    for (std::size_t i = 0; i < allan.size() && i < 4; ++i) {
        const int x = area.left() + static_cast<int>(i % 2) * cell;
        const int yy = y + static_cast<int>(i / 2) * (cell * 5 / 8);
        if (yy + cell * 5 / 8 > area.bottom()) {
            break;
        }
        painter.drawPixmap(QRect(x, yy, cell, cell * 5 / 8), allan[i]);
    }
    painter.end();
    return true;
}

QString ProcedureReportPdf::numbersText(const procedure::ProcedureResult& result) {
    QString numbers = tr("Results (gauss²), columns m = ");
    for (const std::int64_t m : result.factors) {
        numbers += QString::number(m) + QLatin1Char(' ');
    }
    numbers += tr("max\n");
    for (std::size_t i = 0; i < result.results.size(); ++i) {
        numbers += hzLabel(result.frequenciesHz[i]) + QLatin1Char(':');
        for (const double v : result.results[i]) {
            numbers += QLatin1Char(' ') + QString::number(v, 'g', 2);
        }
        const auto& p = result.prediction[i].front();
        numbers += tr("\n    spread/prediction at m = 1: %1 [%2, %3]\n")
                       .arg(p.ratio, 0, 'f', 3)
                       .arg(p.low, 0, 'f', 3)
                       .arg(p.high, 0, 'f', 3);
    }
    return numbers;
}

} // namespace imutester::ui
