#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace imutester::cli {

// A command-line option as a command declares it.
struct OptionSpec {
    std::string name;       // without the leading "--"
    bool takesValue = true; // false: a flag
    std::string valueName;  // shown in usage, e.g. "HZ"
    std::string help;
    bool repeatable = false; // may be given more than once (values() has them all)
};

// Parses "--name value", "--name=value" and flags; everything else is positional.
// Unknown options, missing values and repeated options throw io::InputError naming the option.
class ArgParser {
public:
    ArgParser(std::string command, std::vector<OptionSpec> options);

    void parse(std::span<const std::string> args);

    [[nodiscard]] bool has(const std::string& name) const;
    [[nodiscard]] std::optional<std::string> value(const std::string& name) const;
    [[nodiscard]] std::string valueOr(const std::string& name, const std::string& fallback) const;
    // Typed values; a malformed or out-of-range value throws io::InputError naming the option.
    [[nodiscard]] std::optional<double> number(const std::string& name) const;
    [[nodiscard]] double numberOr(const std::string& name, double fallback) const;
    [[nodiscard]] double positiveNumberOr(const std::string& name, double fallback) const;
    [[nodiscard]] std::optional<std::int64_t> integer(const std::string& name) const;
    [[nodiscard]] std::int64_t integerOr(const std::string& name, std::int64_t fallback) const;
    // The value, which must be one of choices.
    [[nodiscard]] std::string choiceOr(const std::string& name,
                                       const std::vector<std::string>& choices,
                                       const std::string& fallback) const;
    // Every value of a repeatable option, in the order given (empty when it is absent).
    [[nodiscard]] std::vector<std::string> values(const std::string& name) const;
    // A duration in seconds: a number with an optional unit s, m, h or d ("8h", "90m", "2.5");
    // it must not be negative.
    [[nodiscard]] double durationSecondsOr(const std::string& name, double fallback) const;
    // Comma-separated list.
    [[nodiscard]] std::vector<std::string> listOr(const std::string& name,
                                                  const std::vector<std::string>& fallback) const;

    [[nodiscard]] const std::vector<std::string>& positional() const noexcept {
        return positional_;
    }
    [[nodiscard]] std::string usage() const;
    [[nodiscard]] const std::string& command() const noexcept { return command_; }

private:
    [[nodiscard]] const OptionSpec* find(const std::string& name) const;

    std::string command_;
    std::vector<OptionSpec> specs_;
    std::map<std::string, std::string> values_; // the first value of each option given
    std::map<std::string, std::vector<std::string>> repeated_;
    std::vector<std::string> positional_;
};

// Strict number parsing shared by the CLI and the GUI's option fields: the whole text must be a
// finite number. what names the thing parsed in the error.
[[nodiscard]] double parseFiniteNumber(const std::string& text, const std::string& what);
[[nodiscard]] std::int64_t parseInteger(const std::string& text, const std::string& what);

} // namespace imutester::cli
