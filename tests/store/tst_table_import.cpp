// store::importTable against io::loadTextTable: the same table and the same messages on many
// files, whatever the threads and the piece size; the cache (hit, stale, damaged, cancelled).
#include "io/InputError.h"
#include "io/TextTable.h"
#include "store/Derived.h"
#include "store/ImportCache.h"
#include "store/SampleStore.h"
#include "store/TableImport.h"

#include <QtTest>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

using namespace imutester;

namespace {

// Piece sizes and read windows (ImportOptions::pieceBytes, readBytes): windows smaller than a
// row inside small pieces, small windows inside large pieces, and the defaults' window.
constexpr std::pair<qulonglong, qulonglong> kPieceAndRead[] = {
    {17, 256 << 10}, {29, 7}, {29, 256 << 10}, {1 << 20, 100}, {1 << 20, 256 << 10}};

void writeFile(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
}

// A recording as core/recording writes it (header, gap lines), with rows and gaps enough to
// cross many piece boundaries.
std::string recording(std::size_t rows, bool gaps) {
    std::mt19937 random(12);
    std::uniform_int_distribution<int> counts(-40000, 40000);
    std::string t = "# IMUTester recording\n# format: imutester-recording 1\n# rate_hz: 1000\n"
                    "# gyro_scale_dps_per_lsb: 0.07\nseq,t_us,ax,ay,az,gx,gy,gz,mx,my,mz\n";
    if (gaps) {
        t += "# gap before the first row\n";
    }
    for (std::size_t i = 0; i < rows; ++i) {
        if (gaps && i % 37 == 5) {
            t += "# gap: 2 samples missing (seq ";
            t += std::to_string(i);
            t += ")\n";
        }
        t += std::to_string(i);
        t += ',';
        t += std::to_string(i * 1000 + 3000000000ull);
        for (int k = 0; k < 9; ++k) {
            t += ',';
            t += std::to_string(counts(random));
        }
        t += '\n';
    }
    if (gaps) {
        t += "# recording stopped\n";
    }
    return t;
}

// Numbers in the forms a CSV holds (signs, exponents, long mantissas, leading '+').
std::string plain(std::size_t rows, const std::string& delimiter, bool header, bool crlf) {
    std::mt19937 random(3);
    std::normal_distribution<double> noise(0.0, 1.0);
    const char* eol = crlf ? "\r\n" : "\n";
    std::string t = "# plain\n";
    if (header) {
        t += std::string("time") + delimiter + "\"gyro_x\"" + delimiter + "temp" + eol;
    }
    for (std::size_t i = 0; i < rows; ++i) {
        std::ostringstream row;
        row.precision(17);
        row << i * 0.01 << delimiter << noise(random) * 1e-3;
        switch (i % 5) {
        case 0:
            row << delimiter << "+" << 20 + noise(random);
            break;
        case 1:
            row << delimiter << "2.5e1";
            break;
        case 2:
            row << delimiter << ".5";
            break;
        case 3:
            row << delimiter << "-0";
            break;
        default:
            row << delimiter << "123456789012345678901234";
        }
        t += row.str() + eol;
        if (i % 23 == 11) {
            t += std::string("  # note ") + std::to_string(i) + eol;
        }
        if (i % 31 == 7) {
            t += eol;
        }
    }
    return t;
}

std::vector<double> column(const store::ImportedTable& t, std::size_t k) {
    std::vector<double> v(t.store->rows());
    t.store->read<double>(k, 0, std::span<double>(v));
    return v;
}

void compareTables(const io::TextTable& ref, const store::ImportedTable& got) {
    const io::TextTable& t = got.table;
    QCOMPARE(t.source, ref.source);
    QCOMPARE(t.fileColumns, ref.fileColumns);
    QCOMPARE(t.names, ref.names);
    QCOMPARE(t.header, ref.header);
    QCOMPARE(t.warnings, ref.warnings);
    QCOMPARE(t.rows, ref.rows);
    QCOMPARE(t.delimiter, ref.delimiter);
    QVERIFY(t.columns.empty());
    QCOMPARE(t.annotations.size(), ref.annotations.size());
    for (std::size_t i = 0; i < ref.annotations.size(); ++i) {
        QCOMPARE(t.annotations[i].row, ref.annotations[i].row);
        QCOMPARE(t.annotations[i].text, ref.annotations[i].text);
    }
    QCOMPARE(got.store->rows(), ref.rows);
    QCOMPARE(got.store->columns().size(), ref.columns.size());
    for (std::size_t k = 0; k < ref.columns.size(); ++k) {
        QCOMPARE(got.store->columns()[k].name, ref.fileColumns[k]);
        QVERIFY2(column(got, k) == ref.columns[k], ("column " + std::to_string(k)).c_str());
    }
}

std::string loadError(const std::string& path) {
    try {
        (void)io::loadTextTable(path);
    } catch (const io::InputError& e) {
        return e.what();
    }
    return "no error";
}

} // namespace

class TestTableImport : public QObject {
    Q_OBJECT
private slots:
    void init();
    void equalsLoader_data();
    void equalsLoader();
    void recordingColumnsAreTyped();
    void sameErrors_data();
    void sameErrors();
    void cacheHit();
    void changedFileIsRebuilt();
    void damagedStoreIsRebuilt_data();
    void damagedStoreIsRebuilt();
    void storeBesideTheRecordingIsUsed();
    void cancelLeavesNoStore();
    void fileCutWhileImportedIsAnError();
    void withoutCacheNothingStays();
    void cacheIsBounded();

private:
    QTemporaryDir dir_;
    std::string cache_;
    [[nodiscard]] std::string path(const char* name) const {
        return dir_.filePath(QString::fromLatin1(name)).toStdString();
    }
    [[nodiscard]] store::ImportOptions options(unsigned threads = 2,
                                               std::size_t piece = std::size_t{8} << 20,
                                               std::size_t read = std::size_t{256} << 10) const {
        store::ImportOptions o;
        o.cacheFolder = cache_;
        o.threads = threads;
        o.pieceBytes = piece;
        o.readBytes = read;
        return o;
    }
};

void TestTableImport::init() {
    QVERIFY(dir_.isValid());
    cache_ = dir_.filePath(QStringLiteral("cache")).toStdString();
    std::filesystem::remove_all(cache_);
}

void TestTableImport::equalsLoader_data() {
    QTest::addColumn<QByteArray>("text");
    QTest::addColumn<uint>("threads");
    QTest::addColumn<qulonglong>("piece");
    QTest::addColumn<qulonglong>("read");
    // A recording's rows without its header, to follow rows of another.
    const auto rowsOf = [](const std::string& rec) { return rec.substr(rec.find("mz\n") + 3); };
    const std::vector<std::pair<const char*, std::string>> files = {
        {"recording with gaps", recording(90, true)},
        {"recording without gaps", recording(90, false)},
        {"recording, last row cut", recording(60, true) + "60,3000060000,12,-4"},
        {"recording, last row whole but unterminated",
         recording(60, false) + "60,1,2,3,4,5,6,7,8,9,10"},
        {"recording, not counts", recording(50, false) + "50,3000050000,1,2,3,4.5,5,6,7,8,9\n"},
        {"recording, 25 digits", recording(50, false) +
                                     "50,1234567890123456789012345,1,2,3,4,5,6,7,8,9\n"
                                     "51,3000051000,1,2,3,4,5,6,7,8,-9\n"},
        {"recording, 300 digits at the end",
         recording(50, false) + "50,1,2,3,4,5,6,7,8,9," + std::string(300, '7') + "\n"},
        // Rows the recordings' fast path leaves to the others (a sign, blanks, CR LF, rows
        // longer than its 64-byte window), with fast rows before and after them.
        {"recording, signs, blanks and CR LF",
         recording(60, false) + "60,3000060000,+1,2, 3,4 ,5,6,7,8,9\n" +
             "61,3000061000,1,2,3,4,5,6,7,8,9\r\n" + "62,3000062000,-1,-2,-3,4,5,6,7,8,9\n" +
             rowsOf(recording(40, false))},
        {"recording, long rows", recording(30, false) +
                                     "30,123456789012345,-123456,234567,-345678,456789,567890,"
                                     "-678901,789012,890123,-901234\n" +
                                     "31,123456789013345,1,2,3,4,5,6,7,8,9\n" +
                                     rowsOf(recording(30, false))},
        {"plain with header", plain(100, ",", true, false)},
        {"plain without header", plain(100, ",", false, false)},
        {"semicolons", plain(120, ";", true, false)},
        {"blanks", plain(120, "   ", true, false)},
        {"tabs", plain(120, "\t", false, false)},
        {"crlf", plain(120, ",", true, true)},
        {"comma and blanks", plain(80, " , ", true, false)},
        {"plain, last row short", plain(80, ",", true, false) + "1.5,2"},
        {"plain, last row unterminated", plain(80, ",", false, false) + "1.5,2,3"},
        {"only two rows", "a,b\n1,2\n3,4\n"},
        {"one row", "# x\n1,2\n"},
        {"header and one row, unterminated", "a,b\n1,2"},
        {"blank lines and comments at the end", plain(40, ";", false, false) + "\n\n# end\n  \n"},
    };
    for (const auto& [name, text] : files) {
        for (const uint threads : {1u, 2u}) {
            // Pieces and read windows small and large, so that rows meet both edges.
            for (const auto& [piece, read] : kPieceAndRead) {
                QTest::addRow("%s, %u threads, %llu-byte pieces read %llu bytes at a time", name,
                              threads, piece, read)
                    << QByteArray::fromStdString(text) << threads << piece << read;
            }
        }
    }
}

void TestTableImport::equalsLoader() {
    QFETCH(QByteArray, text);
    QFETCH(uint, threads);
    QFETCH(qulonglong, piece);
    QFETCH(qulonglong, read);
    const std::string file = path("table.csv");
    writeFile(file, text.toStdString());
    const io::TextTable ref = io::loadTextTable(file);
    const store::ImportedTable got = store::importTable(file, options(threads, piece, read));
    QVERIFY(!got.fromCache);
    compareTables(ref, got);
}

void TestTableImport::recordingColumnsAreTyped() {
    const std::string file = path("rec.csv");
    writeFile(file, recording(40, true));
    const store::ImportedTable got = store::importTable(file, options());
    const auto& c = got.store->columns();
    QCOMPARE(c.size(), std::size_t(11));
    QCOMPARE(c[0].type, store::ValueType::Int64);
    QCOMPARE(c[1].type, store::ValueType::Int64);
    for (std::size_t k = 2; k < c.size(); ++k) {
        QCOMPARE(c[k].type, store::ValueType::Int32);
    }
    // A value that is not a count: every column float64, values as the loader reads them.
    writeFile(file, recording(40, true) + "40,3000040000,1,2,3,4.25,5,6,7,8,9\n");
    const store::ImportedTable mixed = store::importTable(file, options(2, 29));
    QCOMPARE(mixed.store->columns()[0].type, store::ValueType::Float64);
    QCOMPARE(column(mixed, 5).back(), 4.25);
    // A plain file: float64.
    writeFile(file, plain(10, ",", true, false));
    QCOMPARE(store::importTable(file, options()).store->columns()[0].type,
             store::ValueType::Float64);
}

void TestTableImport::sameErrors_data() {
    QTest::addColumn<QByteArray>("text");
    QTest::addColumn<qulonglong>("piece");
    QTest::addColumn<qulonglong>("read");
    const std::string rec = recording(80, true);
    const std::string plainText = plain(80, ",", true, false);
    const std::vector<std::pair<const char*, std::string>> files = {
        {"bad cell deep in a recording", rec + "80,3000080000,1,2,x3,4,5,6,7,8,9\n" + rec},
        {"cell count", rec + "80,3000080000,1,2,3\n"},
        {"lone minus in a recording", rec + "80,3000080000,1,-,3,4,5,6,7,8,9\n" + rec},
        {"double minus in a recording", rec + "80,3000080000,1,--2,3,4,5,6,7,8,9\n"},
        {"minus inside a cell of a recording", rec + "80,3000080000,1,2-3,3,4,5,6,7,8,9\n"},
        {"empty cell in a recording", rec + "80,3000080000,1,,3,4,5,6,7,8,9\n"},
        {"too many cells in a recording", rec + "80,3000080000,1,2,3,4,5,6,7,8,9,10\n"},
        {"empty cell", plainText + "1,,3\n"},
        {"not finite", plainText + "1,inf,3\n"},
        {"overflow", plainText + "1,2,1e999\n"},
        {"text cell", plainText + "1,2,abc\n"},
        {"decimal comma", plain(40, ";", true, false) + "1;2,5;3\n"},
        {"too many cells", plainText + "1,2,3,4\n"},
        {"two errors: the first wins", plainText + "1,2,x\n" + plainText + "1,2\n"},
        {"line longer than 1 MiB", plainText + std::string((1 << 20) + 5, '1') + "\n"},
        {"comment longer than 1 MiB", plainText + "#" + std::string((1 << 20) + 5, 'a') + "\n"},
        {"error in the second row", "a,b\n1,2\n3,x\n4,5\n"},
        {"only comments", "# a\n# b\n\n"},
        {"header and no rows", "# a\na,b\n# b\n"},
        {"empty", ""},
        {"blank delimited, too few", plain(40, " ", false, false) + "1 2\n"},
    };
    for (const auto& [name, text] : files) {
        for (const auto& [piece, read] : kPieceAndRead) {
            QTest::addRow("%s, %llu-byte pieces read %llu bytes at a time", name, piece, read)
                << QByteArray::fromStdString(text) << piece << read;
        }
    }
}

void TestTableImport::sameErrors() {
    QFETCH(QByteArray, text);
    QFETCH(qulonglong, piece);
    QFETCH(qulonglong, read);
    const std::string file = path("bad.csv");
    writeFile(file, text.toStdString());
    const std::string expected = loadError(file);
    QVERIFY(expected != "no error");
    for (const unsigned threads : {1u, 2u}) {
        try {
            (void)store::importTable(file, options(threads, piece, read));
            QFAIL("no error");
        } catch (const io::InputError& e) {
            QCOMPARE(std::string(e.what()), expected);
        }
    }
    // Nothing left behind in the cache for a file that does not load.
    QVERIFY(!std::filesystem::exists(cache_) || std::filesystem::is_empty(cache_));
    const std::string missing = path("missing.csv");
    try {
        (void)store::importTable(missing, options());
        QFAIL("no error");
    } catch (const io::InputError& e) {
        QCOMPARE(std::string(e.what()), loadError(missing));
    }
}

void TestTableImport::cacheHit() {
    const std::string file = path("rec.csv");
    writeFile(file, recording(200, true) + "200,3000200000,1,2");
    const io::TextTable ref = io::loadTextTable(file);
    const store::ImportedTable first = store::importTable(file, options(2, 64));
    QVERIFY(!first.fromCache);
    const store::ImportedTable again = store::importTable(file, options(2, 64));
    QVERIFY(again.fromCache);
    QCOMPARE(again.store->folder(), first.store->folder());
    compareTables(ref, again);
    QCOMPARE(again.table.warnings.size(), std::size_t(1));
    // The same file by another spelling of its path: the same cache, messages in the new one.
    const std::string other = dir_.path().toStdString() + "/./rec.csv";
    const store::ImportedTable spelled = store::importTable(other, options());
    QVERIFY(spelled.fromCache);
    compareTables(io::loadTextTable(other), spelled);
}

void TestTableImport::changedFileIsRebuilt() {
    const std::string file = path("rec.csv");
    writeFile(file, recording(50, true));
    QVERIFY(!store::importTable(file, options()).fromCache);
    // Same size, other content and mtime.
    std::string text = recording(50, true);
    text[text.rfind(",") + 1] = text[text.rfind(",") + 1] == '1' ? '2' : '1';
    writeFile(file, text);
    std::filesystem::last_write_time(file, std::filesystem::last_write_time(file) +
                                               std::chrono::seconds(5));
    const store::ImportedTable touched = store::importTable(file, options());
    QVERIFY(!touched.fromCache);
    compareTables(io::loadTextTable(file), touched);
    // A row more.
    writeFile(file, text + "50,3000050000,1,2,3,4,5,6,7,8,9\n");
    const store::ImportedTable grown = store::importTable(file, options());
    QVERIFY(!grown.fromCache);
    QCOMPARE(grown.table.rows, std::size_t(51));
    compareTables(io::loadTextTable(file), grown);
    QVERIFY(store::importTable(file, options()).fromCache);
}

void TestTableImport::damagedStoreIsRebuilt_data() {
    QTest::addColumn<int>("damage"); // >= 0: cut column file 3 there; -1: no meta; -2: garbage
    for (const int at : {0, 1, 7, 100, 399}) {
        QTest::addRow("column cut at %d", at) << at;
    }
    QTest::newRow("meta deleted") << -1;
    QTest::newRow("meta garbage") << -2;
    QTest::newRow("meta unfinished") << -3;
}

void TestTableImport::damagedStoreIsRebuilt() {
    QFETCH(int, damage);
    const std::string file = path("rec.csv");
    writeFile(file, recording(101, true)); // column 3 (int32): 404 bytes
    const std::string folder = [&] {
        const store::ImportedTable first = store::importTable(file, options());
        return first.store->folder();
    }();
    if (damage >= 0) {
        std::filesystem::resize_file(folder + "/c3.bin", static_cast<std::uintmax_t>(damage));
    } else if (damage == -1) {
        std::filesystem::remove(folder + "/store.meta");
    } else if (damage == -2) {
        writeFile(folder + "/store.meta", "imutester-store 1\nrows: x\n");
    } else {
        std::ifstream in(folder + "/store.meta");
        std::string meta((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        meta.erase(meta.find("rows: "));
        writeFile(folder + "/store.meta", meta);
    }
    const store::ImportedTable rebuilt = store::importTable(file, options());
    QVERIFY(!rebuilt.fromCache);
    compareTables(io::loadTextTable(file), rebuilt);
    QVERIFY(store::importTable(file, options()).fromCache);
}

void TestTableImport::storeBesideTheRecordingIsUsed() {
    const std::string file = path("live.csv");
    writeFile(file, recording(30, true));
    const io::TextTable ref = io::loadTextTable(file);
    const std::string beside = store::storeFolderBeside(file);
    {
        // A live session's store, unfinished (the session still runs): not used.
        store::StoreWriter writer(beside, {{"seq", store::ValueType::Int64}});
        writer.put(0, std::int64_t{1});
        writer.endRow();
        writer.flush();
        const store::ImportedTable got = store::importTable(file, options());
        QVERIFY(!got.fromCache);
        QVERIFY(got.store->folder() != beside);
    }
    std::vector<store::ColumnSpec> specs;
    for (const std::string& name : ref.fileColumns) {
        specs.push_back({name, store::ValueType::Float64});
    }
    store::StoreWriter writer(beside, specs);
    for (std::size_t i = 0; i < ref.rows; ++i) {
        for (std::size_t k = 0; k < specs.size(); ++k) {
            writer.put(k, ref.columns[k][i]);
        }
        writer.endRow();
    }
    store::StoreSource source = store::describeSource(file);
    source.attributes = store::tableAttributes(ref);
    writer.finish(source);
    const store::ImportedTable got = store::importTable(file, options());
    QVERIFY(got.fromCache);
    QCOMPARE(got.store->folder(), beside);
    compareTables(ref, got);
}

void TestTableImport::cancelLeavesNoStore() {
    const std::string file = path("rec.csv");
    writeFile(file, recording(400, true));
    std::atomic<bool> cancel{false};
    std::vector<double> fractions;
    store::ImportProgress progress;
    progress.cancel = &cancel;
    progress.progress = [&](double f) {
        fractions.push_back(f);
        cancel = true;
    };
    QVERIFY_THROWS_EXCEPTION(store::ImportCancelled,
                             (void)store::importTable(file, options(2, 50), progress));
    QVERIFY(!fractions.empty());
    QVERIFY(!std::filesystem::exists(cache_) || std::filesystem::is_empty(cache_));
    // Uncancelled: fractions rise to 1, and the next import is whole.
    cancel = false;
    fractions.clear();
    progress.progress = [&](double f) { fractions.push_back(f); };
    const store::ImportedTable got = store::importTable(file, options(2, 50), progress);
    QVERIFY(!got.fromCache);
    QVERIFY(std::is_sorted(fractions.begin(), fractions.end()));
    QCOMPARE(fractions.back(), 1.0);
    compareTables(io::loadTextTable(file), got);
}

// The file gets shorter after the import measured it (a recording being rewritten, a file
// on a network share): a read error naming the file, nothing left in the cache, no crash (a
// mapped file would have raised SIGBUS).
void TestTableImport::fileCutWhileImportedIsAnError() {
    const std::string file = path("rec.csv");
    const std::string text = recording(4000, true);
    for (const unsigned threads : {1u, 2u}) {
        writeFile(file, text);
        store::ImportProgress progress;
        bool cut = false;
        progress.progress = [&](double) {
            if (!cut) {
                // The first report comes after the head is read, before any piece.
                std::filesystem::resize_file(file, text.size() / 2);
                cut = true;
            }
        };
        try {
            (void)store::importTable(file, options(threads, 4096, 1000), progress);
            QFAIL("no error");
        } catch (const io::InputError& e) {
            QVERIFY(cut);
            QCOMPARE(std::string(e.what()), file + ": read error: the file got shorter while read");
        }
        QVERIFY(!std::filesystem::exists(cache_) || std::filesystem::is_empty(cache_));
    }
}

void TestTableImport::withoutCacheNothingStays() {
    const std::string file = path("rec.csv");
    writeFile(file, recording(70, true));
    store::ImportOptions o = options();
    o.useCache = false;
    const store::ImportedTable got = store::importTable(file, o);
    QVERIFY(!got.fromCache);
    QVERIFY(!std::filesystem::exists(got.store->folder()));
    compareTables(io::loadTextTable(file), got); // read through the still open files
    QVERIFY(!std::filesystem::exists(cache_) || std::filesystem::is_empty(cache_));
}

// The import cache is bounded: after an import, the entries used least recently go until the
// rest fits; a cache hit counts as a use; the entry just opened always stays, and a store opened
// before its entry went stays readable.
void TestTableImport::cacheIsBounded() {
    namespace fs = std::filesystem;
    const auto entryOf = [&](const std::string& file) {
        return fs::path(cache_) / store::hashName(fs::weakly_canonical(file).string());
    };
    const auto entryBytes = [](const fs::path& folder) {
        std::uintmax_t bytes = 0;
        for (const auto& f : fs::recursive_directory_iterator(folder)) {
            bytes += f.is_regular_file() ? f.file_size() : 0;
        }
        return bytes;
    };
    std::vector<std::string> files;
    std::vector<store::ImportedTable> opened;
    for (const char* name : {"a.csv", "b.csv", "c.csv"}) {
        files.push_back(path(name));
        writeFile(files.back(), recording(3000, false));
        opened.push_back(store::importTable(files.back(), options()));
        QVERIFY(fs::exists(entryOf(files.back()) / "store.meta"));
    }
    const auto now = fs::file_time_type::clock::now();
    fs::last_write_time(entryOf(files[0]), now - std::chrono::hours(2));
    fs::last_write_time(entryOf(files[1]), now - std::chrono::hours(1));
    // A hit on a: now b is the least recently used.
    QVERIFY(store::importTable(files[0], options()).fromCache);
    QVERIFY(fs::last_write_time(entryOf(files[0])) > fs::last_write_time(entryOf(files[1])));
    const std::uintmax_t total = entryBytes(entryOf(files[0])) + entryBytes(entryOf(files[1])) +
                                 entryBytes(entryOf(files[2]));
    QCOMPARE(store::trimCache(cache_, entryOf(files[2]).string(), total - 1), std::size_t{1});
    QVERIFY(!fs::exists(entryOf(files[1])));
    QVERIFY(fs::exists(entryOf(files[0])));
    QVERIFY(fs::exists(entryOf(files[2])));
    // An import under a bound of one byte leaves its own entry alone.
    store::ImportOptions tight = options();
    tight.cacheLimitBytes = 1;
    writeFile(path("d.csv"), recording(3000, false));
    const store::ImportedTable d = store::importTable(path("d.csv"), tight);
    QVERIFY(!d.fromCache);
    QVERIFY(fs::exists(entryOf(path("d.csv")) / "store.meta"));
    QVERIFY(!fs::exists(entryOf(files[0])));
    QVERIFY(!fs::exists(entryOf(files[2])));
    // The stores opened before their entries went still read their rows.
    std::vector<double> first(opened[1].store->rows());
    opened[1].store->read(2, 0, std::span<double>(first));
    QCOMPARE(first.size(), std::size_t{3000});
    QCOMPARE(first, column(opened[2], 2));
}

QTEST_GUILESS_MAIN(TestTableImport)
#include "tst_table_import.moc"
