#pragma once

#include "io/TextTable.h"
#include "store/SampleStore.h"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace imutester::store {

// How importTable works: where its cache lives, how many threads parse.
struct ImportOptions {
    std::string cacheFolder; // empty: defaultCacheFolder()
    unsigned threads = 0;    // 0: every core
    // Reuse a finished store that matches the file and keep the new one. false: the store is
    // built in a temporary folder that is deleted at once (the returned store keeps its open
    // files), so nothing is left on disk.
    bool useCache = true;
    // Bytes of text per parallel piece (tests make it small so that many boundaries are met).
    std::size_t pieceBytes = std::size_t{8} << 20;
    // Bytes of a piece read at a time, into a buffer that stays in the caches (tests make it
    // small so that lines are met across its edges).
    std::size_t readBytes = std::size_t{256} << 10;
    // The cache folder's bound: after an import into it, the stores used least recently go
    // until the rest fits (the one just opened always stays). 0: no bound.
    std::uint64_t cacheLimitBytes = std::uint64_t{20} << 30;
};

// Removes the cache entries (complete store folders) of cacheRoot used least recently until
// what is left takes at most limitBytes, never `keep`. Entries another process has open stay
// readable there (their files are open); a failure to remove one is skipped. Returns the
// entries removed.
std::size_t trimCache(const std::string& cacheRoot, const std::string& keep,
                      std::uint64_t limitBytes);

// What the caller sees while a file is imported.
struct ImportProgress {
    // Called from the importing thread, at most ~20 times a second, fraction in [0, 1].
    std::function<void(double fraction)> progress;
    // Set to true (from any thread) to stop: importTable throws ImportCancelled.
    const std::atomic<bool>* cancel = nullptr;
};

// A file in a store: the columns on disk, the rest of what io::loadTextTable returns in memory.
struct ImportedTable {
    // Every column of the file, named as its header row names them ("1", "2", ... without
    // one). An IMUTester recording: seq and t_us int64, the axes int32; other files float64.
    std::shared_ptr<const SampleStore> store;
    // What io::loadTextTable would return (source, fileColumns, names = every column, header,
    // annotations, warnings, rows, delimiter) except the values: columns stays empty.
    io::TextTable table;
    bool fromCache = false;
};

// importTable was stopped through ImportProgress::cancel; nothing of the store is kept.
class ImportCancelled : public std::runtime_error {
public:
    explicit ImportCancelled(const std::string& path)
        : std::runtime_error(path + ": import cancelled") {}
};

// Parses a recording or a numeric text file once into a store, with the semantics and the
// messages of io::loadTextTable (throws io::InputError for bad input, StoreError when the
// store cannot be written). The file is memory-mapped piece by piece (resident memory stays
// small) and parsed on options.threads cores. The store is cached under
// options.cacheFolder/<hash of the absolute path>/ with the file's size and mtime; a live
// recording's own finished store beside the CSV (storeFolderBeside) is used when it matches
// and carries the table's attributes (tableAttributes). A cache that does not match, is
// unfinished or damaged is rebuilt.
[[nodiscard]] ImportedTable importTable(const std::string& path, const ImportOptions& options = {},
                                        const ImportProgress& progress = {});

// The pieces of the import cache, shared by importTable and the log imports (core/logstore):
// - the file's size, mtime and canonical path (one cache entry whatever the path's spelling);
[[nodiscard]] StoreSource canonicalSource(const std::string& path);
// - a finished store in folder that stands for the file now (its size and mtime, its path
//   too when checkPath) with its table's attributes; nullopt when it does not, is unfinished or
//   damaged;
[[nodiscard]] std::optional<ImportedTable> openCachedTable(const std::string& folder,
                                                           const StoreSource& now,
                                                           const std::string& path, bool checkPath);
// - the same for the cache entry `cached`, counted as a use (the bound removes it last);
[[nodiscard]] std::optional<ImportedTable>
openCacheEntry(const std::string& cached, const StoreSource& now, const std::string& path);
// - where a new store is built: beside the entry (options.useCache), else in a temporary folder
//   named tempPrefix...;
[[nodiscard]] std::string buildFolder(const ImportOptions& options, const std::string& cached,
                                      const std::string& tempPrefix);
// - the built store renamed into the entry (replacing an older one; guard released), reopened
//   there, and the cache trimmed to options.cacheLimitBytes. Throws StoreError.
class FolderGuard;
[[nodiscard]] std::shared_ptr<SampleStore>
keepInCache(FolderGuard& guard, const std::string& folder, const std::string& cached,
            const std::string& cacheRoot, const ImportOptions& options);

// $XDG_CACHE_HOME or ~/.cache, + "/imutester/stores".
[[nodiscard]] std::string defaultCacheFolder();

// The StoreSource attributes that let a store stand for the table (header lines, annotations,
// warnings, delimiter, column names): a writer of a store beside a recording puts them into
// finish() so that importTable can use that store.
[[nodiscard]] std::vector<std::pair<std::string, std::string>>
tableAttributes(const io::TextTable& table);

// The table a store stands for, from the attributes tableAttributes put there (source: path);
// nullopt when it carries none of ours or its columns are not the table's.
[[nodiscard]] std::optional<io::TextTable> tableFromStore(const SampleStore& store,
                                                          const std::string& path);

// Resolves a column selector (a name from the header row or a 1-based number) among
// table.fileColumns, with io::loadTextTable's messages. Throws io::InputError.
[[nodiscard]] std::size_t resolveColumn(const io::TextTable& table, const std::string& selector);

} // namespace imutester::store
