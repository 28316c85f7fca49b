#include "SensorTable.h"

#include "CliSupport.h"
#include "LogImport.h"
#include "analysis/SourceHeader.h"

#include "io/InputError.h"
#include "logs/LogReader.h"
#include "oversampling/OversamplingAnalysis.h"

#include <algorithm>

namespace imutester::cli {
namespace {

std::optional<std::size_t> columnNamed(const io::TextTable& table, const std::string& name) {
    const auto it = std::find(table.names.begin(), table.names.end(), name);
    if (it == table.names.end()) {
        return std::nullopt;
    }
    return static_cast<std::size_t>(it - table.names.begin());
}

} // namespace

std::vector<std::span<const double>> SensorTable::axisSpans() const {
    std::vector<std::span<const double>> out;
    for (const std::size_t k : axes) {
        out.emplace_back(table.columns[k]);
    }
    return out;
}

std::vector<std::string> SensorTable::axisNames() const {
    std::vector<std::string> out;
    for (const std::size_t k : axes) {
        out.push_back(table.names[k]);
    }
    return out;
}

SensorTable loadSensorTable(const std::string& path, const ArgParser& args) {
    SensorTable s;
    s.table = logs::isLogFile(path) ? loadLog(path, args, true).table : io::loadTextTable(path);
    const io::TextTable& t = s.table;
    s.seq = columnNamed(t, "seq");
    s.timeUs = columnNamed(t, "t_us");
    if (args.has("columns")) {
        for (const std::string& selector : args.listOr("columns", {})) {
            const std::size_t k = t.indexOf(selector); // throws naming the file
            if (k == s.seq || k == s.timeUs) {
                throw io::InputError(t.source, 0, 0,
                                     "column '" + selector +
                                         "' is the device's counter or clock, not a sensor axis");
            }
            if (std::find(s.axes.begin(), s.axes.end(), k) != s.axes.end()) {
                throw io::InputError(t.source, 0, 0, "column '" + selector + "' given twice");
            }
            s.axes.push_back(k);
        }
    } else {
        for (std::size_t k = 0; k < t.names.size(); ++k) {
            if (k != s.seq && k != s.timeUs && !t.names[k].starts_with("fresh_")) {
                s.axes.push_back(k);
            }
        }
    }
    // One sensor's axes share their first letter (ax ay az, gx.., mx..): its flags column.
    const char sensor = t.names[s.axes.front()].empty() ? '\0' : t.names[s.axes.front()][0];
    bool oneSensor = t.names[s.axes.front()].size() == 2;
    for (const std::size_t k : s.axes) {
        oneSensor = oneSensor && t.names[k].size() == 2 && t.names[k][0] == sensor;
    }
    if (oneSensor && (sensor == 'a' || sensor == 'g' || sensor == 'm')) {
        s.fresh = columnNamed(t, std::string("fresh_") + sensor);
    }
    if (s.axes.empty()) {
        throw io::InputError(t.source, 0, 0, "no data column besides seq and t_us");
    }
    if (t.rows < 2) {
        throw io::InputError(t.source, 0, 0,
                             "needs at least two samples, has " + std::to_string(t.rows));
    }
    if (s.timeUs) {
        s.timesS = t.columns[*s.timeUs];
        for (double& v : s.timesS) {
            v *= 1e-6;
        }
    }
    if (args.has("rate") || args.has("tau0")) {
        s.pollingPeriod = samplePeriod(args, &t);
        s.periodSource = args.has("rate") ? "--rate" : "--tau0";
        return s;
    }
    if (s.timeUs) {
        const std::span<const double> counter =
            s.seq ? std::span<const double>(t.columns[*s.seq]) : std::span<const double>();
        try {
            s.pollingPeriod = oversampling::pollingPeriodFromTimestamps(s.timesS, counter);
        } catch (const io::InputError& e) {
            throw io::InputError(t.source, 0, 0,
                                 std::string(e.what()) +
                                     " (a board restart?): split the recording or give --rate");
        }
        s.periodSource = "timestamps";
        return s;
    }
    // The rate the file states, read as every command and the window read it.
    if (const std::optional<analysis::SourceRate> rate = analysis::headerRate(t)) {
        s.pollingPeriod = 1.0 / rate->hz;
        s.periodSource = "header";
        return s;
    }
    s.pollingPeriod = 1.0;
    s.periodSource = "default";
    return s;
}

} // namespace imutester::cli
