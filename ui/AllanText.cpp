#include "AllanText.h"

#include <string_view>

namespace imutester::ui {

QString statisticTitle(allan::Statistic statistic) {
    const std::string_view name = allan::statisticName(statistic);
    return QString::fromLatin1(name.data(), static_cast<qsizetype>(name.size())).toUpper();
}

QString formatValue4(double value) {
    return QString::number(value, 'g', 4);
}

} // namespace imutester::ui
