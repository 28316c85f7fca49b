#include "store/TextWindow.h"

#include "io/InputError.h"
#include "io/RowScanner.h"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace imutester::store {

InputFile::InputFile(const std::string& path)
    : path_(path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) {
        throw io::InputError(path, 0, 0, std::string("cannot open: ") + std::strerror(errno));
    }
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || S_ISDIR(st.st_mode)) {
        const int error = S_ISDIR(st.st_mode) ? EISDIR : errno;
        ::close(fd_);
        throw io::InputError(path, 0, 0, std::string("read error: ") + std::strerror(error));
    }
    size_ = static_cast<std::uint64_t>(st.st_size);
}

InputFile::~InputFile() {
    ::close(fd_);
}

std::size_t InputFile::readAt(char* to, std::size_t n, std::uint64_t offset) const {
    while (true) {
        const ssize_t got = ::pread(fd_, to, n, static_cast<off_t>(offset));
        if (got >= 0) {
            return static_cast<std::size_t>(got);
        }
        if (errno != EINTR) {
            throw io::InputError(path_, 0, 0, std::string("read error: ") + std::strerror(errno));
        }
    }
}

TextWindow::TextWindow(const InputFile& file, std::uint64_t from, std::uint64_t limit,
                       std::size_t chunk, std::unique_ptr<char[]>& buffer, std::size_t& capacity,
                       const std::string& path)
    : file_(file)
    , path_(path)
    , chunk_(std::max<std::size_t>(1, chunk))
    , base_(from)
    , next_(from)
    , limit_(limit) {
    // Room for a window and a line of the loader's longest: the general path reads a line
    // of up to io::kMaxLineBytes + 1 bytes into one piece of memory.
    const std::size_t needed = chunk_ + io::kMaxLineBytes + 2;
    if (capacity < needed) {
        // Not value-initialised: only the bytes read are ever touched.
        buffer.reset(new char[needed]);
        capacity = needed;
    }
    data_ = buffer.get();
    capacity_ = capacity;
}

const char* TextWindow::fill(const char* p, std::size_t want) {
    const auto kept = static_cast<std::size_t>(end() - p);
    if (kept >= want || complete()) {
        return p;
    }
    want = std::min(want, capacity_);
    std::memmove(data_, p, kept);
    base_ = offsetOf(p);
    size_ = kept;
    while (size_ < want && next_ < limit_) {
        const std::size_t ask =
            static_cast<std::size_t>(std::min<std::uint64_t>(want - size_, limit_ - next_));
        const std::size_t got = file_.readAt(data_ + size_, ask, next_);
        if (got == 0) {
            throw io::InputError(path_, 0, 0, "read error: the file got shorter while read");
        }
        size_ += got;
        next_ += got;
    }
    return data_;
}

} // namespace imutester::store
