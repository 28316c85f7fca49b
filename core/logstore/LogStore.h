#pragma once

#include "logs/LogTable.h"
#include "logs/TimingQuality.h"
#include "store/TableImport.h"

#include <optional>
#include <string>

namespace imutester::logstore {

// A log's topic parsed once into a store, in one streaming pass: the rows go to the store's
// columns as they decode (memory: the timestamps only), named and described as logs::loadLog
// names them (the store's columns are the table's). Cached like store::importTable (options:
// folder, bound, useCache; keyed by the log's path, size and modification time and by the
// selection), so reopening is immediate. A topic whose timestamps need a repair (out of order,
// duplicated) is read again in memory, repaired, then written. Throws io::InputError as
// logs::readTopic does, store::StoreError when the store cannot be written.
[[nodiscard]] store::ImportedTable importLog(const std::string& path, const logs::ReadOptions& read,
                                             const store::ImportOptions& options = {});

// The timing of the log a store of importLog holds (measured before the repair); nullopt for a
// store importLog did not write.
[[nodiscard]] std::optional<logs::TimingQuality> storedTiming(const store::SampleStore& store);

} // namespace imutester::logstore
