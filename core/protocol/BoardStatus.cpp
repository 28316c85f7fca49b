#include "protocol/BoardStatus.h"

namespace imutester::protocol {

std::vector<std::string> missingSensors(const BoardInfo& board) {
    static constexpr const char* kSensors[3][2] = {
        {"accel", "accelerometer"}, {"gyro", "gyroscope"}, {"mag", "magnetometer"}};
    std::vector<std::string> out;
    for (const auto& [key, name] : kSensors) {
        if (board.field(key) != "missing") {
            continue;
        }
        const std::string why = board.field(std::string(key) + "_status");
        out.push_back(std::string(name) + " missing" + (why.empty() ? "" : ": " + why) +
                      " (its axes read 0)");
    }
    return out;
}

} // namespace imutester::protocol
