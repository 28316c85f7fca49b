// imutester-cli simulate KIND ...: generated data sets, reproducible by seed. The kinds register
// themselves (Simulations.h); this file only dispatches on the first word.
#include "Command.h"
#include "Simulations.h"

#include "io/InputError.h"
#include "io/JsonWriter.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <ostream>

namespace imutester::cli {
namespace {

std::vector<SimulationSpec>& simulations() {
    static std::vector<SimulationSpec> kinds;
    return kinds;
}

std::vector<SimulationSpec> sortedSimulations() {
    std::vector<SimulationSpec> sorted = simulations();
    std::sort(sorted.begin(), sorted.end(), [](const SimulationSpec& a, const SimulationSpec& b) {
        return std::strcmp(a.name, b.name) < 0;
    });
    return sorted;
}

std::string knownKinds() {
    std::string list;
    for (const SimulationSpec& s : sortedSimulations()) {
        list += list.empty() ? "" : ", ";
        list += s.name;
    }
    return list;
}

int run(CommandContext& context) {
    if (context.args.empty() || context.args[0] == "--help" || context.args[0] == "-h") {
        std::ostream& out = context.args.empty() ? context.err : context.out;
        out << "Usage: imutester-cli simulate KIND [OPTIONS...]\n\nKinds:\n";
        for (const SimulationSpec& s : sortedSimulations()) {
            std::string name = s.name;
            name.resize(std::max<std::size_t>(name.size() + 1, 10), ' ');
            out << "  " << name << s.summary << "\n      " << s.synopsis << '\n';
        }
        out << "\n'imutester-cli simulate KIND --help' describes a kind's options.\n";
        return context.args.empty() ? kExitBadInput : kExitOk;
    }
    const std::string& kind = context.args[0];
    const auto& kinds = simulations();
    const auto it = std::find_if(kinds.begin(), kinds.end(),
                                 [&](const SimulationSpec& s) { return kind == s.name; });
    if (it == kinds.end()) {
        throw io::InputError("unknown simulation '" + kind + "' (known: " + knownKinds() + ")");
    }
    const std::vector<std::string> rest(context.args.begin() + 1, context.args.end());
    return it->run(context, rest);
}

const bool registered = registerCommand({"simulate", "simulate KIND [OPTIONS...]",
                                         "generate test data sets (see simulate --help)", &run});

} // namespace

bool registerSimulation(const SimulationSpec& spec) {
    simulations().push_back(spec);
    return true;
}

const std::vector<SimulationSpec>& registeredSimulations() {
    return simulations();
}

std::string simulatedTable(std::string header, const std::vector<std::string>& names,
                           const std::vector<std::vector<double>>& columns, double rateHz) {
    std::string text = std::move(header);
    const bool timed = rateHz > 0.0;
    if (timed) {
        text += "# rate_hz: " + io::JsonWriter::number(rateHz) + "\nseq,t_us,";
    }
    for (std::size_t a = 0; a < names.size(); ++a) {
        text += (a > 0 ? "," : "");
        text += names[a];
    }
    text += '\n';
    const std::size_t rows = columns.empty() ? 0 : columns.front().size();
    text.reserve(text.size() + rows * (timed ? 16 : 0) + rows * columns.size() * 20);
    for (std::size_t i = 0; i < rows; ++i) {
        if (timed) {
            text += std::to_string(i);
            text += ',';
            text += std::to_string(std::llround(static_cast<double>(i) * 1e6 / rateHz));
            text += ',';
        }
        for (std::size_t a = 0; a < columns.size(); ++a) {
            text += (a > 0 ? "," : "");
            text += io::JsonWriter::number(columns[a][i]);
        }
        text += '\n';
    }
    return text;
}

} // namespace imutester::cli
