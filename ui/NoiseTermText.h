#pragma once

#include <QString>

#include <string_view>

namespace imutester::ui {

// A noise term's unit as a datasheet prints it: the core's ASCII forms ("deg/sqrt(h)",
// "deg/h^(3/2)", "ug", "(deg/s)/sqrt(Hz)") with the degree sign, roots and the micro sign
// ("°/√h", "°/h/√h", "µg", "(°/s)/√Hz").
[[nodiscard]] QString displayUnit(std::string_view unit);

// "value ± uncertainty" with the uncertainty to two significant digits and the value to the same
// decimal place (GUM 7.2.6), in scientific notation when the magnitude asks for it.
[[nodiscard]] QString formatEstimate(double value, double uncertainty);
// A value to three significant digits (an upper limit, a readout).
[[nodiscard]] QString formatValue3(double value);

} // namespace imutester::ui
