// imutester-cli fit: the IEEE Std 952 noise terms of one column, with units, uncertainties and
// the classic slope readings; optionally the Kalibr / VINS imu.yaml from a gyro and an
// accelerometer column.
#include "CliSupport.h"
#include "Command.h"
#include "LogImport.h"

#include "allan/PhaseSeries.h"
#include "io/InputError.h"
#include "io/JsonWriter.h"
#include "noise/KalibrWriter.h"
#include "noise/NoiseModelFit.h"
#include "noise/NoiseUnits.h"
#include "noise/SlopeReadings.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <ostream>
#include <span>

namespace imutester::cli {
namespace {

constexpr const char* kSynopsis =
    "fit FILE [--column NAME|INDEX] [--rate HZ | --tau0 S] [--sensor gyro|accel|mag] "
    "[--units deg/s|rad/s|g|m/s2|gauss|uT] [--scale X] [--tau-min S] [--tau-max S] "
    "[--format text|json] [--output PATH] "
    "[--kalibr imu.yaml --accel-column NAME [--accel-file FILE] [--accel-units g|m/s2] "
    "[--accel-scale X]]";

// One column made ready for the fit: physical units, sample period, where each came from.
struct Channel {
    std::string file;
    std::string column;
    allan::LargeVector samples;
    noise::Sensor sensor = noise::Sensor::Gyroscope;
    noise::RateUnit unit = noise::RateUnit::DegPerSecond;
    double scale = 1.0;
    std::string scaleSource = "none";
    std::string unitSource = "default";
    double tau0 = 0.0;
    std::string periodSource;
};

std::optional<noise::Sensor> sensorFromColumn(const std::string& name) {
    // The board's recordings: ax ay az, gx gy gz, mx my mz.
    if (name.size() == 2 && (name[1] == 'x' || name[1] == 'y' || name[1] == 'z')) {
        if (name[0] == 'g') {
            return noise::Sensor::Gyroscope;
        }
        if (name[0] == 'a') {
            return noise::Sensor::Accelerometer;
        }
        if (name[0] == 'm') {
            return noise::Sensor::Magnetometer;
        }
    }
    return std::nullopt;
}

double headerNumber(const io::TextTable& table, const std::string& key) {
    const std::string text = table.headerValue(key);
    if (text.empty()) {
        return 0.0;
    }
    const double v = parseFiniteNumber(text, table.source + ": header " + key);
    if (!(v > 0.0)) {
        throw io::InputError(table.source, 0, 0, "header " + key + " must be positive");
    }
    return v;
}

// The sample period: --rate/--tau0, else the device timestamps (t_us), else the header.
void choosePeriod(const ArgParser& args, const store::ImportedTable& imported, Channel& ch) {
    const io::TextTable& table = imported.table;
    if (args.has("rate") || args.has("tau0")) {
        ch.tau0 = samplePeriod(args, &table);
        ch.periodSource = args.has("rate") ? "--rate" : "--tau0";
        return;
    }
    const auto t = std::find(table.names.begin(), table.names.end(), "t_us");
    if (t != table.names.end() && table.rows >= 2) {
        // Only the first and the last time stamp: the column is not read whole.
        const auto column = static_cast<std::size_t>(t - table.names.begin());
        double first = 0.0;
        double last = 0.0;
        imported.store->read<double>(column, 0, std::span<double>(&first, 1));
        imported.store->read<double>(column, table.rows - 1, std::span<double>(&last, 1));
        const double span = last - first;
        if (!(span > 0.0)) {
            throw io::InputError(table.source, 0, 0,
                                 "t_us does not increase: give the rate with --rate HZ");
        }
        // The mean period over the whole recording, from the device's clock (gaps, if any,
        // are the recording's to report; the fit assumes evenly spaced samples).
        ch.tau0 = span * 1e-6 / static_cast<double>(table.rows - 1);
        ch.periodSource = "t_us timestamps";
        return;
    }
    const double fallback = samplePeriod(args, &table, 0.0);
    if (fallback > 0.0) {
        ch.tau0 = fallback;
        ch.periodSource = "header";
        return;
    }
    if (const double poll = headerNumber(table, "poll_hz"); poll > 0.0) {
        ch.tau0 = 1.0 / poll;
        ch.periodSource = "header poll_hz";
        return;
    }
    throw io::InputError(table.source, 0, 0,
                         "no sample rate in the file: give --rate HZ (noise terms depend on it)");
}

Channel loadChannel(const ArgParser& args, const std::string& path, const std::string& column,
                    const std::string& sensorOption, const std::string& unitOption,
                    const std::string& scaleOption, std::ostream& err) {
    // Through the store: only the column fitted is read into memory.
    const store::ImportedTable imported = importFile(path, &args);
    const io::TextTable& table = imported.table;
    Channel ch;
    ch.file = table.source;
    std::size_t index = 0;
    if (!column.empty()) {
        index = table.indexOf(column);
    } else {
        // Default: the first column that is not the device's counter or clock.
        while (index + 1 < table.names.size() && io::isCounterOrClock(table.names[index])) {
            ++index;
        }
    }
    ch.column = table.names[index];
    ch.samples = readColumn(imported, index);

    std::optional<noise::Sensor> sensor;
    if (args.has(sensorOption)) {
        sensor = noise::parseSensor(args.choiceOr(sensorOption, {"gyro", "accel", "mag"}, "gyro"));
    }
    std::optional<noise::RateUnit> unit;
    if (args.has(unitOption)) {
        unit = noise::parseRateUnit(
            args.choiceOr(unitOption, {"deg/s", "rad/s", "g", "m/s2", "gauss", "uT"}, "deg/s"));
        if (sensor && noise::sensorOf(*unit) != *sensor) {
            throw io::InputError("--" + unitOption + " " + std::string(noise::rateUnitName(*unit)) +
                                 " is not a unit of a " + std::string(noise::sensorName(*sensor)));
        }
        ch.unitSource = "--" + unitOption;
    } else if (const std::string own = table.headerValue("unit_" + ch.column); !own.empty()) {
        // A log's column in the unit its format defines (LogImport: rad/s, m/s^2, gauss).
        unit = noise::parseRateUnit(own == "m/s^2" ? "m/s2" : own);
        if (!unit) {
            throw io::InputError(table.source, 0, 0,
                                 "column " + ch.column + " is in " + own + ": give --" +
                                     unitOption + " and --" + scaleOption + " (tesla: --" +
                                     unitOption + " uT --" + scaleOption + " 1e6)");
        }
        ch.unitSource = "file";
    }
    if (!sensor) {
        sensor = unit ? noise::sensorOf(*unit) : sensorFromColumn(ch.column);
    }
    ch.sensor = sensor.value_or(noise::Sensor::Gyroscope);
    ch.unit = unit.value_or(noise::defaultUnit(ch.sensor));

    if (args.has(scaleOption)) {
        ch.scale = args.numberOr(scaleOption, 1.0);
        if (!(ch.scale > 0.0) || !std::isfinite(ch.scale)) {
            throw io::InputError("--" + scaleOption + " must be a positive number");
        }
        ch.scaleSource = "--" + scaleOption;
    } else {
        // Raw counts in a recording: its header gives the LSB size (core/recording writes
        // gyro_scale_dps_per_lsb, accel_scale_g_per_lsb, mag_scale_gauss_per_lsb; a per-column
        // scale_<column> wins). The scaled values are in deg/s, g, gauss.
        const char* sensorKey = ch.sensor == noise::Sensor::Gyroscope ? "gyro_scale_dps_per_lsb"
                                : ch.sensor == noise::Sensor::Accelerometer
                                    ? "accel_scale_g_per_lsb"
                                    : "mag_scale_gauss_per_lsb";
        std::string key = "scale_";
        key += ch.column;
        double s = headerNumber(table, key);
        if (!(s > 0.0) && sensorFromColumn(ch.column)) {
            key = sensorKey;
            s = headerNumber(table, key);
        }
        if (s > 0.0) {
            if (unit && *unit != noise::defaultUnit(ch.sensor)) {
                throw io::InputError(
                    table.source, 0, 0,
                    "header " + key + " scales counts to " +
                        std::string(noise::rateUnitName(noise::defaultUnit(ch.sensor))) +
                        ": drop --" + unitOption + " or give --" + scaleOption);
            }
            ch.scale = s;
            ch.scaleSource = "header " + key;
            ch.unit = noise::defaultUnit(ch.sensor);
            ch.unitSource = "header " + key;
        }
    }
    if (ch.scale != 1.0) {
        for (double& v : ch.samples) {
            v *= ch.scale;
        }
    }
    choosePeriod(args, imported, ch);
    reportWarnings(table, err);
    return ch;
}

noise::NoiseModelFit fitChannel(const Channel& ch, const noise::NoiseFitOptions& options) {
    try {
        return noise::fitNoiseModel(ch.samples, ch.tau0, options);
    } catch (const io::InputError& e) {
        std::string reason = "column " + ch.column + ": ";
        reason += e.what();
        throw io::InputError(ch.file, 0, 0, reason);
    }
}

void writeTerms(io::JsonWriter& json, const Channel& ch, const noise::NoiseModelFit& fit) {
    json.key("terms").beginObject();
    for (noise::NoiseTerm term : noise::kNoiseTerms) {
        const noise::TermEstimate& e = fit[term];
        const noise::TermUnits u = noise::termUnits(ch.sensor, ch.unit, term);
        json.key(noise::termName(term))
            .beginObject()
            .field("value", e.value * u.primary.factor)
            .field("sigma", e.sigma * u.primary.factor)
            .field("unit", u.primary.unit)
            .field("resolved", e.resolved)
            .field("upper_limit", e.upperLimit * u.primary.factor)
            .field("density", e.value * u.secondary.factor)
            .field("density_sigma", e.sigma * u.secondary.factor)
            .field("density_unit", u.secondary.unit);
        if (term == noise::NoiseTerm::N) {
            json.field("per_sample_sigma", noise::perSampleSigma(e.value, 1.0 / fit.tau0))
                .field("per_sample_unit", noise::rateUnitName(ch.unit));
        }
        json.endObject();
    }
    json.endObject();
}

void writeSlopes(io::JsonWriter& json, const Channel& ch, const noise::SlopeReadings& s) {
    json.key("slope_readings").beginObject();
    for (const noise::SlopeReading* r : {&s.N, &s.B, &s.K}) {
        const noise::TermUnits u = noise::termUnits(ch.sensor, ch.unit, r->term);
        json.key(noise::termName(r->term)).beginObject().field("found", r->found);
        if (r->found) {
            json.field("value", r->value * u.primary.factor)
                .field("unit", u.primary.unit)
                .field("density", r->value * u.secondary.factor)
                .field("density_unit", u.secondary.unit)
                .field("slope", r->slope)
                .field("tau", r->tau)
                .field("local_slope", r->localSlope)
                .field("read_at_tau", r->readAtTau);
            json.key("tau_range").beginArray().value(r->tauLow).value(r->tauHigh).endArray();
        }
        json.endObject();
    }
    json.endObject();
}

std::string formatJson(const Channel& ch, const noise::NoiseModelFit& fit,
                       const noise::SlopeReadings& slopes) {
    io::JsonWriter json;
    json.beginObject()
        .field("file", ch.file)
        .field("column", ch.column)
        .field("sensor", noise::sensorName(ch.sensor))
        .field("units", noise::rateUnitName(ch.unit))
        .field("units_source", ch.unitSource)
        .field("scale", ch.scale)
        .field("scale_source", ch.scaleSource)
        .field("rate_hz", 1.0 / fit.tau0)
        .field("rate_source", ch.periodSource)
        .field("samples", fit.samples);
    writeTerms(json, ch, fit);
    writeSlopes(json, ch, slopes);
    json.key("tau_range").beginArray().value(fit.tauMin).value(fit.tauMax).endArray();
    json.key("fit")
        .beginObject()
        .field("method", "GLS on octave OAVAR, non-negative, OAVAR covariance model")
        .field("chi_square", fit.chiSquare)
        .field("degrees_of_freedom", fit.degreesOfFreedom)
        .field("uncertainty_scale", fit.uncertaintyScale)
        .field("iterations", fit.iterations)
        .endObject();
    json.key("points").beginArray();
    for (const noise::FitPoint& p : fit.points) {
        json.beginObject()
            .field("tau", p.tau)
            .field("m", p.m)
            .field("oadev", std::sqrt(p.variance))
            .field("model", std::sqrt(p.model))
            .field("edf", p.edf)
            .endObject();
    }
    json.endArray().endObject();
    return json.str() + '\n';
}

std::string number(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.4g", v);
    return buffer;
}

std::string formatText(const Channel& ch, const noise::NoiseModelFit& fit,
                       const noise::SlopeReadings& slopes) {
    std::string t = ch.file + " column " + ch.column + ": " +
                    std::string(noise::sensorName(ch.sensor)) + " in " +
                    std::string(noise::rateUnitName(ch.unit)) + ", " + std::to_string(fit.samples) +
                    " samples at " + number(1.0 / fit.tau0) + " Hz (" + ch.periodSource + ")\n";
    t += "IEEE 952 fit over tau " + number(fit.tauMin) + " .. " + number(fit.tauMax) +
         " s (68 % uncertainties):\n";
    for (noise::NoiseTerm term : noise::kNoiseTerms) {
        const noise::TermEstimate& e = fit[term];
        const noise::TermUnits u = noise::termUnits(ch.sensor, ch.unit, term);
        std::string line = "  ";
        line += noise::termName(term);
        line += "  ";
        if (e.resolved) {
            line += number(e.value * u.primary.factor) + " +- " +
                    number(e.sigma * u.primary.factor) + " " + u.primary.unit + "   (" +
                    number(e.value * u.secondary.factor) + " " + u.secondary.unit + ")";
        } else {
            line += "not resolved (< " + number(e.upperLimit * u.primary.factor) + " " +
                    u.primary.unit + ")";
        }
        t += line + "   " + std::string(noise::termDescription(term)) + "\n";
    }
    t += "Slope readings:\n";
    for (const noise::SlopeReading* r : {&slopes.N, &slopes.B, &slopes.K}) {
        if (!r->found) {
            continue;
        }
        const noise::TermUnits u = noise::termUnits(ch.sensor, ch.unit, r->term);
        std::string line = "  ";
        line += noise::termName(r->term);
        line += "  " + number(r->value * u.primary.factor) + " " + u.primary.unit +
                "   line at tau " + number(r->tau) + " s, slope within 0.1 over " +
                number(r->tauLow) + " .. " + number(r->tauHigh) + " s\n";
        t += line;
    }
    return t;
}

int run(CommandContext& context) {
    ArgParser args(
        "fit",
        {{"column", true, "NAME|INDEX", "column to fit (default: the first after seq, t_us)"},
         {"rate", true, "HZ", "sample rate (default: t_us timestamps, else the header)"},
         {"tau0", true, "S", "sample period, instead of --rate"},
         {"sensor", true, "gyro|accel|mag", "sensor (default: from the column name gx/ax/mx)"},
         {"units", true, "UNIT",
          "unit of the values after --scale: deg/s (default), rad/s, "
          "g, m/s2, gauss, uT"},
         {"scale", true, "X", "multiply the values by X (default: the recording's LSB size)"},
         {"tau-min", true, "S", "shortest tau fitted (default tau0)"},
         {"tau-max", true, "S", "longest tau fitted (default (N-1)/4 tau0)"},
         {"format", true, "text|json", "output format (default text)"},
         {"output", true, "PATH", "write to PATH instead of standard output"},
         {"kalibr", true, "PATH", "also write Kalibr/VINS imu.yaml (needs --accel-column)"},
         {"accel-column", true, "NAME|INDEX", "accelerometer column for --kalibr"},
         {"accel-file", true, "FILE", "file of --accel-column (default: FILE)"},
         {"accel-units", true, "g|m/s2", "unit of the accelerometer column"},
         {"accel-scale", true, "X", "multiply the accelerometer values by X"},
         logOptions()[0],
         logOptions()[1],
         {"help", false, "", "show this help"}});
    args.parse(context.args);
    if (printHelpIfAsked(args, kSynopsis, context.out)) {
        return kExitOk;
    }
    if (args.positional().size() != 1) {
        throw io::InputError("fit needs exactly one FILE (see --help)");
    }
    const std::string format = args.choiceOr("format", {"text", "json"}, "text");
    noise::NoiseFitOptions options;
    options.tauMin = args.numberOr("tau-min", 0.0);
    options.tauMax = args.numberOr("tau-max", 0.0);
    if (options.tauMin < 0.0 || options.tauMax < 0.0 ||
        (options.tauMax > 0.0 && options.tauMax <= options.tauMin)) {
        throw io::InputError("--tau-min and --tau-max must be positive and ascending");
    }
    if (args.has("kalibr") && !args.has("accel-column")) {
        throw io::InputError("--kalibr needs the accelerometer too: --accel-column NAME "
                             "[--accel-file FILE]");
    }
    if (!args.has("kalibr") && (args.has("accel-column") || args.has("accel-file"))) {
        throw io::InputError("--accel-column and --accel-file are for --kalibr");
    }

    const std::string& path = args.positional()[0];
    const Channel ch = loadChannel(args, path, args.valueOr("column", ""), "sensor", "units",
                                   "scale", context.err);
    const noise::NoiseModelFit fit = fitChannel(ch, options);
    const noise::SlopeReadings slopes =
        noise::readSlopes(allan::PhaseSeries::fromRate(ch.samples, ch.tau0));

    if (args.has("kalibr")) {
        if (ch.sensor != noise::Sensor::Gyroscope) {
            throw io::InputError("--kalibr: --column must be a gyroscope column (got " +
                                 std::string(noise::sensorName(ch.sensor)) + ")");
        }
        // The accelerometer: always an accelerometer, whatever its column is called ("sensor"
        // of this channel is never an option: there is no --accel-sensor).
        Channel a =
            loadChannel(args, args.valueOr("accel-file", path), args.valueOr("accel-column", ""),
                        "accel-sensor", "accel-units", "accel-scale", context.err);
        if (a.sensor != noise::Sensor::Accelerometer) {
            if (args.has("accel-units")) {
                throw io::InputError("--accel-units must be g or m/s2");
            }
            a.sensor = noise::Sensor::Accelerometer;
            a.unit = noise::RateUnit::G;
        }
        const noise::NoiseModelFit accelFit = fitChannel(a, options);
        const noise::KalibrParameters p =
            noise::kalibrParameters(fit, ch.unit, accelFit, a.unit, 1.0 / ch.tau0);
        ArgParser yamlTarget("fit", {{"output", true, "PATH", ""}});
        const std::vector<std::string> target = {"--output", args.valueOr("kalibr", "")};
        yamlTarget.parse(target);
        emit(yamlTarget, context.out, noise::formatKalibrYaml(p));
        for (const std::string& note : p.notes) {
            context.err << "fit: " << note << '\n';
        }
    }
    emit(args, context.out,
         format == "json" ? formatJson(ch, fit, slopes) : formatText(ch, fit, slopes));
    return kExitOk;
}

const bool registered =
    registerCommand({"fit", kSynopsis, "IEEE 952 noise terms (N, B, K, Q, R) with units", &run});

} // namespace
} // namespace imutester::cli
