#pragma once

#include "logs/ByteSource.h"
#include "logs/LogSink.h"

namespace imutester::logs {

// PX4 ULog (docs.px4.io "ULog File Format", version 1): the header, flag bits (appended data),
// format definitions with nested types, subscriptions with multi-instance ids, data messages
// and dropouts. One pass, message by message. A topic is the message name, with "/N" for
// instance N > 0. Throws io::InputError for a file that is not ULog or needs unknown
// incompatible features; a file cut short is read up to the damage with a warning.
void readULog(ByteSource& source, LogSink& sink);

} // namespace imutester::logs
