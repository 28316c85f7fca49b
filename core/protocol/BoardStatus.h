#pragma once

#include "protocol/LineProtocol.h"

#include <string>
#include <vector>

namespace imutester::protocol {

// The chips a banner reports missing: "<sensor>=missing" with "<sensor>_status=<why>" (the
// IMUTester firmware's banner, docs/protocol.md), one line each in the technician's words, e.g.
// "magnetometer missing: HMC5883L no ACK at 0x1E (its axes read 0)". Empty when all answer.
[[nodiscard]] std::vector<std::string> missingSensors(const BoardInfo& board);

} // namespace imutester::protocol
