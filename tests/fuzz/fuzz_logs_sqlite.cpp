// libFuzzer target for the rosbag2 SQLite reader: arbitrary bytes as a database image
// (sqlite3_deserialize), listed and then read (fuzz_logs_common.h says what is checked).
#include "fuzz_logs_common.h"
#include "logs/Ros2SqliteReader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
    fuzzlogs::run(imutester::logs::LogFormat::Ros2Sqlite, [&](imutester::logs::LogSink& sink) {
        imutester::logs::readRos2SqliteImage({bytes, size}, "fuzz", sink);
    });
    return 0;
}
