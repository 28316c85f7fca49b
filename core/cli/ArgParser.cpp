#include "cli/ArgParser.h"

#include "io/InputError.h"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace imutester::cli {
namespace {

// The text of a number without its optional leading '+', or empty (not a number) when another
// sign follows it: std::from_chars would read "+-5" as -5 (found by fuzz_cli_arg_parser, #8).
std::string_view withoutPlus(const std::string& text) {
    std::string_view s(text);
    if (!s.empty() && s.front() == '+') {
        s.remove_prefix(1);
        if (!s.empty() && (s.front() == '-' || s.front() == '+')) {
            return {};
        }
    }
    return s;
}

} // namespace

ArgParser::ArgParser(std::string command, std::vector<OptionSpec> options)
    : command_(std::move(command))
    , specs_(std::move(options)) {}

const OptionSpec* ArgParser::find(const std::string& name) const {
    const auto it = std::find_if(specs_.begin(), specs_.end(),
                                 [&](const OptionSpec& s) { return s.name == name; });
    return it == specs_.end() ? nullptr : &*it;
}

void ArgParser::parse(std::span<const std::string> args) {
    bool onlyPositional = false;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& arg = args[i];
        if (onlyPositional || arg.size() < 2 || arg[0] != '-' || arg[1] != '-') {
            if (!onlyPositional && arg.size() > 1 && arg[0] == '-' &&
                !(std::isdigit(static_cast<unsigned char>(arg[1])) || arg[1] == '.')) {
                throw io::InputError("unknown option '" + arg +
                                     "' (options start with --; see --help)");
            }
            positional_.push_back(arg);
            continue;
        }
        if (arg == "--") {
            onlyPositional = true;
            continue;
        }
        std::string name = arg.substr(2);
        std::optional<std::string> inlineValue;
        if (const std::size_t eq = name.find('='); eq != std::string::npos) {
            inlineValue = name.substr(eq + 1);
            name = name.substr(0, eq);
        }
        const OptionSpec* spec = find(name);
        if (spec == nullptr) {
            throw io::InputError("unknown option '--" + name + "' for '" + command_ +
                                 "' (see --help)");
        }
        if (values_.count(name) != 0 && !spec->repeatable) {
            throw io::InputError("option '--" + name + "' given twice");
        }
        if (!spec->takesValue) {
            if (inlineValue) {
                throw io::InputError("option '--" + name + "' takes no value");
            }
            values_[name] = "";
            continue;
        }
        if (inlineValue || i + 1 < args.size()) {
            const std::string v = inlineValue ? *inlineValue : args[++i];
            values_.try_emplace(name, v);
            repeated_[name].push_back(v);
        } else {
            throw io::InputError("option '--" + name + "' needs a value" +
                                 (spec->valueName.empty() ? "" : " (" + spec->valueName + ")"));
        }
    }
}

bool ArgParser::has(const std::string& name) const {
    return values_.count(name) != 0;
}

std::optional<std::string> ArgParser::value(const std::string& name) const {
    const auto it = values_.find(name);
    if (it == values_.end()) {
        return std::nullopt;
    }
    return it->second;
}

std::string ArgParser::valueOr(const std::string& name, const std::string& fallback) const {
    return value(name).value_or(fallback);
}

std::optional<double> ArgParser::number(const std::string& name) const {
    const auto text = value(name);
    if (!text) {
        return std::nullopt;
    }
    return parseFiniteNumber(*text, "--" + name);
}

double ArgParser::numberOr(const std::string& name, double fallback) const {
    return number(name).value_or(fallback);
}

double ArgParser::positiveNumberOr(const std::string& name, double fallback) const {
    const double v = numberOr(name, fallback);
    if (!(v > 0.0)) {
        throw io::InputError("--" + name + " must be greater than zero, got " + valueOr(name, ""));
    }
    return v;
}

std::optional<std::int64_t> ArgParser::integer(const std::string& name) const {
    const auto text = value(name);
    if (!text) {
        return std::nullopt;
    }
    return parseInteger(*text, "--" + name);
}

std::int64_t ArgParser::integerOr(const std::string& name, std::int64_t fallback) const {
    return integer(name).value_or(fallback);
}

std::string ArgParser::choiceOr(const std::string& name, const std::vector<std::string>& choices,
                                const std::string& fallback) const {
    const auto v = value(name);
    if (!v) {
        return fallback;
    }
    if (std::find(choices.begin(), choices.end(), *v) == choices.end()) {
        std::string list;
        for (const std::string& c : choices) {
            list += (list.empty() ? "" : ", ") + c;
        }
        throw io::InputError("--" + name + " must be one of " + list + ", got '" + *v + "'");
    }
    return *v;
}

std::vector<std::string> ArgParser::values(const std::string& name) const {
    const auto it = repeated_.find(name);
    return it == repeated_.end() ? std::vector<std::string>{} : it->second;
}

double ArgParser::durationSecondsOr(const std::string& name, double fallback) const {
    const auto v = value(name);
    if (!v) {
        return fallback;
    }
    std::string number = *v;
    double unit = 1.0;
    if (!number.empty()) {
        switch (number.back()) {
        case 's':
            unit = 1.0;
            break;
        case 'm':
            unit = 60.0;
            break;
        case 'h':
            unit = 3600.0;
            break;
        case 'd':
            unit = 86400.0;
            break;
        default:
            unit = 0.0;
            break;
        }
        if (unit != 0.0) {
            number.pop_back();
        } else {
            unit = 1.0;
        }
    }
    const std::string expected =
        "--" + name + ": expected a duration such as 30, 90s, 15m, 8h or 2d, got '" + *v + "'";
    double seconds = 0.0;
    try {
        seconds = parseFiniteNumber(number, "--" + name);
    } catch (const io::InputError&) {
        throw io::InputError(expected);
    }
    if (!(seconds >= 0.0)) {
        throw io::InputError(expected);
    }
    return seconds * unit;
}

std::vector<std::string> ArgParser::listOr(const std::string& name,
                                           const std::vector<std::string>& fallback) const {
    const auto v = value(name);
    if (!v) {
        return fallback;
    }
    std::vector<std::string> items;
    std::size_t start = 0;
    while (true) {
        const std::size_t comma = v->find(',', start);
        items.push_back(
            v->substr(start, comma == std::string::npos ? std::string::npos : comma - start));
        if (items.back().empty()) {
            throw io::InputError("--" + name + ": empty item in list '" + *v + "'");
        }
        if (comma == std::string::npos) {
            break;
        }
        start = comma + 1;
    }
    return items;
}

std::string ArgParser::usage() const {
    std::string text;
    for (const OptionSpec& s : specs_) {
        std::string left =
            "  --" + s.name +
            (s.takesValue ? " " + (s.valueName.empty() ? std::string("VALUE") : s.valueName) : "");
        if (left.size() < 28) {
            left.resize(28, ' ');
        } else {
            left += ' ';
        }
        text += left + s.help + '\n';
    }
    return text;
}

double parseFiniteNumber(const std::string& text, const std::string& what) {
    const std::string_view s = withoutPlus(text);
    double v = 0.0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) {
        throw io::InputError(what + ": '" + text + "' is not a finite number");
    }
    return v;
}

std::int64_t parseInteger(const std::string& text, const std::string& what) {
    const std::string_view s = withoutPlus(text);
    std::int64_t v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size()) {
        // Accept integral values written in exponent form, e.g. 1e6.
        double d = 0.0;
        const auto [dend, dec] = std::from_chars(s.data(), s.data() + s.size(), d);
        if (!s.empty() && dec == std::errc() && dend == s.data() + s.size() && std::isfinite(d) &&
            d == std::floor(d) && std::fabs(d) < 9.0e18) {
            return static_cast<std::int64_t>(d);
        }
        throw io::InputError(what + ": '" + text + "' is not a whole number");
    }
    return v;
}

} // namespace imutester::cli
