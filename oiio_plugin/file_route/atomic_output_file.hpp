// SPDX-License-Identifier: GPL-3.0-or-later
// An output written to a temporary file beside its target and renamed into place when done.
#pragma once

#include <string>
#include <vector>

namespace sspc::file_route {

/// Owns a temporary file "<dir>/.<name>.<host>.<pid>.sspc-tmp<ext>" next to a target path. The file
/// is created empty by reserve() (proving the directory is writable before any long work) and
/// stays open: the caller writes through descriptor() (checked_output_proxy.hpp), so what is
/// renamed is the very file reserved, even if the directory was replaced meanwhile. commit()
/// flushes it to disk and renames it onto the target, so the target is at every moment either
/// absent, its old content or the complete new file, whatever happens to the process.
/// Destroying an uncommitted AtomicOutputFile removes the temporary file, and so does a hard
/// interrupt (interrupt_guard.hpp); only a SIGKILL or a crash can leave it behind, and
/// remove_debris() then clears it on the next run.
/// Removes the temporary files an earlier run left beside `target` when it was killed: those
/// named as this host's AtomicOutputFile names them for `target` whose process is gone. Files
/// of live processes, of other hosts (on a shared disk) and of any other name are not touched.
/// Returns the files removed.
std::vector<std::string> remove_debris(const std::string& target);

class AtomicOutputFile {
  public:
    AtomicOutputFile() = default;
    AtomicOutputFile(const AtomicOutputFile&) = delete;
    AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;
    ~AtomicOutputFile();

    /// Creates the temporary file for `target`. Returns false with `error` naming the target
    /// and the reason ("out/x.exr: cannot create a file in 'out': Permission denied").
    bool reserve(const std::string& target, std::string& error);

    /// The temporary file to write (empty before reserve()).
    const std::string& temporary_path() const { return temporary_; }
    /// The open temporary file, for writing (-1 before reserve() and after commit()).
    int descriptor() const { return descriptor_; }
    /// The final path.
    const std::string& target() const { return target_; }

    /// Flushes the temporary file to disk, closes it and renames it onto the target. Returns
    /// false with `error` naming the target on failure (the temporary file is then removed),
    /// e.g. "out/x.exr: cannot rename '...' into place: the directory 'out' was removed".
    bool commit(std::string& error);

    /// Removes the temporary file now (if any and not committed).
    void discard();

  private:
    std::string target_;
    std::string temporary_;
    int descriptor_ = -1;
    int guard_slot_ = -1;
    bool committed_ = false;
};

}  // namespace sspc::file_route
