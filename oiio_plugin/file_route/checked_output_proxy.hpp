// SPDX-License-Identifier: GPL-3.0-or-later
// An output over an open file descriptor whose every write is checked.
//
// A writer that goes through stdio can lose a failed flush at close (OpenImageIO's EXR writer
// reported success for a truncated file on a full disk, or past RLIMIT_FSIZE). Writing through
// this proxy instead, the first failed write is remembered and the caller sees it (error())
// however the writer reacts.
#pragma once

#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>

namespace sspc::file_route {

class CheckedOutputProxy {
  public:
    /// Writes to `descriptor` (an empty file opened for writing; not owned, not closed). `name`
    /// is the file's path, for messages.
    CheckedOutputProxy(int descriptor, const std::string& name);
    CheckedOutputProxy(const CheckedOutputProxy&) = delete;
    CheckedOutputProxy& operator=(const CheckedOutputProxy&) = delete;

    /// Moves the position write() writes at; false for a negative offset.
    bool seek(std::int64_t offset);
    /// The position write() writes at next.
    std::int64_t tell() const;
    /// Writes `size` bytes at the position and advances it; returns the bytes written (fewer
    /// after a failure, which error() then explains).
    size_t write(const void* buf, size_t size);
    /// Writes `size` bytes at `offset`; the position is unchanged.
    size_t pwrite(const void* buf, size_t size, std::int64_t offset);
    /// The file's size now.
    size_t size() const;
    /// Why a write failed ("No space left on device"); empty while none did.
    std::string error() const;
    /// The file's path, for messages.
    const std::string& name() const { return name_; }

  private:
    // Writes all of `buf` at `offset`; on failure records the error and returns the bytes written.
    size_t write_at(const void* buf, size_t size, std::int64_t offset);

    int descriptor_;
    std::string name_;
    mutable std::mutex mutex_;
    std::int64_t position_ = 0;
    bool failed_ = false;
    std::string error_;
};

}  // namespace sspc::file_route
