#include "AllanJob.h"

#include "io/InputError.h"

#include <exception>

namespace imutester::ui {

void fitNoiseTerms(AllanChannelResult& result, std::span<const double> rate, double tau0) {
    try {
        result.fit = noise::fitNoiseModel(rate, tau0);
    } catch (const std::exception& e) {
        result.fit.reset();
        result.fitError = e.what();
    }
}

AllanJobResult runAllanJob(std::uint64_t generation, const AllanSettings& settings,
                           const std::vector<AllanChannelInput>& channels,
                           const std::atomic<bool>* cancel) {
    AllanJobResult out;
    out.generation = generation;
    out.settings = settings;
    allan::DeviationOptions options;
    options.statistic = settings.statistic;
    options.confidence = settings.confidence;
    options.threads = settings.threads;
    for (const AllanChannelInput& channel : channels) {
        if (!channel.analyse) {
            continue;
        }
        if (cancel != nullptr && cancel->load(std::memory_order_relaxed)) {
            out.cancelled = true;
            return out;
        }
        AllanChannelResult r;
        r.name = channel.name;
        r.unit = channel.unit;
        try {
            const allan::AveragingGrid grid = allan::parseAveragingGrid(settings.grid);
            r.deviation = allan::computeDeviation(*channel.samples, settings.kind, settings.tau0,
                                                  grid, options, settings.range);
        } catch (const std::exception& e) {
            // Too few samples for the grid is normal early in a recording: reported, not fatal.
            r.error = e.what();
        }
        fitNoiseTerms(r, *channel.samples, settings.tau0);
        out.channels.push_back(std::move(r));
    }
    // Oversampling, on every channel of the source (issue 15: the trap is any sensor's, whatever
    // its columns are called): the axes of a known sensor together (one output data rate), each
    // channel of no known sensor on its own.
    const auto analyse = [&](Sensor sensor, const std::vector<const AllanChannelInput*>& group,
                             std::string label) {
        if (group.empty() || (cancel != nullptr && cancel->load())) {
            return;
        }
        std::vector<std::span<const double>> axes;
        std::vector<std::string> names;
        std::vector<std::string> units;
        for (const AllanChannelInput* channel : group) {
            axes.emplace_back(*channel->samples);
            names.push_back(channel->name);
            units.push_back(channel->unit);
        }
        SensorOversampling s =
            analyseSensor(sensor, axes, names, units, settings.tau0, {}, settings);
        s.label = std::move(label);
        out.sensors.push_back(std::move(s));
    };
    for (const Sensor sensor : {Sensor::Accelerometer, Sensor::Gyroscope, Sensor::Magnetometer}) {
        std::vector<const AllanChannelInput*> group;
        for (const AllanChannelInput& channel : channels) {
            if (channel.sensor == sensor && channel.samples) {
                group.push_back(&channel);
            }
        }
        analyse(sensor, group, {});
    }
    for (const AllanChannelInput& channel : channels) {
        if (channel.sensor == Sensor::Other && channel.samples) {
            analyse(Sensor::Other, {&channel}, channel.name);
        }
    }
    return out;
}

} // namespace imutester::ui
