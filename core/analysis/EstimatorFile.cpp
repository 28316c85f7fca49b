#include "analysis/EstimatorFile.h"

#include "io/InputError.h"

#include <stdexcept>

namespace imutester::analysis {

std::string estimatorFile(const DataSet& data, const AllanJobResult& result,
                          noise::ExportFormat format, noise::AxisReduction axes, double inflate,
                          const std::string& date) {
    std::vector<noise::AxisFit> gyro;
    std::vector<noise::AxisFit> accel;
    for (const AllanChannelResult& r : result.channels) {
        const Channel* c = data.channel(r.name);
        if (c == nullptr || !r.fit) {
            continue;
        }
        const std::string unit = r.unit == "m/s^2" ? "m/s2" : r.unit;
        const std::optional<noise::RateUnit> u = noise::parseRateUnit(unit);
        if (c->sensor == Sensor::Gyroscope || c->sensor == Sensor::Accelerometer) {
            if (!u && !unit.empty()) {
                continue; // counts, or a unit the noise terms do not know
            }
            noise::AxisFit a{r.name, *r.fit, u.value_or(noise::defaultUnit(c->sensor))};
            (c->sensor == Sensor::Gyroscope ? gyro : accel).push_back(std::move(a));
        }
    }
    if (gyro.empty() || accel.empty()) {
        throw io::InputError(data.source, 0, 0,
                             std::string("an estimator needs the noise of the gyroscope and the "
                                         "accelerometer; no ") +
                                 (gyro.empty() ? "gyroscope" : "accelerometer") +
                                 " axis in physical units is analysed");
    }
    try {
        const noise::KalibrParameters p = noise::reduceAxes(gyro, accel, axes, data.sampleRateHz);
        return noise::formatExport(format, p, {data.source, date, axes, inflate});
    } catch (const std::invalid_argument& e) {
        throw io::InputError(data.source, 0, 0, e.what());
    }
}

} // namespace imutester::analysis
