#include "TimeShading.h"

#include <qcustomplot.h>

namespace imutester::ui {

void TimeShading::add(QCustomPlot& plot, double from, double to, const QColor& colour) {
    for (QCPAxisRect* rect : plot.axisRects()) {
        auto* item = new QCPItemRect(&plot);
        item->setClipAxisRect(rect);
        item->setLayer(QStringLiteral("grid"));
        for (QCPItemPosition* p : {item->topLeft, item->bottomRight}) {
            p->setAxes(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
            p->setAxisRect(rect);
            p->setTypeX(QCPItemPosition::ptPlotCoords);
            p->setTypeY(QCPItemPosition::ptAxisRectRatio);
        }
        item->topLeft->setCoords(from, 0.0);
        item->bottomRight->setCoords(to, 1.0);
        item->setPen(Qt::NoPen);
        item->setBrush(colour);
        item->setSelectable(false);
        items_.emplace_back(item);
    }
}

void TimeShading::clear(QCustomPlot& plot) {
    for (const QPointer<QCPItemRect>& item : items_) {
        if (item) {
            plot.removeItem(item.data());
        }
    }
    items_.clear();
}

bool TimeShading::intact() const noexcept {
    for (const QPointer<QCPItemRect>& item : items_) {
        if (!item) {
            return false;
        }
    }
    return true;
}

std::vector<std::pair<double, double>> TimeShading::spans() const {
    std::vector<std::pair<double, double>> out;
    for (const QPointer<QCPItemRect>& item : items_) {
        if (item) {
            out.emplace_back(item->topLeft->coords().x(), item->bottomRight->coords().x());
        }
    }
    return out;
}

} // namespace imutester::ui
