#include "logs/LogTable.h"

#include <algorithm>

namespace imutester::logs {

std::string_view formatName(LogFormat format) noexcept {
    switch (format) {
    case LogFormat::ULog:
        return "ulog";
    case LogFormat::RosBag:
        return "rosbag";
    case LogFormat::Mcap:
        return "mcap";
    case LogFormat::Ros2Sqlite:
        return "ros2-sqlite";
    case LogFormat::TimestampCsv:
        return "csv";
    }
    return "unknown";
}

double TopicInfo::spanS() const noexcept {
    std::int64_t d = 0;
    if (messages == 0) {
        return 0.0;
    }
    // A damaged log may hold times of both signs: no overflowing subtraction.
    return __builtin_sub_overflow(lastNs, firstNs, &d)
               ? (static_cast<double>(lastNs) - static_cast<double>(firstNs)) * 1e-9
               : static_cast<double>(d) * 1e-9;
}

double TopicInfo::rateHz() const noexcept {
    if (nominalRateHz > 0.0) {
        return nominalRateHz;
    }
    const double span = spanS();
    return messages > 1 && span > 0.0 ? static_cast<double>(messages - 1) / span : 0.0;
}

io::InputError LogContents::noImuTopicError() const {
    std::string have;
    for (const TopicInfo& t : topics) {
        have += (have.empty() ? "" : ", ") + t.name + " (" + t.type + ")";
    }
    return io::InputError(
        source, 0, 0,
        "no IMU topic in the log (gyro, accelerometer or magnetometer); it has: " +
            (have.empty() ? std::string("no topics") : have));
}

std::optional<std::size_t> LogContents::proposedImuTopic() const {
    std::optional<std::size_t> best;
    auto score = [](const TopicInfo& t) {
        const bool gyro = std::find(t.axes.begin(), t.axes.end(), "gx") != t.axes.end();
        const bool accel = std::find(t.axes.begin(), t.axes.end(), "ax") != t.axes.end();
        return (t.name == "sensor_combined" ? 8 : 0) + (gyro ? 4 : 0) + (accel ? 2 : 0) +
               (t.messages > 0 ? 1 : 0);
    };
    for (std::size_t k = 0; k < topics.size(); ++k) {
        const TopicInfo& t = topics[k];
        if (!t.isImu()) {
            continue;
        }
        if (!best || score(t) > score(topics[*best]) ||
            (score(t) == score(topics[*best]) && t.messages > topics[*best].messages)) {
            best = k;
        }
    }
    return best;
}

std::optional<std::size_t> LogTable::find(std::string_view selector) const {
    for (std::size_t k = 0; k < info.size(); ++k) {
        if (info[k].name == selector) {
            return k;
        }
    }
    for (std::size_t k = 0; k < info.size(); ++k) {
        if (!info[k].axis.empty() && info[k].axis == selector) {
            return k;
        }
    }
    return std::nullopt;
}

std::string_view timeUnitName(TimeUnit unit) noexcept {
    switch (unit) {
    case TimeUnit::Nanoseconds:
        return "ns";
    case TimeUnit::Microseconds:
        return "us";
    case TimeUnit::Milliseconds:
        return "ms";
    case TimeUnit::Seconds:
        return "s";
    }
    return "s";
}

std::optional<TimeUnit> parseTimeUnit(std::string_view text) noexcept {
    if (text == "ns") {
        return TimeUnit::Nanoseconds;
    }
    if (text == "us") {
        return TimeUnit::Microseconds;
    }
    if (text == "ms") {
        return TimeUnit::Milliseconds;
    }
    if (text == "s") {
        return TimeUnit::Seconds;
    }
    return std::nullopt;
}

} // namespace imutester::logs
