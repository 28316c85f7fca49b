// libFuzzer target for the timestamped CSV reader (EuRoC/TUM-VI, unit detection): arbitrary
// bytes as a file; the first byte picks the time unit (detected, or ns/us/ms/s given). Checked:
// only io::InputError escapes, in one line; the table is rectangular and finite, its times
// non-decreasing from 0 only where the file's are (no overflow wraps a time around); the streamed
// read (values handed to a RowSink) gives the same rows and values, or the same error.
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
    // The values a streamed read hands over, column by column.
    struct Collect final : logs::RowSink {
        std::vector<std::vector<double>> values;
        void columns(const std::vector<logs::LogColumn>& picked) override {
            values.assign(picked.size(), {});
        }
        void row(std::int64_t, const std::vector<double>& row) override {
            if (row.size() != values.size()) {
                std::abort();
            }
            for (std::size_t k = 0; k < row.size(); ++k) {
                values[k].push_back(row[k]);
            }
        }
    };
    logs::MemorySource source("fuzz.csv", {bytes + 1, size - 1});
    bool whole = false;
    logs::LogTable t;
    try {
        t = logs::readTimestampCsv(source, unit);
        fuzzlogs::checkTable(t);
        if (t.time.empty() || t.time.front() != 0.0) {
            std::abort();
        }
        whole = true;
    } catch (const io::InputError& e) {
        fuzzlogs::checkError(e);
    }
    Collect collect;
    logs::ReadOptions options;
    options.rows = &collect;
    logs::MemorySource again("fuzz.csv", {bytes + 1, size - 1});
    try {
        const logs::LogTable s = logs::readTimestampCsv(again, unit, nullptr, &options);
        if (!whole || s.time != t.time || s.rows() != t.rows()) {
            std::abort();
        }
        for (std::size_t k = 0; k < t.columns.size(); ++k) {
            // A last row cut short is dropped from both; its first cells may have reached the
            // sink's row only if the row was complete.
            if (collect.values.size() != t.columns.size() || collect.values[k].size() != t.rows() ||
                !std::equal(t.columns[k].begin(), t.columns[k].end(), collect.values[k].begin())) {
                std::abort();
            }
        }
    } catch (const io::InputError& e) {
        fuzzlogs::checkError(e);
        if (whole) {
            std::abort();
        }
    }
    return 0;
}
