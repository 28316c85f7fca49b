// libFuzzer target for the timestamped CSV reader (EuRoC/TUM-VI, unit detection): arbitrary
// bytes as a file; the first byte picks the time unit (detected, or ns/us/ms/s given). Checked:
// only io::InputError escapes, in one line; the table is rectangular and finite, its times
// non-decreasing from 0 only where the file's are (no overflow wraps a time around).
#include "fuzz_logs_common.h"
#include "logs/CsvLogReader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
    if (size == 0) {
        return 0;
    }
    using namespace imutester;
    std::optional<logs::TimeUnit> unit;
    switch (bytes[0] % 5) {
    case 1:
        unit = logs::TimeUnit::Nanoseconds;
        break;
    case 2:
        unit = logs::TimeUnit::Microseconds;
        break;
    case 3:
        unit = logs::TimeUnit::Milliseconds;
        break;
    case 4:
        unit = logs::TimeUnit::Seconds;
        break;
    default:
        break;
    }
    logs::MemorySource source("fuzz.csv", {bytes + 1, size - 1});
    try {
        const logs::LogTable t = logs::readTimestampCsv(source, unit);
        fuzzlogs::checkTable(t);
        if (t.time.empty() || t.time.front() != 0.0) {
            std::abort();
        }
    } catch (const io::InputError& e) {
        fuzzlogs::checkError(e);
    }
    return 0;
}
