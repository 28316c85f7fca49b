#pragma once

#include <string>

namespace imutester::io {

// A double in the shortest decimal text that reads back to the same value (std::to_chars with
// no format or precision: "1000", "0.0039", "1e-07"); for the numbers written into
// headers, banners and replies that a reader parses again.
[[nodiscard]] std::string shortestNumber(double value);

// The same, appended to out.
void appendShortestNumber(std::string& out, double value);

} // namespace imutester::io
