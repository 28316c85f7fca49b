#include "LiveAnalysis.h"

#include "analysis/DataSet.h"
#include "analysis/SensorOversampling.h"

#include "noise/NoiseModelFit.h"
#include "streaming/LiveConfidence.h"

#include <algorithm>
#include <cmath>

namespace imutester::analysis {
namespace {

const char* unitOf(Sensor sensor, bool physical) noexcept {
    return physical ? physicalUnit(sensor) : "counts";
}

bool sameSettings(const AllanSettings& a, const AllanSettings& b) {
    return a.statistic == b.statistic && a.grid == b.grid && a.tau0 == b.tau0;
}

// The fit takes OADEV at octaves: the displayed engine serves when it computes just that.
bool displayServesFit(const AllanSettings& s) {
    return s.statistic == allan::Statistic::Oadev && s.grid == "octave";
}

} // namespace

std::size_t LiveAnalysis::memoryBytes() const noexcept {
    std::size_t bytes = sizeof(*this);
    for (const Engine& e : engines_) {
        bytes += e.deviation ? e.deviation->memoryBytes() : 0;
        bytes += e.fitVariances ? e.fitVariances->memoryBytes() : 0;
    }
    return bytes;
}

namespace {

// The oversampling verdicts over the most recent kRepeatWindow rows.
std::vector<SensorOversampling> recentVerdicts(const store::SampleStore& history,
                                               const LiveAnalysisRequest& request,
                                               std::size_t total) {
    std::vector<SensorOversampling> out;
    const std::size_t begin =
        total > LiveAnalysis::kRepeatWindow ? total - LiveAnalysis::kRepeatWindow : 0;
    const std::size_t n = total - begin;
    const int tColumn = history.columnIndex("t_us");
    if (n >= 64 && tColumn >= 0) {
        std::vector<double> times(n);
        history.read(static_cast<std::size_t>(tColumn), begin, std::span<double>(times));
        const double t0 = times.front();
        for (double& t : times) {
            t = (t - t0) * 1e-6;
        }
        for (const Sensor sensor :
             {Sensor::Accelerometer, Sensor::Gyroscope, Sensor::Magnetometer}) {
            const std::size_t first = sensor == Sensor::Accelerometer ? 0
                                      : sensor == Sensor::Gyroscope   ? 3
                                                                      : 6;
            std::array<std::vector<double>, 3> axes;
            std::vector<std::span<const double>> spans;
            std::vector<std::string> names;
            std::vector<std::string> units;
            const double scale = request.physicalUnits ? countScale(sensor, request.scale) : 1.0;
            bool complete = true;
            for (std::size_t k = 0; k < 3; ++k) {
                const std::string name(protocol::kAxisNames[first + k]);
                const int column = history.columnIndex(name);
                if (column < 0) {
                    complete = false;
                    break;
                }
                axes[k].resize(n);
                history.read(static_cast<std::size_t>(column), begin, std::span<double>(axes[k]));
                for (double& v : axes[k]) {
                    v *= scale;
                }
                spans.emplace_back(axes[k]);
                names.push_back(name);
                units.emplace_back(unitOf(sensor, request.physicalUnits));
            }
            if (complete) {
                out.push_back(analyseSensor(sensor, spans, names, units, request.settings.tau0,
                                            times, request.settings));
            }
        }
    }
    return out;
}

} // namespace

// Rebuilds the engines (fed from the store) when what they compute changed.
void LiveAnalysis::updateEngines(const LiveAnalysisRequest& request) {
    const store::SampleStore& history = *request.store;
    std::vector<std::string> current;
    for (const Engine& e : engines_) {
        current.push_back(e.channel);
    }
    const bool rebuild = !haveEngines_ || engineStore_ != request.store.get() ||
                         !sameSettings(engineSettings_, request.settings) ||
                         current != request.channels;
    if (!rebuild) {
        return;
    }
    engines_.clear();
    const allan::AveragingGrid grid = allan::parseAveragingGrid(request.settings.grid);
    for (const std::string& name : request.channels) {
        const int column = history.columnIndex(name);
        if (column < 0) {
            continue; // |B| and unknown names have no column of their own
        }
        Engine e;
        e.channel = name;
        e.column = column;
        e.deviation = std::make_unique<streaming::RunningDeviation>(
            request.settings.statistic, grid, request.settings.tau0, request.store,
            static_cast<std::size_t>(column));
        if (!displayServesFit(request.settings)) {
            e.fitVariances = std::make_unique<streaming::RunningDeviation>(
                allan::Statistic::Oadev, allan::parseAveragingGrid("octave"), request.settings.tau0,
                request.store, static_cast<std::size_t>(column));
        }
        engines_.push_back(std::move(e));
    }
    engineSettings_ = request.settings;
    engineStore_ = request.store.get();
    haveEngines_ = true;
}

// One engine's curve with its intervals, scaled to physical units (every statistic is linear in
// the data, and so are the interval bounds), and the noise terms from the running OAVAR.
AllanChannelResult LiveAnalysis::channelResult(Engine& e, const LiveAnalysisRequest& request,
                                               std::size_t total) {
    e.deviation->advanceTo(total);
    AllanChannelResult r;
    r.name = e.channel;
    const Sensor sensor = sensorOf(e.channel);
    r.unit = unitOf(sensor, request.physicalUnits);
    r.deviation = e.deviation->result();
    const std::size_t phasePoints = r.deviation.samples + 1;
    streaming::addConfidence(r.deviation, request.settings.confidence, phasePoints);
    const double scale = request.physicalUnits ? countScale(sensor, request.scale) : 1.0;
    for (allan::DeviationPoint& p : r.deviation.points) {
        p.dev *= scale;
        p.devLow *= scale;
        p.devHigh *= scale;
    }
    if (r.deviation.points.empty()) {
        r.error = "not enough samples yet";
    }
    // The fit's OAVAR in the curve's units: its own engine (counts, scaled here) or the
    // displayed curve (scaled above).
    std::vector<allan::VariancePoint> oavar;
    if (e.fitVariances) {
        e.fitVariances->advanceTo(total);
        oavar = e.fitVariances->variances();
        for (allan::VariancePoint& v : oavar) {
            v.variance *= scale * scale;
        }
    } else {
        for (const allan::DeviationPoint& p : r.deviation.points) {
            oavar.push_back({p.m, p.n, p.dev * p.dev});
        }
    }
    try {
        r.fit = noise::fitNoiseModel(oavar, total, request.settings.tau0);
    } catch (const std::exception& ex) {
        r.fit.reset();
        r.fitError = ex.what();
    }
    return r;
}

AllanJobResult LiveAnalysis::run(const LiveAnalysisRequest& request) {
    AllanJobResult out;
    out.generation = request.generation;
    out.settings = request.settings;
    if (!request.store) {
        return out;
    }
    const std::size_t total = std::min(request.rows, request.store->rows());
    rows_ = total;
    updateEngines(request);
    for (Engine& e : engines_) {
        out.channels.push_back(channelResult(e, request, total));
    }
    out.sensors = recentVerdicts(*request.store, request, total);
    return out;
}

} // namespace imutester::analysis
