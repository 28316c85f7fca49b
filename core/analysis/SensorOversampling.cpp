#include "SensorOversampling.h"

#include "oversampling/HeldNoiseModel.h"
#include "oversampling/OversamplingAnalysis.h"
#include "oversampling/SeriesRepair.h"

#include <cmath>
#include <exception>
#include <numeric>

namespace imutester::analysis {
namespace {

std::string roundedHz(double hz) {
    char text[32];
    std::snprintf(text, sizeof text, hz >= 10.0 ? "%.0f" : "%.2g", hz);
    return text;
}

double standardDeviation(std::span<const double> v) {
    if (v.size() < 2) {
        return 0.0;
    }
    const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
    double sum = 0.0;
    for (const double x : v) {
        sum += (x - mean) * (x - mean);
    }
    return std::sqrt(sum / static_cast<double>(v.size() - 1));
}

} // namespace

std::string SensorOversampling::message() const {
    std::string text = label.empty() ? std::string(noise::sensorTitle(sensor)) : label;
    text += ": ";
    if (!determined) {
        text += "no verdict on repeated readings yet";
        if (!note.empty()) {
            text += " (" + note + ")";
        }
        return text + ".";
    }
    text += std::to_string(static_cast<int>(std::lround(repeatFraction * 100.0)));
    text += " % of readings repeat the previous one";
    if (!oversampled) {
        return text + "; it refreshes at the polling rate.";
    }
    text += "; it refreshes at about " + roundedHz(refreshRateHz);
    text += " Hz while polled at " + roundedHz(pollingRateHz);
    text += " Hz. Its Allan plot is not applicable.";
    return text;
}

SensorOversampling analyseSensor(Sensor sensor, std::span<const std::span<const double>> axes,
                                 std::span<const std::string> names,
                                 std::span<const std::string> units, double tau0,
                                 std::span<const double> times, const AllanSettings& settings) {
    SensorOversampling out;
    out.sensor = sensor;
    out.pollingRateHz = 1.0 / tau0;
    if (axes.empty() || axes.front().size() < 3) {
        out.note = "too few samples";
        return out;
    }
    try {
        oversampling::SampleClock clock;
        clock.pollingPeriod = tau0;
        clock.times = times;
        const oversampling::OversamplingAnalysis a = oversampling::analyseOversampling(axes, clock);
        out.determined = a.determined;
        out.oversampled = a.oversampled;
        out.repeatFraction = a.repeats.jointRepeatFraction;
        out.pollingRateHz = a.pollingRateHz;
        out.refreshRateHz = a.refreshRateHz;
        out.refreshRatio = a.refreshRatio;
        out.note = a.note;
        if (!a.oversampled) {
            return out;
        }
        // The repair (the seed paper's dedup) and the model for the detected ratio.
        const oversampling::DedupResult repaired = oversampling::dedup(axes, tau0);
        allan::DeviationOptions options;
        options.statistic = settings.statistic;
        options.confidence = 0.0;
        options.threads = 1;
        const allan::AveragingGrid grid = allan::parseAveragingGrid(settings.grid);
        for (std::size_t k = 0; k < axes.size(); ++k) {
            SensorOversampling::Overlay overlay;
            overlay.channel = names[k];
            overlay.unit = units[k];
            try {
                overlay.repaired =
                    allan::computeDeviation(repaired.channels[k], allan::DataKind::Rate,
                                            repaired.samplePeriod, grid, options);
            } catch (const std::exception&) {
                // Too few fresh readings for the grid: the overlay is left empty.
            }
            const double sigma = standardDeviation(repaired.channels[k]);
            std::vector<std::int64_t> factors;
            try {
                factors =
                    allan::averagingFactors(grid, allan::Statistic::Oadev, axes[k].size() + 1);
            } catch (const std::exception&) {
            }
            if (sigma > 0.0 && !factors.empty() && a.refreshRatio >= 1.0) {
                overlay.modelDev =
                    oversampling::expectedAllanDeviation(sigma, a.refreshRatio, factors);
                for (const std::int64_t m : factors) {
                    overlay.modelTau.push_back(static_cast<double>(m) * tau0);
                }
            }
            out.overlays.push_back(std::move(overlay));
        }
    } catch (const std::exception& e) {
        out.determined = false;
        out.note = e.what();
    }
    return out;
}

} // namespace imutester::analysis
