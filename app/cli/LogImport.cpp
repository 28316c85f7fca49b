#include "LogImport.h"

#include "io/InputError.h"
#include "logs/LogReader.h"
#include "store/SampleStore.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <random>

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

LogImport loadLog(const std::string& path, const ArgParser& args, bool withTimeUs) {
    logs::ReadOptions read;
    read.topic = args.valueOr("topic", "");
    read.columns = selectors(args);
    if (const auto unit = args.value("time-unit")) {
        read.csvTimeUnit = logs::parseTimeUnit(*unit);
        if (!read.csvTimeUnit) {
            throw io::InputError("--time-unit must be ns, us, ms or s, got " + *unit);
        }
    }
    return logs::loadLog(path, read, withTimeUs);
}

store::ImportedTable importLog(const std::string& path, const ArgParser& args) {
    LogImport r = loadLog(path, args);
    std::vector<store::ColumnSpec> specs;
    for (const std::string& name : r.table.fileColumns) {
        specs.push_back({name, store::ValueType::Float64});
    }
    std::random_device seed;
    const std::string folder =
        (std::filesystem::temp_directory_path() /
         ("imutester-log-" + std::to_string(seed()) + std::to_string(seed())))
            .string();
    std::shared_ptr<const store::SampleStore> store;
    {
        store::StoreWriter writer(folder, specs);
        for (std::size_t row = 0; row < r.table.rows; ++row) {
            for (std::size_t c = 0; c < specs.size(); ++c) {
                writer.put(c, r.table.columns[c][row]);
            }
            writer.endRow();
        }
        writer.finish();
        store = writer.store();
    }
    // The store keeps its files open; their names go now, so nothing stays on disk.
    std::error_code ec;
    std::filesystem::remove_all(folder, ec);
    store::ImportedTable imported;
    imported.store = store;
    imported.table = std::move(r.table);
    imported.table.columns.clear();
    return imported;
}

} // namespace imutester::cli
