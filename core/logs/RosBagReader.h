#pragma once

#include "logs/ByteSource.h"
#include "logs/LogSink.h"

namespace imutester::logs {

// ROS 1 bag format 2.0 (wiki.ros.org/Bags/Format/2.0): records of a header (name=value fields)
// and data; chunks (none, bz2, lz4) holding connection and message records, read in file order;
// index and chunk-info records are stepped over (a bag still being recorded has none). Messages
// are decoded from their connection's message_definition. Throws io::InputError for a file that
// is not a v2.0 bag; damage after the start is read up to with a warning.
void readRosBag(ByteSource& source, LogSink& sink);

} // namespace imutester::logs
