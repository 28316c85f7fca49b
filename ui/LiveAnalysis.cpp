#include "LiveAnalysis.h"

#include "DataSet.h"
#include "SensorOversampling.h"

#include <algorithm>
#include <cmath>

namespace imutester::ui {
namespace {

const char* unitOf(Sensor sensor, bool physical) noexcept {
    return physical ? physicalUnit(sensor) : "counts";
}

bool sameSettings(const AllanSettings& a, const AllanSettings& b) {
    return a.statistic == b.statistic && a.grid == b.grid && a.tau0 == b.tau0;
}

} // namespace

AllanJobResult LiveAnalysis::run(const LiveAnalysisRequest& request) {
    // 1. History.
    for (const protocol::Sample& s : request.samples) {
        if (times_.empty()) {
            t0Us_ = s.tUs;
        }
        times_.push_back(static_cast<double>(s.tUs - t0Us_) * 1e-6);
        for (std::size_t k = 0; k < protocol::kAxisCount; ++k) {
            history_[k].push_back(static_cast<std::int32_t>(s.axes[k]));
        }
    }
    const std::size_t total = times_.size();
    const std::size_t fresh = request.samples.size();

    // 2. Engines: rebuilt from the history when what they compute changed.
    std::vector<std::string> current;
    for (const Engine& e : engines_) {
        current.push_back(e.channel);
    }
    const bool rebuild = !haveEngines_ || !sameSettings(engineSettings_, request.settings) ||
                         current != request.channels;
    const allan::AveragingGrid grid = allan::parseAveragingGrid(request.settings.grid);
    std::vector<double> chunk;
    auto feed = [&](Engine& e, std::size_t from) {
        const std::vector<std::int32_t>& h = history_[e.axis];
        for (std::size_t at = from; at < total; at += 65536) {
            const std::size_t end = std::min(total, at + 65536);
            chunk.assign(h.begin() + static_cast<std::ptrdiff_t>(at),
                         h.begin() + static_cast<std::ptrdiff_t>(end));
            e.deviation->append(chunk);
        }
    };
    if (rebuild) {
        engines_.clear();
        for (const std::string& name : request.channels) {
            const auto it =
                std::find(protocol::kAxisNames.begin(), protocol::kAxisNames.end(), name);
            if (it == protocol::kAxisNames.end()) {
                continue; // |B| and unknown names have no raw history of their own
            }
            Engine e;
            e.channel = name;
            e.axis = static_cast<std::size_t>(it - protocol::kAxisNames.begin());
            e.deviation = std::make_unique<streaming::RunningDeviation>(
                request.settings.statistic, grid, request.settings.tau0);
            feed(e, 0);
            engines_.push_back(std::move(e));
        }
        engineSettings_ = request.settings;
        haveEngines_ = true;
    } else {
        for (Engine& e : engines_) {
            feed(e, total - fresh);
        }
    }

    // 3. Curves, scaled to physical units (every statistic is linear in the data).
    AllanJobResult out;
    out.generation = request.generation;
    out.settings = request.settings;
    for (Engine& e : engines_) {
        AllanChannelResult r;
        r.name = e.channel;
        const Sensor sensor = sensorOf(e.channel);
        r.unit = unitOf(sensor, request.physicalUnits);
        r.deviation = e.deviation->result();
        const double scale = request.physicalUnits ? countScale(sensor, request.scale) : 1.0;
        for (allan::DeviationPoint& p : r.deviation.points) {
            p.dev *= scale;
            p.devLow *= scale;
            p.devHigh *= scale;
        }
        if (r.deviation.points.empty()) {
            r.error = "not enough samples yet";
        }
        out.channels.push_back(std::move(r));
    }
    const auto now = std::chrono::steady_clock::now();
    const bool refit = rebuild || lastFitPhysical_ != request.physicalUnits ||
                       now - lastFit_ > std::chrono::seconds(10) ||
                       lastFits_.size() != out.channels.size();
    if (refit) {
        lastFits_.clear();
        std::vector<double> rate;
        for (std::size_t c = 0; c < engines_.size(); ++c) {
            const Engine& e = engines_[c];
            const double scale =
                request.physicalUnits ? countScale(sensorOf(e.channel), request.scale) : 1.0;
            rate.resize(total);
            for (std::size_t i = 0; i < total; ++i) {
                rate[i] = history_[e.axis][i] * scale;
            }
            AllanChannelResult fit;
            fitNoiseTerms(fit, rate, request.settings.tau0);
            lastFits_.push_back(std::move(fit));
        }
        lastFit_ = now;
        lastFitPhysical_ = request.physicalUnits;
    }
    for (std::size_t c = 0; c < out.channels.size() && c < lastFits_.size(); ++c) {
        out.channels[c].fit = lastFits_[c].fit;
        out.channels[c].fitError = lastFits_[c].fitError;
    }

    // 4. Oversampling verdicts over the most recent window.
    const std::size_t begin = total > kRepeatWindow ? total - kRepeatWindow : 0;
    const std::size_t n = total - begin;
    if (n >= 64) {
        for (const Sensor sensor :
             {Sensor::Accelerometer, Sensor::Gyroscope, Sensor::Magnetometer}) {
            std::array<std::vector<double>, 3> axes;
            std::vector<std::string> names;
            std::vector<std::string> units;
            const std::size_t first = sensor == Sensor::Accelerometer ? 0
                                      : sensor == Sensor::Gyroscope   ? 3
                                                                      : 6;
            const double scale = request.physicalUnits ? countScale(sensor, request.scale) : 1.0;
            std::vector<std::span<const double>> spans;
            for (std::size_t k = 0; k < 3; ++k) {
                axes[k].resize(n);
                for (std::size_t i = 0; i < n; ++i) {
                    axes[k][i] = history_[first + k][begin + i] * scale;
                }
                spans.emplace_back(axes[k]);
                names.emplace_back(protocol::kAxisNames[first + k]);
                units.emplace_back(unitOf(sensor, request.physicalUnits));
            }
            const std::span<const double> times(times_.data() + begin, n);
            out.sensors.push_back(analyseSensor(sensor, spans, names, units, request.settings.tau0,
                                                times, request.settings));
        }
    }
    return out;
}

} // namespace imutester::ui
