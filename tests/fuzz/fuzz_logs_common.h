#pragma once
// Shared by the fuzz_logs_* targets: runs a reader on arbitrary bytes, listing then reading the
// first topic, and checks what must hold besides "no crash, no UB": only io::InputError escapes
// (a one-line message), a table is rectangular, its values and times are finite.
#include "io/InputError.h"
#include "logs/ByteSource.h"
#include "logs/LogSink.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string>

namespace fuzzlogs {

using namespace imutester;

inline void checkTable(const logs::LogTable& t) {
    if (t.columns.size() != t.info.size()) {
        std::abort();
    }
    for (const auto& column : t.columns) {
        if (column.size() != t.time.size()) {
            std::abort();
        }
        for (const double v : column) {
            if (!std::isfinite(v)) {
                std::abort();
            }
        }
    }
    for (const double s : t.time) {
        if (!std::isfinite(s)) {
            std::abort();
        }
    }
}

inline void checkError(const io::InputError& e) {
    if (std::string(e.what()).find('\n') != std::string::npos) {
        std::abort();
    }
}

// read(sink) runs the format's reader on the bytes into sink.
template <typename Read> void run(logs::LogFormat format, Read read) {
    std::string topic;
    try {
        logs::LogSink list("fuzz", format, nullptr);
        read(list);
        const logs::LogContents c = list.contents();
        if (c.topics.empty()) {
            return;
        }
        topic = c.topics.front().name;
        if (const auto k = c.proposedImuTopic()) {
            topic = c.topics[*k].name;
        }
    } catch (const io::InputError& e) {
        checkError(e);
        return;
    }
    try {
        logs::ReadOptions options;
        options.topic = topic;
        logs::LogSink sink("fuzz", format, &options);
        read(sink);
        checkTable(sink.table());
    } catch (const io::InputError& e) {
        checkError(e);
    }
}

} // namespace fuzzlogs
