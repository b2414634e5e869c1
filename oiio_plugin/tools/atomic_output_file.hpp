// An output written to a temporary file beside its target and renamed into place when done.
#pragma once

#include <string>

namespace sspc::cli {

/// Owns a temporary file "<dir>/.<name>.<pid>.sspc-tmp<ext>" next to a target path. The file
/// is created empty by reserve() (proving the directory is writable before any long work), is
/// written by the caller, and becomes the target on commit(); destroying an uncommitted
/// AtomicOutputFile removes it, and so does a hard interrupt (interrupt_guard.hpp).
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
    /// The final path.
    const std::string& target() const { return target_; }

    /// Renames the temporary file onto the target. Returns false with `error` on failure
    /// (the temporary file is then removed).
    bool commit(std::string& error);

    /// Removes the temporary file now (if any and not committed).
    void discard();

  private:
    std::string target_;
    std::string temporary_;
    int guard_slot_ = -1;
    bool committed_ = false;
};

}  // namespace sspc::cli
