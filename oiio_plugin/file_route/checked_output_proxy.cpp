// SPDX-License-Identifier: GPL-3.0-or-later
#include "checked_output_proxy.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "interrupt_guard.hpp"

namespace sspc::file_route {

CheckedOutputProxy::CheckedOutputProxy(int descriptor, const std::string& name)
    : descriptor_(descriptor), name_(name) {}

bool CheckedOutputProxy::seek(std::int64_t offset) {
    if (offset < 0) return false;
    std::lock_guard<std::mutex> lock(mutex_);
    position_ = offset;
    return true;
}

std::int64_t CheckedOutputProxy::tell() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return position_;
}

size_t CheckedOutputProxy::write(const void* buf, size_t size) {
    std::lock_guard<std::mutex> lock(mutex_);
    const size_t written = write_at(buf, size, position_);
    position_ += std::int64_t(written);
    return written;
}

std::string CheckedOutputProxy::error() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return error_;
}

size_t CheckedOutputProxy::pwrite(const void* buf, size_t size, std::int64_t offset) {
    std::lock_guard<std::mutex> lock(mutex_);
    return write_at(buf, size, offset);
}

size_t CheckedOutputProxy::size() const {
    struct stat st {};
    return fstat(descriptor_, &st) == 0 ? size_t(st.st_size) : 0;
}

size_t CheckedOutputProxy::write_at(const void* buf, size_t size, std::int64_t offset) {
    if (failed_) return 0;  // a file with a hole in it is no better than a short one
    // Writing a large frame takes a while; after a signal it would not be kept anyway. (Only
    // the signal flag: OpenEXR may write from its own threads.)
    if (interrupt_requested()) {
        failed_ = true;
        error_ = "interrupted";
        return 0;
    }
    const char* bytes = static_cast<const char*>(buf);
    size_t done = 0;
    while (done < size) {
        const ssize_t n =
            ::pwrite(descriptor_, bytes + done, size - done, off_t(offset) + off_t(done));
        if (n > 0) {
            done += size_t(n);
        } else if (n < 0 && errno == EINTR) {
            continue;
        } else {
            // n == 0 cannot make progress either; a full disk gives ENOSPC, RLIMIT_FSIZE EFBIG.
            failed_ = true;
            error_ = n < 0 ? std::strerror(errno) : "the write made no progress";
            break;
        }
    }
    return done;
}

}  // namespace sspc::file_route
