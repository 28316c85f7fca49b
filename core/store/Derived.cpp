#include "store/Derived.h"

#include "store/Folders.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace imutester::store {
namespace {

constexpr std::string_view kMagic = "imutester-derived 1\n";

std::string fileName(std::string_view key) {
    return hashName(key) + ".bin";
}

std::filesystem::path derivedPath(const SampleStore& store, std::string_view key) {
    return std::filesystem::path(store.folder()) / "derived" / fileName(key);
}

// Everything that says which store, and which data of it, a file was made from.
std::string header(const SampleStore& store, std::string_view key, std::size_t payload) {
    std::ostringstream h;
    h << kMagic << "key: " << key << "\nrows: " << store.rows()
      << "\nsource_size: " << store.source().size << "\nsource_mtime_ns: " << store.source().mtimeNs
      << "\nbytes: " << payload << "\n\n";
    return h.str();
}

} // namespace

bool readDerivedInto(const SampleStore& store, std::string_view key, void* out, std::size_t bytes) {
    std::ifstream in(derivedPath(store, key), std::ios::binary | std::ios::ate);
    if (!in) {
        return false;
    }
    const std::string expected = header(store, key, bytes);
    if (in.tellg() != static_cast<std::streamoff>(expected.size() + bytes)) {
        return false; // another length: a cut or stale file, or another payload
    }
    std::string head(expected.size(), '\0');
    in.seekg(0);
    if (!in.read(head.data(), static_cast<std::streamsize>(head.size())) || head != expected) {
        return false; // another store, key or version
    }
    return static_cast<bool>(in.read(static_cast<char*>(out), static_cast<std::streamsize>(bytes)));
}

std::string hashName(std::string_view text) {
    std::uint64_t h = 1469598103934665603ull; // FNV-1a, 64 bits
    for (const char c : text) {
        h ^= static_cast<unsigned char>(c);
        h *= 1099511628211ull;
    }
    char out[17];
    std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
    return out;
}

std::optional<std::string> readDerived(const SampleStore& store, std::string_view key) {
    std::ifstream in(derivedPath(store, key), std::ios::binary | std::ios::ate);
    if (!in) {
        return std::nullopt;
    }
    const std::streamoff size = in.tellg();
    if (size <= 0) {
        return std::nullopt;
    }
    std::string text(static_cast<std::size_t>(size), '\0');
    in.seekg(0);
    if (!in.read(text.data(), size)) {
        return std::nullopt;
    }
    const std::size_t end = text.find("\n\n");
    if (end == std::string::npos) {
        return std::nullopt;
    }
    const std::size_t payload = text.size() - end - 2;
    if (text.compare(0, end + 2, header(store, key, payload)) != 0) {
        return std::nullopt; // another store, key, version or length: a cut or stale file
    }
    text.erase(0, end + 2);
    return text;
}

bool writeDerived(const SampleStore& store, std::string_view key, std::string_view bytes) noexcept {
    try {
        const std::filesystem::path dir = std::filesystem::path(store.folder()) / "derived";
        std::error_code ec;
        // Never the store's folder itself: a store whose folder is gone (a small file imported
        // without a cache keeps only its open files) keeps nothing, and leaves nothing behind.
        if (!std::filesystem::is_directory(store.folder(), ec)) {
            return false;
        }
        std::filesystem::create_directory(dir, ec);
        if (ec) {
            return false;
        }
        const std::filesystem::path path = derivedPath(store, key);
        const std::filesystem::path part = dir / (fileName(key) + ".part-" + uniqueSuffix());
        {
            std::ofstream out(part, std::ios::binary | std::ios::trunc);
            out << header(store, key, bytes.size());
            out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
            out.flush();
            if (!out) {
                out.close();
                std::filesystem::remove(part, ec);
                return false;
            }
        }
        // Whole or not at all: a reader never sees a half-written file under the final name.
        std::filesystem::rename(part, path, ec);
        if (ec) {
            std::filesystem::remove(part, ec);
            return false;
        }
        return true;
    } catch (...) {
        return false;
    }
}

} // namespace imutester::store
