#pragma once

#include <string>

namespace imutester::store {

// A name part no other import of this process or of another one takes ("<pid>-<n>"): for the
// folders a store is built in before it is renamed into the cache.
[[nodiscard]] std::string uniqueSuffix();

// Removes a folder being built when it goes out of scope, unless released (an error or a cancel
// leaves nothing behind).
class FolderGuard {
public:
    explicit FolderGuard(std::string folder)
        : folder_(std::move(folder)) {}
    ~FolderGuard();
    FolderGuard(const FolderGuard&) = delete;
    FolderGuard& operator=(const FolderGuard&) = delete;
    void release() noexcept { folder_.clear(); }

private:
    std::string folder_;
};

} // namespace imutester::store
