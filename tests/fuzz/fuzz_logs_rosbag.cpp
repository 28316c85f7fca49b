// libFuzzer target for the ROS 1 bag v2.0 reader (chunks none/bz2/lz4): arbitrary bytes as a file,
// listed and then read (fuzz_logs_common.h says what is checked).
#include "fuzz_logs_common.h"
#include "logs/RosBagReader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
    fuzzlogs::run(imutester::logs::LogFormat::RosBag, [&](imutester::logs::LogSink& sink) {
        imutester::logs::MemorySource source("fuzz", {bytes, size});
        imutester::logs::readRosBag(source, sink);
    });
    return 0;
}
