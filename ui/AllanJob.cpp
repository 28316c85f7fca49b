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

std::shared_ptr<const std::vector<double>> channelSamples(const AllanChannelInput& channel,
                                                          std::size_t limit) {
    if (channel.samples) {
        return channel.samples;
    }
    if (!channel.store || channel.column < 0) {
        return nullptr;
    }
    auto values = std::make_shared<std::vector<double>>(std::min(limit, channel.store->rows()));
    channel.store->read(static_cast<std::size_t>(channel.column), 0, std::span<double>(*values));
    if (channel.scale != 1.0) {
        for (double& v : *values) {
            v *= channel.scale;
        }
    }
    return values;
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
        // A store column is read here and dropped after its channel: one column in memory.
        std::shared_ptr<const std::vector<double>> samples;
        try {
            samples = channelSamples(channel);
        } catch (const std::exception& e) {
            r.error = e.what();
            out.channels.push_back(std::move(r));
            continue;
        }
        if (!samples) {
            continue;
        }
        try {
            const allan::AveragingGrid grid = allan::parseAveragingGrid(settings.grid);
            r.deviation = allan::computeDeviation(*samples, settings.kind, settings.tau0, grid,
                                                  options, settings.range);
        } catch (const std::exception& e) {
            // Too few samples for the grid is normal early in a recording: reported, not fatal.
            r.error = e.what();
        }
        fitNoiseTerms(r, *samples, settings.tau0);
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
        std::vector<std::shared_ptr<const std::vector<double>>> held;
        std::vector<std::string> names;
        std::vector<std::string> units;
        for (const AllanChannelInput* channel : group) {
            try {
                held.push_back(channelSamples(*channel, kOversamplingRows));
            } catch (const std::exception&) {
                return; // the channel's own error is in its result
            }
            axes.emplace_back(*held.back());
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
            if (channel.sensor == sensor && (channel.samples || channel.store)) {
                group.push_back(&channel);
            }
        }
        analyse(sensor, group, {});
    }
    for (const AllanChannelInput& channel : channels) {
        if (channel.sensor == Sensor::Other && (channel.samples || channel.store)) {
            analyse(Sensor::Other, {&channel}, channel.name);
        }
    }
    return out;
}

} // namespace imutester::ui
