#include "ProcedureText.h"

#include <QObject>

#include <algorithm>
#include <cmath>

namespace imutester::ui {

QString hzLabel(double hz) {
    return QStringLiteral("%1 Hz").arg(hz, 0, 'g', 6);
}

QString durationText(double seconds) {
    const long s = std::lround(std::max(0.0, seconds));
    if (s < 90) {
        return QObject::tr("%1 s").arg(s);
    }
    const long minutes = (s + 30) / 60;
    if (minutes < 60) {
        return QObject::tr("%1 min").arg(minutes);
    }
    return QObject::tr("%1 h %2 min").arg(minutes / 60).arg(minutes % 60, 2, 10, QLatin1Char('0'));
}

QString clockText(double seconds) {
    const long s = std::lround(std::max(0.0, seconds));
    return QStringLiteral("%1:%2").arg(s / 60).arg(s % 60, 2, 10, QLatin1Char('0'));
}

bool hasApplicableRow(const procedure::ProcedureResult& result) {
    return std::any_of(result.verdicts.begin(), result.verdicts.end(),
                       [](const auto& v) { return v.applicable; });
}

QString verdictText(const procedure::ProcedureResult& result) {
    QString text;
    for (std::size_t i = 0; i < result.verdicts.size(); ++i) {
        const auto& v = result.verdicts[i];
        text += QObject::tr("f%1 = %2: %3 — %4\n")
                    .arg(i + 1)
                    .arg(hzLabel(result.frequenciesHz[i]))
                    .arg(v.applicable ? QObject::tr("applicable") : QObject::tr("not applicable"))
                    .arg(QString::fromStdString(v.reason));
    }
    if (!hasApplicableRow(result)) {
        return text + QObject::tr("No sample frequency is applicable, so there is no best cell: "
                                  "lower the polling rate to the sensor's output data rate and "
                                  "run again.");
    }
    const std::size_t col = result.best.col;
    text += QObject::tr("Best cell: f%1, %2")
                .arg(result.best.row + 1)
                .arg(col < result.factors.size() ? QStringLiteral("m = %1").arg(result.factors[col])
                                                 : QObject::tr("the curve's maximum"));
    return text;
}

} // namespace imutester::ui
