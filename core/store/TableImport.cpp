#include "store/TableImport.h"

#include "store/CsvBodyParser.h"
#include "store/Derived.h"
#include "store/Folders.h"
#include "store/ImportCache.h"
#include "store/TextWindow.h"

#include "io/InputError.h"
#include "io/RowScanner.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

namespace imutester::store {
namespace {

// A head (comment lines before the first two rows) longer than this goes to io::loadTextTable.
constexpr std::size_t kMaxHeadBytes = std::size_t{64} << 20;

// The head of the file (Head), read until its second content line and parsed with
// io::parseTextTable.
Head readHead(const InputFile& file, const std::string& path) {
    Head head;
    std::string text;
    std::vector<std::pair<std::size_t, std::size_t>> contentLines; // offset, length in text
    std::size_t scanned = 0; // bytes of text already split into lines
    std::uint64_t offset = 0;
    bool eof = false;
    char block[1 << 16];
    while (contentLines.size() < 2) {
        const std::size_t nl = text.find('\n', scanned);
        if (nl == std::string::npos) {
            if (eof) {
                if (scanned < text.size()) {
                    // The last line, unterminated.
                    ++head.lines;
                    if (!io::trimBlanks(std::string_view(text).substr(scanned)).empty() &&
                        io::trimBlanks(std::string_view(text).substr(scanned)).front() != '#') {
                        contentLines.emplace_back(scanned, text.size() - scanned);
                    }
                    scanned = text.size();
                }
                break;
            }
            if (text.size() > kMaxHeadBytes) {
                head.tooLong = true;
                return head;
            }
            const std::size_t got = file.readAt(block, sizeof block, offset);
            if (got == 0) {
                eof = true;
                continue;
            }
            text.append(block, got);
            offset += got;
            continue;
        }
        ++head.lines;
        const std::string_view line =
            io::trimBlanks(std::string_view(text).substr(scanned, nl - scanned));
        if (!line.empty() && line.front() != '#') {
            contentLines.emplace_back(scanned, nl - scanned);
        }
        scanned = nl + 1;
    }
    text.resize(scanned);
    head.end = scanned;
    // Same messages as the loader for everything in the head (a bad first row, no data, ...).
    head.table = io::parseTextTable(text, path);
    head.recording =
        std::any_of(head.table.header.begin(), head.table.header.end(), [](const std::string& h) {
            return std::string_view(h).starts_with("format: imutester-recording");
        });
    if (head.end < file.size()) {
        // A body follows, so both content lines exist and are terminated.
        const std::string first = text.substr(contentLines[0].first, contentLines[0].second);
        bool firstIsData = true;
        try {
            firstIsData = io::parseTextTable(first + "\n", path).rows == 1;
        } catch (const io::InputError&) {
            firstIsData = false; // a header row alone: "no numeric data rows after the header"
        }
        if (head.recording) {
            head.context = "# format: imutester-recording\n";
            head.contextLines = 1;
        }
        head.context += first + "\n";
        ++head.contextLines;
        if (!firstIsData) {
            head.context += text.substr(contentLines[1].first, contentLines[1].second) + "\n";
            ++head.contextLines;
        }
    }
    return head;
}

// Runs the body's pieces on worker threads and hands them to the writer in order.
class Pipeline {
public:
    Pipeline(const CsvBodyParser& parser, unsigned threads)
        : parser_(parser)
        , pieces_(parser.pieces())
        , slots_(std::max<std::size_t>(2, std::size_t{threads} * 2)) {
        const unsigned workers = static_cast<unsigned>(
            std::min<std::size_t>(threads, std::max<std::size_t>(1, pieces_)));
        // One thread: the caller parses each piece itself when it takes it (no hand-over).
        for (unsigned w = 0; threads > 1 && pieces_ > 0 && w < workers; ++w) {
            workers_.emplace_back([this] { work(); });
        }
    }
    ~Pipeline() {
        {
            const std::lock_guard<std::mutex> lock(mutex_);
            stop_ = true;
        }
        changed_.notify_all();
        for (std::thread& t : workers_) {
            t.join();
        }
    }
    Pipeline(const Pipeline&) = delete;
    Pipeline& operator=(const Pipeline&) = delete;

    [[nodiscard]] std::size_t pieces() const noexcept { return pieces_; }

    // The parsed piece (pieces are taken in order); wakes every 50 ms to call poll.
    template <class Poll> Slot& take(std::size_t piece, Poll&& poll) {
        Slot& slot = slots_[piece % slots_.size()];
        if (workers_.empty()) {
            poll();
            parser_.parse(piece, slot);
            slot.piece = piece;
            return slot;
        }
        std::unique_lock<std::mutex> lock(mutex_);
        while (!(slot.done && slot.piece == piece)) {
            changed_.wait_for(lock, std::chrono::milliseconds(50));
            lock.unlock();
            poll();
            lock.lock();
        }
        return slot;
    }

    // The piece is written: its slot may take the next one.
    void release(Slot& slot) {
        {
            const std::lock_guard<std::mutex> lock(mutex_);
            slot.done = false;
            ++merged_;
        }
        changed_.notify_all();
    }

private:
    void work() {
        while (true) {
            std::size_t piece = 0;
            {
                std::unique_lock<std::mutex> lock(mutex_);
                // Bounded: at most slots_.size() pieces parsed ahead of the writer.
                changed_.wait(lock, [&] {
                    return stop_ || next_ >= pieces_ || next_ < merged_ + slots_.size();
                });
                if (stop_ || next_ >= pieces_) {
                    return;
                }
                piece = next_++;
            }
            Slot& slot = slots_[piece % slots_.size()];
            parser_.parse(piece, slot);
            {
                const std::lock_guard<std::mutex> lock(mutex_);
                slot.piece = piece;
                slot.done = true;
            }
            changed_.notify_all();
        }
    }

    const CsvBodyParser& parser_;
    std::size_t pieces_;
    std::vector<Slot> slots_;
    std::vector<std::thread> workers_;
    std::mutex mutex_;
    std::condition_variable changed_;
    std::size_t next_ = 0;
    std::size_t merged_ = 0;
    bool stop_ = false;
};

struct Built {
    std::shared_ptr<const SampleStore> store;
    io::TextTable table;
};

std::vector<ColumnSpec> columnSpecs(const io::TextTable& table, bool typed) {
    std::vector<ColumnSpec> specs;
    for (const std::string& name : table.fileColumns) {
        ValueType type = ValueType::Float64;
        if (typed) {
            type = io::isCounterOrClock(name) ? ValueType::Int64 : ValueType::Int32;
        }
        specs.push_back({name, type});
    }
    return specs;
}

// Writes the head's rows (already parsed by io::parseTextTable) as the store's first block.
void writeHeadRows(StoreWriter& writer, const io::TextTable& table,
                   const std::vector<ColumnSpec>& specs) {
    std::vector<std::vector<std::byte>> blocks(specs.size());
    std::vector<std::span<const std::byte>> spans;
    for (std::size_t k = 0; k < specs.size(); ++k) {
        for (const double v : table.columns[k]) {
            std::byte bytes[8];
            if (specs[k].type == ValueType::Float64) {
                std::memcpy(bytes, &v, 8);
            } else {
                const bool narrow = specs[k].type == ValueType::Int32;
                const double bound = narrow ? 2147483647.0 : 9007199254740992.0;
                if (!(v == std::floor(v) && std::fabs(v) <= bound)) {
                    throw NeedsFloat{};
                }
                if (narrow) {
                    const auto i = static_cast<std::int32_t>(v);
                    std::memcpy(bytes, &i, 4);
                } else {
                    const auto i = static_cast<std::int64_t>(v);
                    std::memcpy(bytes, &i, 8);
                }
            }
            blocks[k].insert(blocks[k].end(), bytes, bytes + widthOf(specs[k].type));
        }
        spans.emplace_back(blocks[k]);
    }
    writer.appendBlock(table.rows, spans);
}

StoreSource withAttributes(const StoreSource& source, const io::TextTable& table) {
    StoreSource finished = source;
    const auto attributes = tableAttributes(table);
    finished.attributes.insert(finished.attributes.end(), attributes.begin(), attributes.end());
    return finished;
}

// A file whose head is too long for the fast path: io::loadTextTable, then the store.
Built buildSlowly(const std::string& path, const std::string& folder, const StoreSource& source) {
    io::TextTable table = io::loadTextTable(path);
    const std::vector<ColumnSpec> specs = columnSpecs(table, false);
    StoreWriter writer(folder, specs);
    writeHeadRows(writer, table, specs);
    table.columns.clear();
    writer.setSyncOnFinish(false);
    writer.finish(withAttributes(source, table));
    return {writer.store(), std::move(table)};
}

class Importer {
public:
    Importer(const std::string& path, const ImportOptions& options, const ImportProgress& progress)
        : path_(path)
        , options_(options)
        , progress_(progress)
        , threads_(options.threads > 0 ? options.threads
                                       : std::max(1u, std::thread::hardware_concurrency())) {}

    // Parses into a new store in folder, finished with source.
    Built build(const InputFile& file, const std::string& folder, const StoreSource& source) {
        const Head head = readHead(file, path_);
        if (head.tooLong) {
            return buildSlowly(path_, folder, source);
        }
        if (head.recording) {
            try {
                return buildFast(file, head, folder, source, true);
            } catch (const NeedsFloat&) {
                // A recording with a value that is not a count: every column as float64.
            }
        }
        return buildFast(file, head, folder, source, false);
    }

private:
    void checkCancel() const {
        if (progress_.cancel != nullptr && progress_.cancel->load()) {
            throw ImportCancelled(path_);
        }
    }

    void report(double fraction, bool force = false) {
        if (!progress_.progress) {
            return;
        }
        const auto now = std::chrono::steady_clock::now();
        if (force || now - lastReport_ >= std::chrono::milliseconds(50)) {
            lastReport_ = now;
            progress_.progress(std::clamp(fraction, 0.0, 1.0));
        }
    }

    Built buildFast(const InputFile& file, const Head& head, const std::string& folder,
                    const StoreSource& source, bool typed) {
        io::TextTable table = head.table;
        const std::vector<ColumnSpec> specs = columnSpecs(table, typed);
        auto writer = std::make_unique<StoreWriter>(folder, specs);
        writeHeadRows(*writer, table, specs);
        table.columns.clear();
        std::vector<ValueType> types;
        for (const ColumnSpec& c : specs) {
            types.push_back(c.type);
        }
        const CsvBodyParser parser(path_, file, head, types, options_.pieceBytes,
                                   options_.readBytes);
        std::size_t line = head.lines + 1; // the number of the next piece's first line
        std::uint64_t done = head.end;
        const double total = static_cast<double>(std::max<std::uint64_t>(1, file.size()));
        report(static_cast<double>(done) / total, true);
        {
            Pipeline pipeline(parser, threads_);
            std::vector<std::span<const std::byte>> blocks(specs.size());
            for (std::size_t piece = 0; piece < pipeline.pieces(); ++piece) {
                checkCancel();
                Slot& slot = pipeline.take(piece, [&] {
                    checkCancel();
                    report(static_cast<double>(done) / total);
                });
                if (slot.failure) {
                    std::rethrow_exception(slot.failure);
                }
                if (slot.needsFloat) {
                    throw NeedsFloat{};
                }
                for (const io::TableAnnotation& a : slot.annotations) {
                    table.annotations.push_back({table.rows + a.row, a.text});
                }
                for (std::size_t k = 0; k < specs.size(); ++k) {
                    blocks[k] = std::span<const std::byte>(slot.columns[k].get(),
                                                           slot.rows * widthOf(specs[k].type));
                }
                writer->appendBlock(slot.rows, blocks);
                table.rows += slot.rows;
                if (slot.error) {
                    const io::InputError& e = *slot.error;
                    if (slot.errorLine == 0) {
                        throw e;
                    }
                    throw io::InputError(e.source(), line + slot.errorLine - 1, e.column(),
                                         e.reason());
                }
                if (slot.droppedLine) {
                    table.warnings.push_back(
                        io::truncatedRowWarning(path_, line + *slot.droppedLine - 1));
                }
                line += slot.lines;
                done += slot.bytes;
                pipeline.release(slot);
                report(static_cast<double>(done) / total);
            }
        }
        checkCancel();
        // A cache: a crash before its pages reach the disk leaves files that do not match
        // the meta file's row count, and the store is rebuilt.
        writer->setSyncOnFinish(false);
        writer->finish(withAttributes(source, table));
        std::shared_ptr<const SampleStore> store = writer->store();
        report(1.0, true);
        return {std::move(store), std::move(table)};
    }

    const std::string& path_;
    const ImportOptions& options_;
    const ImportProgress& progress_;
    unsigned threads_;
    std::chrono::steady_clock::time_point lastReport_{};
};

} // namespace

std::size_t resolveColumn(const io::TextTable& table, const std::string& selector) {
    const auto named = std::find(table.fileColumns.begin(), table.fileColumns.end(), selector);
    if (named != table.fileColumns.end()) {
        return static_cast<std::size_t>(named - table.fileColumns.begin());
    }
    const std::size_t width = table.fileColumns.size();
    std::size_t number = 0;
    const auto [end, ec] =
        std::from_chars(selector.data(), selector.data() + selector.size(), number);
    if (ec == std::errc() && end == selector.data() + selector.size()) {
        if (number >= 1 && number <= width) {
            return number - 1;
        }
        throw io::InputError(table.source, 0, 0,
                             "column " + selector + " does not exist (the file has " +
                                 std::to_string(width) + " columns, numbered from 1)");
    }
    std::string known;
    for (const std::string& name : table.fileColumns) {
        known += (known.empty() ? "" : ", ") + name;
    }
    throw io::InputError(table.source, 0, 0,
                         "no column named '" + selector + "' (columns: " + known + ")");
}

ImportedTable importTable(const std::string& path, const ImportOptions& options,
                          const ImportProgress& progress) {
    const InputFile file(path);
    const StoreSource now = canonicalSource(path);
    const std::string cacheRoot =
        options.cacheFolder.empty() ? defaultCacheFolder() : options.cacheFolder;
    const std::string cached = cacheRoot + "/" + hashName(now.path);
    if (options.useCache) {
        if (auto beside = openCachedTable(storeFolderBeside(path), now, path, false)) {
            return std::move(*beside);
        }
        if (auto hit = openCacheEntry(cached, now, path)) {
            return std::move(*hit);
        }
    }
    const std::string folder = buildFolder(options, cached, "imutester-import-");
    FolderGuard guard(folder);
    Importer importer(path, options, progress);
    Built built = importer.build(file, folder, now);
    if (!options.useCache) {
        // The store keeps its files open; their names go now, so nothing stays on disk.
        return {std::move(built.store), std::move(built.table), false};
    }
    built.store.reset();
    return {keepInCache(guard, folder, cached, cacheRoot, options), std::move(built.table), false};
}

} // namespace imutester::store