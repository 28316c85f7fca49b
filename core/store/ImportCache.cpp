#include "store/ImportCache.h"

#include "store/Folders.h"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <filesystem>
#include <string_view>

namespace imutester::store {
namespace {

// The version of the attributes below; a store with another is not used as a table.
constexpr const char* kImportVersion = "1";

} // namespace

std::size_t trimCache(const std::string& cacheRoot, const std::string& keep,
                      std::uint64_t limitBytes) {
    namespace fs = std::filesystem;
    struct Entry {
        fs::path folder;
        fs::file_time_type used;
        std::uint64_t bytes = 0;
    };
    std::vector<Entry> entries;
    std::uint64_t total = 0;
    std::error_code ec;
    const fs::path kept = fs::weakly_canonical(keep, ec);
    for (fs::directory_iterator it(cacheRoot, ec), end; !ec && it != end; it.increment(ec)) {
        // Complete entries only: 16 hex digits with a store.meta (never another process's
        // ".part-" folder being written).
        const std::string name = it->path().filename().string();
        std::error_code e;
        if (name.size() != 16 || !it->is_directory(e) ||
            !fs::exists(it->path() / "store.meta", e)) {
            continue;
        }
        Entry entry{it->path(), fs::last_write_time(it->path(), e), 0};
        for (fs::recursive_directory_iterator f(it->path(), e), fend; !e && f != fend;
             f.increment(e)) {
            std::error_code s;
            if (f->is_regular_file(s)) {
                entry.bytes += f->file_size(s);
            }
        }
        total += entry.bytes;
        if (fs::weakly_canonical(entry.folder, e) != kept) {
            entries.push_back(std::move(entry));
        }
    }
    std::sort(entries.begin(), entries.end(),
              [](const Entry& a, const Entry& b) { return a.used < b.used; });
    std::size_t removed = 0;
    for (const Entry& entry : entries) {
        if (total <= limitBytes) {
            break;
        }
        std::error_code e;
        if (fs::remove_all(entry.folder, e) != static_cast<std::uintmax_t>(-1) && !e) {
            total -= std::min(total, entry.bytes);
            ++removed;
        }
    }
    return removed;
}

std::string defaultCacheFolder() {
    const char* xdg = std::getenv("XDG_CACHE_HOME");
    std::string base;
    if (xdg != nullptr && xdg[0] == '/') {
        base = xdg;
    } else if (const char* home = std::getenv("HOME"); home != nullptr && home[0] != '\0') {
        base = std::string(home) + "/.cache";
    } else {
        base = std::filesystem::temp_directory_path().string();
    }
    return base + "/imutester/stores";
}

std::vector<std::pair<std::string, std::string>> tableAttributes(const io::TextTable& table) {
    std::vector<std::pair<std::string, std::string>> a;
    a.emplace_back("import", kImportVersion);
    a.emplace_back("delimiter", std::to_string(static_cast<int>(table.delimiter)));
    for (const std::string& name : table.fileColumns) {
        a.emplace_back("file_column", name);
    }
    for (const std::string& line : table.header) {
        a.emplace_back("header", line);
    }
    for (const io::TableAnnotation& note : table.annotations) {
        a.emplace_back("annotation", std::to_string(note.row) + " " + note.text);
    }
    for (const std::string& w : table.warnings) {
        // Kept without the file's name, which the next reader may spell differently.
        if (!table.source.empty() && std::string_view(w).starts_with(table.source + ":")) {
            a.emplace_back("warning_after_source", w.substr(table.source.size()));
        } else {
            a.emplace_back("warning", w);
        }
    }
    return a;
}

std::optional<io::TextTable> tableFromStore(const SampleStore& store, const std::string& path) {
    io::TextTable t;
    t.source = path;
    bool ours = false;
    for (const auto& [key, value] : store.source().attributes) {
        if (key == "import") {
            ours = value == kImportVersion;
        } else if (key == "delimiter") {
            t.delimiter = static_cast<char>(std::atoi(value.c_str()));
        } else if (key == "file_column") {
            t.fileColumns.push_back(value);
        } else if (key == "header") {
            t.header.push_back(value);
        } else if (key == "annotation") {
            const auto space = value.find(' ');
            std::size_t row = 0;
            const auto [end, ec] =
                std::from_chars(value.data(), value.data() + std::min(space, value.size()), row);
            if (ec != std::errc() || space == std::string::npos) {
                return std::nullopt;
            }
            t.annotations.push_back({row, value.substr(space + 1)});
        } else if (key == "warning_after_source") {
            t.warnings.push_back(path + value);
        } else if (key == "warning") {
            t.warnings.push_back(value);
        }
    }
    if (!ours || t.fileColumns.empty() || t.fileColumns.size() > store.columns().size()) {
        return std::nullopt;
    }
    for (std::size_t k = 0; k < t.fileColumns.size(); ++k) {
        if (store.columns()[k].name != t.fileColumns[k]) {
            return std::nullopt;
        }
    }
    t.names = t.fileColumns;
    t.rows = store.rows();
    return t;
}
StoreSource canonicalSource(const std::string& path) {
    StoreSource now = describeSource(path);
    // One cache whatever the path's spelling ("./a.csv", a link to it).
    std::error_code canonical;
    if (const auto c = std::filesystem::weakly_canonical(now.path, canonical); !canonical) {
        now.path = c.string();
    }
    return now;
}

std::optional<ImportedTable> openCachedTable(const std::string& folder, const StoreSource& now,
                                             const std::string& path, bool checkPath) {
    std::error_code ec;
    if (!std::filesystem::exists(folder + "/store.meta", ec)) {
        return std::nullopt;
    }
    try {
        std::shared_ptr<SampleStore> store = SampleStore::open(folder);
        if (!storeMatches(*store, now) || (checkPath && store->source().path != now.path)) {
            return std::nullopt;
        }
        std::optional<io::TextTable> table = tableFromStore(*store, path);
        if (!table) {
            return std::nullopt;
        }
        return ImportedTable{std::move(store), std::move(*table), true};
    } catch (const StoreError&) {
        return std::nullopt; // damaged or unreadable: rebuilt
    } catch (const std::exception&) {
        return std::nullopt; // a meta file whose numbers do not parse
    }
}

std::optional<ImportedTable> openCacheEntry(const std::string& cached, const StoreSource& now,
                                            const std::string& path) {
    std::optional<ImportedTable> hit = openCachedTable(cached, now, path, true);
    if (hit) {
        // Used now: the last entry the bounded cache would remove.
        std::error_code ec;
        std::filesystem::last_write_time(cached, std::filesystem::file_time_type::clock::now(), ec);
    }
    return hit;
}

std::string buildFolder(const ImportOptions& options, const std::string& cached,
                        const std::string& tempPrefix) {
    return options.useCache
               ? cached + ".part-" + uniqueSuffix()
               : (std::filesystem::temp_directory_path() / (tempPrefix + uniqueSuffix())).string();
}

std::shared_ptr<SampleStore> keepInCache(FolderGuard& guard, const std::string& folder,
                                         const std::string& cached, const std::string& cacheRoot,
                                         const ImportOptions& options) {
    std::error_code ec;
    std::filesystem::remove_all(cached, ec);
    std::filesystem::rename(folder, cached, ec);
    if (ec) {
        throw StoreError(StoreError::Kind::Io,
                         cached + ": cannot keep the imported store: " + ec.message());
    }
    guard.release();
    std::shared_ptr<SampleStore> store = SampleStore::open(cached);
    if (options.cacheLimitBytes > 0) {
        (void)trimCache(cacheRoot, cached, options.cacheLimitBytes);
    }
    return store;
}
} // namespace imutester::store
