#include "logstore/LogStore.h"

#include "logs/LogImport.h"
#include "logs/LogReader.h"
#include "store/Derived.h"
#include "store/Folders.h"
#include "store/SampleStore.h"

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

namespace imutester::logstore {
namespace {

namespace fs = std::filesystem;

// Bumped when what a log's store holds changes: older entries are then rebuilt.
constexpr const char* kLogStoreVersion = "1";

// What identifies a log's store besides its file: the selection it was read with.
std::string selectionKey(const std::string& path, const logs::ReadOptions& read) {
    std::string key =
        std::string("log ") + kLogStoreVersion + "\n" + path + "\n" + read.topic + "\n";
    for (const std::string& c : read.columns) {
        key += c;
        key += '\x1f';
    }
    key += "\n";
    key += read.csvTimeUnit ? std::string(logs::timeUnitName(*read.csvTimeUnit)) : "detected";
    return key;
}

// The selection as one line in the store's meta file (the key spans lines).
std::string keyFact(const std::string& key) {
    return std::string(kLogStoreVersion) + " " + store::hashName(key);
}

// The names loadLog gives the picked columns: as selected, else the axis, else the field.
std::vector<std::string> columnNames(const std::vector<logs::LogColumn>& picked,
                                     const logs::ReadOptions& read) {
    std::vector<std::string> names;
    for (std::size_t k = 0; k < picked.size(); ++k) {
        names.push_back(!read.columns.empty() && k < read.columns.size()
                            ? read.columns[k]
                            : (picked[k].axis.empty() ? picked[k].name : picked[k].axis));
    }
    return names;
}

// The rows of the selected topic straight into a store writer.
class StoreRows : public logs::RowSink {
public:
    StoreRows(std::string folder, const logs::ReadOptions& read)
        : folder_(std::move(folder))
        , read_(read) {}

    void columns(const std::vector<logs::LogColumn>& picked) override {
        if (writer_) {
            return;
        }
        std::vector<store::ColumnSpec> specs;
        for (const std::string& name : columnNames(picked, read_)) {
            specs.push_back({name, store::ValueType::Float64});
        }
        writer_ = std::make_unique<store::StoreWriter>(folder_, std::move(specs));
        writer_->setSyncOnFinish(false); // a cache: rebuilt from the log when damaged
    }
    void row(std::int64_t, const std::vector<double>& values) override {
        for (std::size_t k = 0; k < values.size(); ++k) {
            writer_->put(k, values[k]);
        }
        writer_->endRow();
        ++rows_;
    }

    [[nodiscard]] std::size_t rows() const noexcept { return rows_; }
    [[nodiscard]] store::StoreWriter* writer() const noexcept { return writer_.get(); }
    void drop() { writer_.reset(); }

private:
    std::string folder_;
    const logs::ReadOptions& read_;
    std::unique_ptr<store::StoreWriter> writer_;
    std::size_t rows_ = 0;
};

std::string number(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.17g", v);
    return buffer;
}

// The timing as store attributes, one fact each ("timing_*").
void addTiming(std::vector<std::pair<std::string, std::string>>& a, const logs::TimingQuality& q) {
    std::string figures = std::to_string(q.samples);
    for (const double v : {q.medianIntervalS, q.rateHz, q.meanIntervalS, q.jitterRmsS, q.jitterMaxS,
                           q.longestGapS, q.missingSamples}) {
        figures += ' ';
        figures += number(v);
    }
    for (const std::size_t n : {q.outOfOrder, q.duplicates, q.gaps, q.bursts}) {
        figures += ' ';
        figures += std::to_string(n);
    }
    a.emplace_back("timing_figures", figures);
    std::string histogram;
    for (std::size_t i = 0; i < q.histogram.size() && i < q.histogramCentres.size(); ++i) {
        histogram += number(q.histogramCentres[i]);
        histogram += ':';
        histogram += std::to_string(q.histogram[i]);
        histogram += ' ';
    }
    a.emplace_back("timing_histogram", histogram);
    for (const logs::TimingGap& g : q.gapList) {
        a.emplace_back("timing_gap", std::to_string(g.row) + " " + number(g.atS) + " " +
                                         number(g.durationS) + " " + number(g.missing));
    }
    for (const std::string& action : q.actions) {
        a.emplace_back("timing_action", action);
    }
}

void finishInto(store::StoreWriter& writer, const store::StoreSource& now, const std::string& key,
                const logs::LogImport& r) {
    store::StoreSource source = now;
    source.attributes = store::tableAttributes(r.table);
    source.attributes.emplace_back("log_import", keyFact(key));
    addTiming(source.attributes, r.timing);
    writer.finish(source);
}

std::optional<store::ImportedTable> openCached(const std::string& folder,
                                               const store::StoreSource& now,
                                               const std::string& path, const std::string& key) {
    std::error_code ec;
    if (!fs::exists(folder + "/store.meta", ec)) {
        return std::nullopt;
    }
    try {
        std::shared_ptr<store::SampleStore> s = store::SampleStore::open(folder);
        if (!store::storeMatches(*s, now) || s->source().path != now.path) {
            return std::nullopt;
        }
        bool same = false;
        for (const auto& [k, v] : s->source().attributes) {
            same = same || (k == "log_import" && v == keyFact(key));
        }
        std::optional<io::TextTable> table = store::tableFromStore(*s, path);
        if (!same || !table || !storedTiming(*s)) {
            return std::nullopt;
        }
        return store::ImportedTable{std::move(s), std::move(*table), true};
    } catch (const std::exception&) {
        return std::nullopt; // damaged or unreadable: rebuilt
    }
}

} // namespace

store::ImportedTable importLog(const std::string& path, const logs::ReadOptions& read,
                               const store::ImportOptions& options) {
    store::StoreSource now = store::describeSource(path);
    std::error_code canonical;
    if (const auto c = fs::weakly_canonical(now.path, canonical); !canonical) {
        now.path = c.string();
    }
    const std::string key = selectionKey(now.path, read);
    const std::string root =
        options.cacheFolder.empty() ? store::defaultCacheFolder() : options.cacheFolder;
    const std::string cached = root + "/" + store::hashName(key);
    if (options.useCache) {
        if (auto hit = openCached(cached, now, path, key)) {
            std::error_code ec;
            fs::last_write_time(cached, fs::file_time_type::clock::now(), ec); // a use
            return std::move(*hit);
        }
    }
    const std::string folder =
        options.useCache
            ? cached + ".part-" + store::uniqueSuffix()
            : (fs::temp_directory_path() / ("imutester-log-" + store::uniqueSuffix())).string();
    store::FolderGuard guard(folder);

    logs::LogImport r;
    std::shared_ptr<const store::SampleStore> built;
    {
        StoreRows rows(folder, read);
        logs::ReadOptions streamed = read;
        streamed.rows = &rows;
        r.log = logs::readTopic(path, streamed);
        r.timing = logs::analyseTable(r.log);
        if (rows.writer() != nullptr && rows.rows() == r.log.rows() && r.log.columns.empty() &&
            r.timing.outOfOrder == 0 && r.timing.duplicates == 0) {
            // In order, nothing to repair (repairTiming would return the same figures): the
            // streamed store is the table.
            logs::describeLog(r, path, read);
            finishInto(*rows.writer(), now, key, r);
            built = rows.writer()->store();
        } else {
            rows.drop();
        }
    }
    if (!built) {
        // Timestamps to sort or deduplicate: read again, in memory, repaired, then written.
        if (r.log.columns.empty()) {
            r = logs::loadLog(path, read);
        } else {
            r.timing = logs::repairTiming(r.log);
            logs::describeLog(r, path, read);
        }
        std::vector<store::ColumnSpec> specs;
        for (const std::string& name : r.table.fileColumns) {
            specs.push_back({name, store::ValueType::Float64});
        }
        std::error_code ec;
        fs::remove_all(folder, ec);
        store::StoreWriter writer(folder, specs);
        writer.setSyncOnFinish(false);
        for (std::size_t row = 0; row < r.table.rows; ++row) {
            for (std::size_t c = 0; c < specs.size(); ++c) {
                writer.put(c, r.table.columns[c][row]);
            }
            writer.endRow();
        }
        finishInto(writer, now, key, r);
        built = writer.store();
    }
    r.table.columns.clear();
    r.table.columns.shrink_to_fit();
    if (!options.useCache) {
        // The store keeps its files open; their names go now (guard), so nothing stays on disk.
        return {std::move(built), std::move(r.table), false};
    }
    built.reset();
    std::error_code ec;
    fs::remove_all(cached, ec);
    fs::rename(folder, cached, ec);
    if (ec) {
        throw store::StoreError(store::StoreError::Kind::Io,
                                cached + ": cannot keep the log's store: " + ec.message());
    }
    guard.release();
    std::shared_ptr<store::SampleStore> reopened = store::SampleStore::open(cached);
    if (options.cacheLimitBytes > 0) {
        (void)store::trimCache(root, cached, options.cacheLimitBytes);
    }
    return {std::move(reopened), std::move(r.table), false};
}

std::optional<logs::TimingQuality> storedTiming(const store::SampleStore& store) {
    logs::TimingQuality q;
    bool figures = false;
    try {
        for (const auto& [key, value] : store.source().attributes) {
            std::istringstream in(value);
            if (key == "timing_figures") {
                in >> q.samples >> q.medianIntervalS >> q.rateHz >> q.meanIntervalS >>
                    q.jitterRmsS >> q.jitterMaxS >> q.longestGapS >> q.missingSamples >>
                    q.outOfOrder >> q.duplicates >> q.gaps >> q.bursts;
                figures = !in.fail();
            } else if (key == "timing_histogram") {
                std::string bin;
                while (in >> bin) {
                    const auto colon = bin.find(':');
                    if (colon == std::string::npos) {
                        return std::nullopt;
                    }
                    q.histogramCentres.push_back(std::stod(bin.substr(0, colon)));
                    q.histogram.push_back(std::stoull(bin.substr(colon + 1)));
                }
            } else if (key == "timing_gap") {
                logs::TimingGap g;
                in >> g.row >> g.atS >> g.durationS >> g.missing;
                if (in.fail()) {
                    return std::nullopt;
                }
                q.gapList.push_back(g);
            } else if (key == "timing_action") {
                q.actions.push_back(value);
            }
        }
    } catch (const std::exception&) {
        return std::nullopt; // a number that does not parse: not ours, or damaged
    }
    if (!figures) {
        return std::nullopt;
    }
    return q;
}

} // namespace imutester::logstore
