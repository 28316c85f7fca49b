#include "NoiseTermText.h"

#include <algorithm>
#include <cmath>

namespace imutester::ui {

QString displayUnit(std::string_view unit) {
    QString u = QString::fromLatin1(unit.data(), static_cast<qsizetype>(unit.size()));
    // h^(3/2) = h·√h, so deg/h^(3/2) reads °/h/√h as gyroscope datasheets print rate random walk.
    u.replace(QStringLiteral("/h^(3/2)"), QStringLiteral("/h/\u221ah"));
    // sqrt(X) -> √X
    for (qsizetype at = u.indexOf(QStringLiteral("sqrt(")); at >= 0;
         at = u.indexOf(QStringLiteral("sqrt("), at)) {
        const qsizetype close = u.indexOf(QLatin1Char(')'), at);
        if (close < 0) {
            break;
        }
        u.replace(at, close - at + 1, QChar(0x221a) + u.mid(at + 5, close - at - 5));
    }
    u.replace(QStringLiteral("^2"), QStringLiteral("\u00b2"));
    u.replace(QStringLiteral("^3"), QStringLiteral("\u00b3"));
    u.replace(QStringLiteral("deg"), QStringLiteral("\u00b0"));
    u.replace(QLatin1Char('*'), QChar(0x00b7));
    if (u == QStringLiteral("ug") || u.startsWith(QStringLiteral("ug/")) ||
        u.startsWith(QStringLiteral("ug\u00b7"))) {
        u.replace(0, 1, QChar(0x00b5));
    }
    if (u == QStringLiteral("uT")) {
        u = QStringLiteral("\u00b5T");
    }
    return u;
}

namespace {

QString fixed(double v, int decimals) {
    return QString::number(v, 'f', std::max(0, decimals));
}

} // namespace

QString formatValue3(double value) {
    if (!std::isfinite(value)) {
        return QStringLiteral("\u2014");
    }
    const double a = std::abs(value);
    if (a != 0.0 && (a < 1e-3 || a >= 1e5)) {
        return QString::number(value, 'e', 2);
    }
    return QString::number(value, 'g', 3);
}

QString formatEstimate(double value, double uncertainty) {
    if (!std::isfinite(value) || !std::isfinite(uncertainty) || !(uncertainty > 0.0)) {
        return formatValue3(value);
    }
    // The decimal place of the uncertainty's second significant digit.
    const int place = static_cast<int>(std::floor(std::log10(uncertainty))) - 1;
    const double a = std::max(std::abs(value), uncertainty);
    if (a < 1e-3 || a >= 1e5) {
        // Scientific: both in units of the value's power of ten.
        const int exponent = static_cast<int>(std::floor(std::log10(a)));
        const double scale = std::pow(10.0, exponent);
        const int decimals = exponent - place;
        return QStringLiteral("(%1 \u00b1 %2)e%3")
            .arg(fixed(value / scale, decimals), fixed(uncertainty / scale, decimals))
            .arg(exponent);
    }
    return QStringLiteral("%1 \u00b1 %2").arg(fixed(value, -place), fixed(uncertainty, -place));
}

} // namespace imutester::ui
