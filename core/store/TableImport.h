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
// store cannot be written). The file is read in pieces of options.pieceBytes, each through a
// window of options.readBytes (pread, TextWindow: resident memory stays small), parsed on
// options.threads cores (CsvBodyParser) and written in order. The store is cached under
// options.cacheFolder/<hash of the absolute path>/ with the file's size and mtime; a live
// recording's own finished store beside the CSV (storeFolderBeside) is used when it matches
// and carries the table's attributes (tableAttributes). A cache that does not match, is
// unfinished or damaged is rebuilt (ImportCache.h).
[[nodiscard]] ImportedTable importTable(const std::string& path, const ImportOptions& options = {},
                                        const ImportProgress& progress = {});

// Resolves a column selector (a name from the header row or a 1-based number) among
// table.fileColumns, with io::loadTextTable's messages. Throws io::InputError.
[[nodiscard]] std::size_t resolveColumn(const io::TextTable& table, const std::string& selector);

} // namespace imutester::store
