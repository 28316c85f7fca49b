#include "logs/ByteSource.h"

#include "io/InputError.h"

#include <algorithm>
#include <cerrno>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace imutester::logs {
namespace {

constexpr std::size_t kWindowBytes = std::size_t{1} << 20;

} // namespace

void ByteSource::fail(std::uint64_t offset, const std::string& reason) const {
    throw io::InputError(name_, 0, 0, at(offset, reason));
}

std::string ByteSource::at(std::uint64_t offset, const std::string& reason) {
    return "byte " + std::to_string(offset) + ": " + reason;
}

FileSource::FileSource(const std::string& path, const ReadProgress* report)
    : ByteSource(path)
    , report_(report) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) {
        throw io::InputError(path, 0, 0, std::string("cannot open: ") + std::strerror(errno));
    }
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
        ::close(fd_);
        throw io::InputError(path, 0, 0, "not a regular file");
    }
    size_ = static_cast<std::uint64_t>(st.st_size);
#ifdef POSIX_FADV_SEQUENTIAL
    ::posix_fadvise(fd_, 0, 0, POSIX_FADV_SEQUENTIAL);
#endif
}

FileSource::~FileSource() {
    if (fd_ >= 0) {
        ::close(fd_);
    }
}

std::span<const std::uint8_t> FileSource::view(std::uint64_t offset, std::size_t n) {
    auto readAt = [this](std::uint64_t at, std::uint8_t* dst, std::size_t count) {
        std::size_t done = 0;
        while (done < count) {
            const ssize_t got =
                ::pread(fd_, dst + done, count - done, static_cast<off_t>(at + done));
            if (got < 0 && errno == EINTR) {
                continue;
            }
            if (got <= 0) {
                fail(at + done, got == 0 ? std::string("file shrank while being read")
                                         : std::string("read error: ") + std::strerror(errno));
            }
            done += static_cast<std::size_t>(got);
        }
    };
    if (n > kWindowBytes) {
        reportAt(offset);
        large_.resize(n);
        readAt(offset, large_.data(), n);
        return {large_.data(), n};
    }
    if (offset < windowOffset_ || offset + n > windowOffset_ + windowBytes_) {
        reportAt(offset);
        window_.resize(kWindowBytes);
        windowOffset_ = offset;
        windowBytes_ =
            static_cast<std::size_t>(std::min<std::uint64_t>(kWindowBytes, size_ - offset));
        readAt(offset, window_.data(), windowBytes_);
    }
    return {window_.data() + (offset - windowOffset_), n};
}

void FileSource::reportAt(std::uint64_t offset) const {
    if (report_ == nullptr) {
        return;
    }
    if (report_->cancel != nullptr && report_->cancel->load(std::memory_order_relaxed)) {
        throw ReadCancelled(name());
    }
    if (report_->progress && size_ > 0) {
        report_->progress(static_cast<double>(offset) / static_cast<double>(size_));
    }
}

} // namespace imutester::logs
