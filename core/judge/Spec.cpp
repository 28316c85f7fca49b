#include "judge/Spec.h"

#include "io/InputError.h"
#include "io/JsonReader.h"
#include "io/JsonWriter.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace imutester::judge {
namespace {

using noise::RateUnit;
using noise::Sensor;

// A unit spelt as unitFactor compares it: no spaces or parentheses, lower case, the UTF-8
// micro, degree and root signs as u, deg, sqrt.
std::string normalised(std::string_view unit) {
    constexpr std::pair<std::string_view, std::string_view> kSigns[] = {
        {"\xC2\xB5", "u"},         // micro sign
        {"\xCE\xBC", "u"},         // Greek mu
        {"\xC2\xB0", "deg"},       // degree sign
        {"\xE2\x88\x9A", "sqrt"}}; // square root
    std::string out;
    std::size_t i = 0;
    while (i < unit.size()) {
        bool replaced = false;
        for (const auto& [sign, word] : kSigns) {
            if (unit.substr(i, sign.size()) == sign) {
                out.append(word);
                i += sign.size();
                replaced = true;
                break;
            }
        }
        if (replaced) {
            continue;
        }
        const char c = unit[i++];
        if (c != ' ' && c != '(' && c != ')') {
            out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        }
    }
    return out;
}

std::string lowered(std::string_view s) {
    std::string out;
    for (const char c : s) {
        out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    return out;
}

struct NamedFactor {
    std::string unit;
    double factor = 1.0;
};

// The rate units of a sensor (noise::RateUnit) and the amounts written with prefixes, with the
// factor from the sensor's default rate unit: through noise::toSi, so every conversion is the
// one docs/noise-terms.md derives.
std::vector<NamedFactor> amountUnits(Sensor sensor) {
    const double base = noise::toSi(noise::defaultUnit(sensor));
    const auto from = [base](RateUnit u, double prefix) { return base / noise::toSi(u) * prefix; };
    switch (sensor) {
    case Sensor::Accelerometer:
        return {{"g", from(RateUnit::G, 1.0)},
                {"mg", from(RateUnit::G, 1e3)},
                {"ug", from(RateUnit::G, 1e6)},
                {"m/s^2", from(RateUnit::MetrePerSecond2, 1.0)},
                {"m/s2", from(RateUnit::MetrePerSecond2, 1.0)}};
    case Sensor::Magnetometer:
        return {
            {"gauss", from(RateUnit::Gauss, 1.0)},      {"mgauss", from(RateUnit::Gauss, 1e3)},
            {"milligauss", from(RateUnit::Gauss, 1e3)}, {"T", from(RateUnit::MicroTesla, 1e-6)},
            {"uT", from(RateUnit::MicroTesla, 1.0)},    {"nT", from(RateUnit::MicroTesla, 1e3)}};
    case Sensor::Gyroscope:
    case Sensor::Other:
        break;
    }
    return {{"deg/s", from(RateUnit::DegPerSecond, 1.0)},
            {"dps", from(RateUnit::DegPerSecond, 1.0)},
            {"mdps", from(RateUnit::DegPerSecond, 1e3)},
            {"mdeg/s", from(RateUnit::DegPerSecond, 1e3)},
            {"rad/s", from(RateUnit::RadPerSecond, 1.0)},
            {"mrad/s", from(RateUnit::RadPerSecond, 1e3)}};
}

std::vector<RateUnit> rateUnits(Sensor sensor) {
    switch (sensor) {
    case Sensor::Accelerometer:
        return {RateUnit::G, RateUnit::MetrePerSecond2};
    case Sensor::Magnetometer:
        return {RateUnit::Gauss, RateUnit::MicroTesla};
    case Sensor::Gyroscope:
    case Sensor::Other:
        break;
    }
    return {RateUnit::DegPerSecond, RateUnit::RadPerSecond};
}

// Every unit a term of the sensor may be written in, with its factor.
std::vector<NamedFactor> termUnitList(Sensor sensor, SpecTerm term) {
    std::vector<NamedFactor> list;
    // The amount's dimension of each term (its coefficient in u: NoiseCoefficients).
    for (const NamedFactor& a : amountUnits(sensor)) {
        switch (term) {
        case SpecTerm::B:
        case SpecTerm::Sigma:
            list.push_back(a);
            break;
        case SpecTerm::N:
            list.push_back({a.unit + "/sqrt(Hz)", a.factor});
            break;
        case SpecTerm::K:
            list.push_back({a.unit + "/s/sqrt(Hz)", a.factor});
            list.push_back({a.unit + "/sqrt(s)", a.factor});
            break;
        case SpecTerm::Q:
            list.push_back({a.unit + "*s", a.factor});
            break;
        case SpecTerm::R:
            list.push_back({a.unit + "/s", a.factor});
            break;
        }
    }
    // The datasheet and density forms of noise::termUnits (deg/sqrt(h), deg/h, m/s/sqrt(h), ...).
    if (const std::optional<noise::NoiseTerm> t = noiseTerm(term)) {
        const double base = noise::toSi(noise::defaultUnit(sensor));
        for (const RateUnit u : rateUnits(sensor)) {
            const noise::TermUnits forms = noise::termUnits(sensor, u, *t);
            const double toU = base / noise::toSi(u);
            list.push_back({forms.primary.unit, forms.primary.factor * toU});
            list.push_back({forms.secondary.unit, forms.secondary.factor * toU});
        }
    }
    return list;
}

[[noreturn]] void fail(const std::string& file, const io::JsonValue& at, const std::string& key,
                       const std::string& reason) {
    throw io::InputError(file, at.line, at.column, "key " + key + ": " + reason);
}

const std::string& stringOf(const std::string& file, const io::JsonValue& v,
                            const std::string& key) {
    if (v.kind != io::JsonValue::Kind::String) {
        fail(file, v, key, std::string("must be a string, not ") + io::JsonValue::kindName(v.kind));
    }
    return v.string;
}

double positiveNumber(const std::string& file, const io::JsonValue& v, const std::string& key) {
    if (v.kind != io::JsonValue::Kind::Number) {
        fail(file, v, key, std::string("must be a number, not ") + io::JsonValue::kindName(v.kind));
    }
    if (!(v.number > 0.0)) {
        fail(file, v, key,
             std::string("must be a positive number (got ") + io::JsonWriter::number(v.number) +
                 ")");
    }
    return v.number;
}

Sensor sensorOfSpec(const std::string& file, const io::JsonValue& v) {
    const std::string& s = stringOf(file, v, "sensor");
    for (const auto& [word, sensor] : {std::pair<const char*, Sensor>{"gyro", Sensor::Gyroscope},
                                       {"gyroscope", Sensor::Gyroscope},
                                       {"accel", Sensor::Accelerometer},
                                       {"accelerometer", Sensor::Accelerometer},
                                       {"mag", Sensor::Magnetometer},
                                       {"magnetometer", Sensor::Magnetometer}}) {
        if (s == word) {
            return sensor;
        }
    }
    fail(file, v, "sensor", "'" + s + "' is not a sensor (gyro, accel or mag)");
}

SpecLimit parseLimit(const std::string& file, Sensor sensor, const std::string& key,
                     const io::JsonValue& v) {
    const std::string path = "limits." + key;
    SpecLimit limit;
    limit.key = key;
    limit.line = v.line;
    const std::size_t underscore = key.rfind('_');
    std::string termName = key;
    if (underscore != std::string::npos) {
        limit.axis = key.substr(underscore + 1);
        termName = key.substr(0, underscore);
        if (limit.axis != "x" && limit.axis != "y" && limit.axis != "z") {
            fail(file, v, path, "'" + limit.axis + "' is not an axis (x, y or z)");
        }
    }
    const std::optional<SpecTerm> term = parseSpecTerm(termName);
    if (!term) {
        fail(file, v, path,
             "unknown term '" + termName + "' (Q, N, B, K, R or sigma, optionally _x, _y, _z)");
    }
    limit.term = *term;
    if (v.kind != io::JsonValue::Kind::Object) {
        fail(file, v, path, "must be an object {\"max\": x, \"unit\": \"...\"}");
    }
    for (const auto& [k, member] : v.members) {
        if (k != "max" && k != "unit" && k != "odr_hz" && k != "note") {
            fail(file, member, path + "." + k, "unknown key (max, unit, odr_hz, note)");
        }
    }
    const io::JsonValue* max = v.find("max");
    const io::JsonValue* unit = v.find("unit");
    if (max == nullptr || unit == nullptr) {
        fail(file, v, path, "needs both \"max\" and \"unit\"");
    }
    limit.max = positiveNumber(file, *max, path + ".max");
    limit.unit = stringOf(file, *unit, path + ".unit");
    const std::optional<double> factor = unitFactor(sensor, limit.term, limit.unit);
    if (!factor) {
        fail(file, *unit, path + ".unit",
             "'" + limit.unit + "' is not a unit of " + std::string(specTermName(limit.term)) +
                 (sensor == Sensor::Accelerometer ? " for an " : " for a ") +
                 lowered(noise::sensorTitle(sensor)) + " (" + knownUnits(sensor, limit.term) + ")");
    }
    limit.unitFactor = *factor;
    const io::JsonValue* odr = v.find("odr_hz");
    if (limit.term == SpecTerm::Sigma) {
        if (odr == nullptr) {
            fail(file, v, path, "a per-sample noise needs the output data rate: \"odr_hz\"");
        }
        limit.odrHz = positiveNumber(file, *odr, path + ".odr_hz");
    } else if (odr != nullptr) {
        fail(file, *odr, path + ".odr_hz", "only the per-sample noise (sigma) has a data rate");
    }
    if (const io::JsonValue* note = v.find("note")) {
        limit.note = stringOf(file, *note, path + ".note");
    }
    return limit;
}

} // namespace

const SpecLimit* Spec::limit(SpecTerm term, std::string_view axis) const noexcept {
    const SpecLimit* general = nullptr;
    for (const SpecLimit& l : limits) {
        if (l.term != term) {
            continue;
        }
        if (!l.axis.empty() && l.axis == axis) {
            return &l;
        }
        if (l.axis.empty()) {
            general = &l;
        }
    }
    return general;
}

std::string_view specTermName(SpecTerm term) noexcept {
    constexpr std::string_view names[] = {"Q", "N", "B", "K", "R", "sigma"};
    return names[static_cast<int>(term)];
}

std::optional<SpecTerm> parseSpecTerm(std::string_view name) noexcept {
    for (SpecTerm t :
         {SpecTerm::Q, SpecTerm::N, SpecTerm::B, SpecTerm::K, SpecTerm::R, SpecTerm::Sigma}) {
        if (specTermName(t) == name) {
            return t;
        }
    }
    return std::nullopt;
}

std::optional<noise::NoiseTerm> noiseTerm(SpecTerm term) noexcept {
    if (term == SpecTerm::Sigma) {
        return std::nullopt;
    }
    return static_cast<noise::NoiseTerm>(static_cast<int>(term));
}

std::optional<double> unitFactor(Sensor sensor, SpecTerm term, std::string_view unit) {
    const std::string wanted = normalised(unit);
    for (const NamedFactor& f : termUnitList(sensor, term)) {
        if (normalised(f.unit) == wanted) {
            return f.factor;
        }
    }
    return std::nullopt;
}

std::string knownUnits(Sensor sensor, SpecTerm term) {
    std::string text;
    std::vector<std::string> seen;
    for (const NamedFactor& f : termUnitList(sensor, term)) {
        if (std::find(seen.begin(), seen.end(), normalised(f.unit)) != seen.end()) {
            continue;
        }
        seen.push_back(normalised(f.unit));
        text += (text.empty() ? "" : ", ") + f.unit;
    }
    return text;
}

Spec parseSpec(std::string_view text, const std::string& file) {
    const io::JsonValue root = io::parseJson(text, file);
    if (root.kind != io::JsonValue::Kind::Object) {
        throw io::InputError(file, root.line, root.column,
                             "a specification is a JSON object {\"name\", \"sensor\", \"limits\"}");
    }
    for (const auto& [k, member] : root.members) {
        if (k != "name" && k != "sensor" && k != "limits" && k != "datasheet" && k != "note") {
            fail(file, member, k, "unknown key (name, sensor, limits, datasheet, note)");
        }
    }
    for (const char* required : {"name", "sensor", "limits"}) {
        if (root.find(required) == nullptr) {
            throw io::InputError(file, root.line, root.column,
                                 std::string("key ") + required + ": missing");
        }
    }
    Spec spec;
    spec.file = file;
    spec.name = stringOf(file, *root.find("name"), "name");
    spec.sensor = sensorOfSpec(file, *root.find("sensor"));
    if (const io::JsonValue* d = root.find("datasheet")) {
        spec.datasheet = stringOf(file, *d, "datasheet");
    }
    const io::JsonValue& limits = *root.find("limits");
    if (limits.kind != io::JsonValue::Kind::Object || limits.members.empty()) {
        fail(file, limits, "limits", "must be an object with at least one term");
    }
    for (const auto& [key, v] : limits.members) {
        spec.limits.push_back(parseLimit(file, spec.sensor, key, v));
    }
    return spec;
}

std::vector<std::string> shippedSpecs(const std::vector<std::string>& dirs) {
    std::vector<std::string> names;
    for (const std::string& dir : dirs) {
        std::error_code ec;
        for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
            if (entry.path().extension() == ".json") {
                const std::string stem = entry.path().stem().string();
                if (std::find(names.begin(), names.end(), stem) == names.end()) {
                    names.push_back(stem);
                }
            }
        }
    }
    std::sort(names.begin(), names.end());
    return names;
}

Spec loadSpec(const std::string& nameOrPath, const std::vector<std::string>& dirs) {
    std::filesystem::path path = nameOrPath;
    std::error_code ec;
    const bool isFile = std::filesystem::is_regular_file(path, ec) || path.extension() == ".json" ||
                        nameOrPath.find('/') != std::string::npos;
    if (!isFile) {
        path.clear();
        const std::string wanted = normalised(nameOrPath);
        for (const std::string& dir : dirs) {
            for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
                if (entry.path().extension() == ".json" &&
                    normalised(entry.path().stem().string()) == wanted) {
                    path = entry.path();
                    break;
                }
            }
            if (!path.empty()) {
                break;
            }
        }
        if (path.empty()) {
            std::string known;
            for (const std::string& n : shippedSpecs(dirs)) {
                known += (known.empty() ? "" : ", ") + n;
            }
            throw io::InputError("--spec " + nameOrPath +
                                 ": no such file and no shipped spec of "
                                 "that name (shipped: " +
                                 (known.empty() ? "none found" : known) + ")");
        }
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw io::InputError(path.string(), 0, 0, "cannot read the specification");
    }
    std::ostringstream text;
    text << in.rdbuf();
    return parseSpec(text.str(), path.string());
}

} // namespace imutester::judge
