#pragma once

#include "Command.h"

#include <string>
#include <vector>

namespace imutester::cli {

// A kind of simulation under `imutester-cli simulate KIND ...`. Each kind lives in its own
// Simulate<Kind>.cpp and registers itself at static-initialisation time, as the commands do:
//   const bool registered = registerSimulation({"imu", kSynopsis, "summary", &runSimulateImu});
struct SimulationSpec {
    const char* name;     // the first positional word, e.g. "white"
    const char* synopsis; // one line, e.g. "simulate white --samples N ..."
    const char* summary;  // what it is for
    // args: everything after KIND. Returns the exit status; throws io::InputError for bad input.
    int (*run)(CommandContext& context, const std::vector<std::string>& args);
};

bool registerSimulation(const SimulationSpec& spec);

// The simulations' CSV text: header (comment lines, each ending in '\n'); with rateHz > 0 a
// "# rate_hz" line and the seq and t_us columns; then one column per name, the values in their
// shortest exact form (io::JsonWriter::number).
[[nodiscard]] std::string simulatedTable(std::string header, const std::vector<std::string>& names,
                                         const std::vector<std::vector<double>>& columns,
                                         double rateHz);
[[nodiscard]] const std::vector<SimulationSpec>& registeredSimulations();

} // namespace imutester::cli
