#include "store/Folders.h"

#include <atomic>
#include <filesystem>
#include <system_error>

#include <unistd.h>

namespace imutester::store {

std::string uniqueSuffix() {
    static std::atomic<unsigned> counter{0};
    return std::to_string(::getpid()) + "-" + std::to_string(counter.fetch_add(1));
}

FolderGuard::~FolderGuard() {
    if (!folder_.empty()) {
        std::error_code ec;
        std::filesystem::remove_all(folder_, ec);
    }
}

} // namespace imutester::store
