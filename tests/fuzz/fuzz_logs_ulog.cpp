// libFuzzer target for the PX4 ULog reader: arbitrary bytes as a file,
// listed and then read (fuzz_logs_common.h says what is checked).
#include "fuzz_logs_common.h"
#include "logs/ULogReader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
    fuzzlogs::run(imutester::logs::LogFormat::ULog, [&](imutester::logs::LogSink& sink) {
        imutester::logs::MemorySource source("fuzz", {bytes, size});
        imutester::logs::readULog(source, sink);
    });
    return 0;
}
