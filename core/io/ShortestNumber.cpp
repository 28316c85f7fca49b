#include "io/ShortestNumber.h"

#include <charconv>

namespace imutester::io {

void appendShortestNumber(std::string& out, double value) {
    // 24 characters hold any double's shortest form ("-2.2250738585072014e-308"); 32 as before.
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    out.append(buffer, result.ptr);
}

std::string shortestNumber(double value) {
    std::string out;
    appendShortestNumber(out, value);
    return out;
}

} // namespace imutester::io
