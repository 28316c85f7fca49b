#pragma once

#include "logs/ByteSource.h"
#include "logs/LogSink.h"

namespace imutester::logs {

// MCAP (mcap.dev/spec, version 0): schemas, channels and messages, in chunks compressed with
// none, zstd or lz4 (CRC checked when the writer stored one), read in file order; the summary
// section, when present, is read too and its statistics cross-check the message counts. A file
// without summary (or cut short) is read linearly up to its end or its damage, with a warning.
// Channels with ros2msg/cdr or ros1msg/ros1 encodings are decoded.
void readMcap(ByteSource& source, LogSink& sink);

} // namespace imutester::logs
