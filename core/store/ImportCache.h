#pragma once

#include "io/TextTable.h"
#include "store/SampleStore.h"
#include "store/TableImport.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

// The import cache, shared by importTable and the log imports (core/logstore): where its folder
// is, the key of an entry (the file's canonical path, size and mtime), the attributes that let
// a store stand for a table, the hand-over of a built store into the cache, and its bound.
namespace imutester::store {

class FolderGuard;

// $XDG_CACHE_HOME or ~/.cache, + "/imutester/stores".
[[nodiscard]] std::string defaultCacheFolder();

// Removes the cache entries (complete store folders) of cacheRoot used least recently until
// what is left takes at most limitBytes, never `keep`. Entries another process has open stay
// readable there (their files are open); a failure to remove one is skipped. Returns the
// entries removed.
std::size_t trimCache(const std::string& cacheRoot, const std::string& keep,
                      std::uint64_t limitBytes);

// The file's size, mtime and canonical path (one cache entry whatever the path's spelling).
[[nodiscard]] StoreSource canonicalSource(const std::string& path);

// A finished store in folder that stands for the file now (its size and mtime, its path too
// when checkPath) with its table's attributes; nullopt when it does not, is unfinished or
// damaged.
[[nodiscard]] std::optional<ImportedTable> openCachedTable(const std::string& folder,
                                                           const StoreSource& now,
                                                           const std::string& path, bool checkPath);

// The same for the cache entry `cached`, counted as a use (the bound removes it last).
[[nodiscard]] std::optional<ImportedTable>
openCacheEntry(const std::string& cached, const StoreSource& now, const std::string& path);

// Where a new store is built: beside the entry (options.useCache), else in a temporary folder
// named tempPrefix...
[[nodiscard]] std::string buildFolder(const ImportOptions& options, const std::string& cached,
                                      const std::string& tempPrefix);

// The built store renamed into the entry (replacing an older one; guard released), reopened
// there, and the cache trimmed to options.cacheLimitBytes. Throws StoreError.
[[nodiscard]] std::shared_ptr<SampleStore>
keepInCache(FolderGuard& guard, const std::string& folder, const std::string& cached,
            const std::string& cacheRoot, const ImportOptions& options);

// The StoreSource attributes that let a store stand for the table (header lines, annotations,
// warnings, delimiter, column names): a writer of a store beside a recording puts them into
// finish() so that importTable can use that store.
[[nodiscard]] std::vector<std::pair<std::string, std::string>>
tableAttributes(const io::TextTable& table);

// The table a store stands for, from the attributes tableAttributes put there (source: path);
// nullopt when it carries none of ours or its columns are not the table's.
[[nodiscard]] std::optional<io::TextTable> tableFromStore(const SampleStore& store,
                                                          const std::string& path);

} // namespace imutester::store
