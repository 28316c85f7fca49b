#include "LogImport.h"

#include "io/InputError.h"
#include "logs/LogReader.h"
#include "logstore/LogStore.h"

#include <algorithm>

namespace imutester::cli {
namespace {

std::vector<std::string> selectors(const ArgParser& args) {
    std::vector<std::string> out;
    for (const char* option : {"column", "columns", "accel-column"}) {
        const auto v = args.value(option);
        if (!v) {
            continue;
        }
        std::size_t start = 0;
        while (start <= v->size()) {
            const auto comma = v->find(',', start);
            const std::string s = v->substr(start, comma - start);
            if (!s.empty() && std::find(out.begin(), out.end(), s) == out.end() &&
                !(s.size() < 4 && std::all_of(s.begin(), s.end(), ::isdigit))) {
                out.push_back(s);
            }
            if (comma == std::string::npos) {
                break;
            }
            start = comma + 1;
        }
    }
    return out;
}

} // namespace

std::vector<OptionSpec> logOptions() {
    return {
        {"topic", true, "NAME", "topic of a ULog/bag/MCAP/db3 log (default: its IMU topic)"},
        {"time-unit", true, "ns|us|ms|s", "unit of a CSV log's timestamps (default: detected)"}};
}

logs::ReadOptions readOptions(const ArgParser& args) {
    logs::ReadOptions read;
    read.topic = args.valueOr("topic", "");
    read.columns = selectors(args);
    if (const auto unit = args.value("time-unit")) {
        read.csvTimeUnit = logs::parseTimeUnit(*unit);
        if (!read.csvTimeUnit) {
            throw io::InputError("--time-unit must be ns, us, ms or s, got " + *unit);
        }
    }
    return read;
}

LogImport loadLog(const std::string& path, const ArgParser& args, bool withTimeUs) {
    return logs::loadLog(path, readOptions(args), withTimeUs);
}

store::ImportedTable importLog(const std::string& path, const ArgParser& args,
                               const store::ImportOptions& options) {
    return logstore::importLog(path, readOptions(args), options);
}

} // namespace imutester::cli
