// Writes the seed corpora of the fuzz_logs_* targets (tests/fuzz/corpus/logs_<reader>/) with the
// independent writers of LogWriters.h: small files of every format and compression, each under
// the 4096 bytes scripts/fuzz.sh lets the fuzzer use. Usage: write_log_fuzz_seeds CORPUS_DIR
#include "LogWriters.h"

#include <filesystem>
#include <iostream>

using namespace imutester::test::logwriters;
namespace fs = std::filesystem;

namespace {

// The bag header record is padded to 4096 bytes by the format; the seeds leave the padding out
// (the reader does not use the header's index position).
Bytes withoutBagPadding(Bytes bag) {
    const std::size_t at = 13;
    std::uint32_t headerLen = 0;
    std::memcpy(&headerLen, bag.data() + at, 4);
    const std::size_t dataLenAt = at + 4 + headerLen;
    std::uint32_t pad = 0;
    std::memcpy(&pad, bag.data() + dataLenAt, 4);
    const std::uint32_t zero = 0;
    std::memcpy(bag.data() + dataLenAt, &zero, 4);
    bag.erase(bag.begin() + static_cast<long>(dataLenAt + 4),
              bag.begin() + static_cast<long>(dataLenAt + 4 + pad));
    return bag;
}

Bytes readAll(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

} // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::cerr << "usage: write_log_fuzz_seeds CORPUS_DIR\n";
        return 2;
    }
    const fs::path root = argv[1];
    for (const char* d : {"logs_ulog", "logs_rosbag", "logs_mcap", "logs_sqlite", "logs_csv"}) {
        fs::create_directories(root / d);
    }
    const std::vector<ImuSample> s = makeSamples(8, 200.0, 3);
    const std::vector<ImuSample> one = makeSamples(1, 200.0, 4);
    const std::vector<ImuSample> two = makeSamples(2, 200.0, 6);
    writeFile((root / "logs_ulog/plain.ulg").string(), ulog(s, {false, false, false}));
    writeFile((root / "logs_ulog/dropout_instances.ulg").string(), ulog(s, {true, false, true}));
    writeFile((root / "logs_ulog/appended.ulg").string(), ulog(s, {false, true, false}));
    for (const char* c : {"none", "bz2", "lz4"}) {
        writeFile((root / "logs_rosbag" / (std::string(c) + ".bag")).string(),
                  withoutBagPadding(rosbag(two, c, 2)));
    }
    for (const char* c : {"", "zstd", "lz4"}) {
        const std::string n = *c ? c : "none";
        writeFile((root / "logs_mcap" / (n + "_summary.mcap")).string(), mcap(two, c, true, 2));
        writeFile((root / "logs_mcap" / (n + ".mcap")).string(), mcap(one, c, false));
    }
    const fs::path tmp = fs::temp_directory_path() / "imutester-seeds";
    fs::create_directories(tmp);
    for (const bool jazzy : {false, true}) {
        SqliteOptions o;
        o.pageSize = 512;
        o.metadataYaml = false;
        o.definitionsTable = jazzy;
        const std::string db = sqliteBag(tmp.string(), "seed", makeSamples(2, 200.0, 5), o);
        writeFile((root / "logs_sqlite" / (jazzy ? "jazzy.db3" : "humble.db3")).string(),
                  readAll(db));
    }
    fs::remove_all(tmp);
    const std::string e = euroc(s);
    // The CSV target's first byte picks the unit: 0 detects it.
    writeText((root / "logs_csv/euroc.csv").string(), std::string(1, '\0') + e);
    writeText((root / "logs_csv/us_spacing.csv").string(),
              std::string(1, '\0') + "timestamp,gx,gy\n100,1,2\n5100,2,3\n10100,3,4\n");
    writeText((root / "logs_csv/seconds_given.csv").string(),
              std::string(1, '\4') + "time;ax\n0.000;1\n0.005;2\n0.010;3\n");
    writeText((root / "logs_csv/cut.csv").string(),
              std::string(1, '\0') + "# timestamp [ms] gx\n0 1\n5 2\n10");
    return 0;
}
