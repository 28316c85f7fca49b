#include "protocol/UnitName.h"

namespace imutester::protocol {
namespace {

bool unitCharacter(char c) noexcept {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
}

std::string sanitized(std::string_view text) {
    std::string out;
    for (const char c : text) {
        out += unitCharacter(c) ? c : '_';
    }
    return out;
}

} // namespace

std::string unitNameProblem(std::string_view name) {
    if (name.empty()) {
        return "empty name";
    }
    if (name.size() > kMaxUnitNameLength) {
        return "too long (" + std::to_string(name.size()) + " characters, at most " +
               std::to_string(kMaxUnitNameLength) + ")";
    }
    for (std::size_t i = 0; i < name.size(); ++i) {
        if (!unitCharacter(name[i])) {
            return "character " + std::to_string(i + 1) + " is not one of A-Z a-z 0-9 . _ -";
        }
    }
    return {};
}

std::string fallbackUnitName(std::string_view port, std::string_view usbSerial) {
    while (!port.empty() && port.back() == '/') {
        port.remove_suffix(1);
    }
    if (const std::size_t slash = port.rfind('/'); slash != std::string_view::npos) {
        port.remove_prefix(slash + 1);
    }
    std::string name = sanitized(port.empty() ? std::string_view("port") : port);
    if (!usbSerial.empty()) {
        name += '-';
        name += sanitized(usbSerial);
    }
    return name;
}

std::string recordingFileName(std::string_view unit, std::string_view stamp) {
    std::string name(unit);
    name += '-';
    name += stamp;
    name += ".csv";
    return name;
}

} // namespace imutester::protocol
