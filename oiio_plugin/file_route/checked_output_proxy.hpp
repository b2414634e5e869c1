// SPDX-License-Identifier: GPL-3.0-or-later
// An OpenImageIO output proxy over an open file descriptor whose every write is checked.
//
// OIIO's own file writer goes through stdio and OpenEXR writes its last pixel chunk while the
// file is closed, where a failed flush is silently dropped: on a full disk (or past RLIMIT_FSIZE)
// OIIO reported success for a truncated EXR. Writing through this proxy instead, the first
// failed write is remembered and the caller sees it (error()) however the writer reacts.
#pragma once

#include <OpenImageIO/filesystem.h>

#include <mutex>
#include <string>

namespace sspc::file_route {

class CheckedOutputProxy final : public OIIO::Filesystem::IOProxy {
  public:
    /// Writes to `descriptor` (an empty file opened for writing; not owned, not closed). `name`
    /// is the file's path, for messages.
    CheckedOutputProxy(int descriptor, const std::string& name);

    const char* proxytype() const override { return "sspc-checked-fd"; }
    bool seek(int64_t offset) override;
    size_t write(const void* buf, size_t size) override;
    size_t pwrite(const void* buf, size_t size, int64_t offset) override;
    size_t size() const override;

    // error() says why a write failed ("No space left on device"); empty while none did.

  private:
    // Writes all of `buf` at `offset`; on failure records the error and returns the bytes written.
    size_t write_at(const void* buf, size_t size, int64_t offset);

    int descriptor_;
    mutable std::mutex mutex_;
    bool failed_ = false;
};

}  // namespace sspc::file_route
