#pragma once

#include "logs/LogTable.h"

#include <optional>
#include <string>

namespace imutester::logs {

// The format of a file by its first bytes (and, for a directory, its rosbag2 metadata.yaml);
// nullopt for anything else (an IMUTester recording or plain CSV included).
[[nodiscard]] std::optional<LogFormat> detectFormat(const std::string& path);

// Whether path is a log this module reads (the CLI's and the window's one hook).
[[nodiscard]] bool isLogFile(const std::string& path);

// Every topic of the log with its message count, span and fields, in one pass.
// Throws io::InputError for a file that is not a log or damaged at its start.
// report: progress and cancel (ReadCancelled), when given.
[[nodiscard]] LogContents listTopics(const std::string& path, const ReadProgress* report = nullptr);

// One topic's samples (options.topic, else the proposed IMU topic: then the log is read twice,
// once to list it). Throws io::InputError naming the topics the log has when the topic is not in
// it, or when it has no IMU topic and none was named.
[[nodiscard]] LogTable readTopic(const std::string& path, const ReadOptions& options = {});

} // namespace imutester::logs
