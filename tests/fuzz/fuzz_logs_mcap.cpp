// libFuzzer target for the MCAP reader (chunks none/zstd/lz4, summary): arbitrary bytes as a file,
// listed and then read (fuzz_logs_common.h says what is checked).
#include "fuzz_logs_common.h"
#include "logs/McapReader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
    fuzzlogs::run(imutester::logs::LogFormat::Mcap, [&](imutester::logs::LogSink& sink) {
        imutester::logs::MemorySource source("fuzz", {bytes, size});
        imutester::logs::readMcap(source, sink);
    });
    return 0;
}
