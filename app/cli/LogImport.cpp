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

std::string number(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.17g", v);
    return buffer;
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
    LogImport r;
    r.log = logs::readTopic(path, read);
    r.timing = logs::repairTiming(r.log);
    io::TextTable& t = r.table;
    t.source = path;
    const bool named = !read.columns.empty();
    for (std::size_t k = 0; k < r.log.info.size(); ++k) {
        const logs::LogColumn& c = r.log.info[k];
        t.fileColumns.push_back(named ? read.columns[k] : (c.axis.empty() ? c.name : c.axis));
    }
    t.columns = r.log.columns;
    if (withTimeUs) {
        t.fileColumns.push_back("t_us");
        t.columns.emplace_back();
        for (const double s : r.log.time) {
            t.columns.back().push_back(s * 1e6);
        }
    }
    t.names = t.fileColumns;
    t.rows = r.log.rows();
    t.header.push_back("format: " + std::string(logs::formatName(r.log.format)));
    t.header.push_back("topic: " + r.log.topic);
    if (r.timing.rateHz > 0.0) {
        t.header.push_back("rate_hz: " + number(r.timing.rateHz));
    }
    for (std::size_t k = 0; k < r.log.info.size(); ++k) {
        if (!r.log.info[k].unit.empty()) {
            t.header.push_back("unit_" + t.names[k] + ": " + r.log.info[k].unit);
        }
    }
    t.warnings = r.log.warnings;
    t.warnings.push_back("read " + std::to_string(t.rows) + " samples of topic " + r.log.topic +
                         " (" + r.log.type + "), " + number(r.timing.rateHz) +
                         " Hz from the timestamps (" + r.log.timeSource + ")");
    for (const std::string& a : r.timing.actions) {
        t.warnings.push_back("timing: " + a);
    }
    for (const logs::TimingGap& g : r.timing.gapList) {
        t.annotations.push_back({g.row, "gap of " + number(g.durationS) + " s"});
    }
    for (const logs::LogGap& g : r.log.gaps) {
        const auto row = static_cast<std::size_t>(
            std::lower_bound(r.log.time.begin(), r.log.time.end(), g.atS) - r.log.time.begin());
        t.annotations.push_back({row, g.reason});
    }
    std::sort(
        t.annotations.begin(), t.annotations.end(),
        [](const io::TableAnnotation& a, const io::TableAnnotation& b) { return a.row < b.row; });
    return r;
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
