#include "atomic_output_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "interrupt_guard.hpp"

namespace sspc::cli {

AtomicOutputFile::~AtomicOutputFile() { discard(); }

bool AtomicOutputFile::reserve(const std::string& target, std::string& error) {
    discard();
    const std::filesystem::path path(target);
    const std::filesystem::path dir = path.parent_path();
    const std::string name = path.filename().string();
    if (name.empty() || name == "." || name == "..") {
        error = target + ": not a file name";
        return false;
    }
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
        error = target + ": is a directory";
        return false;
    }
    const std::string dir_text = dir.empty() ? "." : dir.string();
    for (int attempt = 0; attempt < 100; ++attempt) {
        std::string temporary_name = "." + name + "." + std::to_string(getpid());
        if (attempt > 0) temporary_name.append("-").append(std::to_string(attempt));
        temporary_name.append(".sspc-tmp").append(path.extension().string());
        const std::string candidate = (dir / temporary_name).string();
        const int fd = open(candidate.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd >= 0) {
            close(fd);
            target_ = target;
            temporary_ = candidate;
            guard_slot_ = guard_temporary_path(candidate);
            committed_ = false;
            return true;
        }
        if (errno != EEXIST) {
            error =
                target + ": cannot create a file in '" + dir_text + "': " + std::strerror(errno);
            return false;
        }
    }
    error = target + ": cannot create a temporary file in '" + dir_text + "'";
    return false;
}

bool AtomicOutputFile::commit(std::string& error) {
    if (temporary_.empty() || committed_) {
        error = target_ + ": nothing to commit";
        return false;
    }
    if (std::rename(temporary_.c_str(), target_.c_str()) != 0) {
        error =
            target_ + ": cannot rename '" + temporary_ + "' into place: " + std::strerror(errno);
        discard();
        return false;
    }
    committed_ = true;
    forget_temporary_path(guard_slot_);
    guard_slot_ = -1;
    return true;
}

void AtomicOutputFile::discard() {
    if (!temporary_.empty() && !committed_) std::remove(temporary_.c_str());
    forget_temporary_path(guard_slot_);
    guard_slot_ = -1;
    temporary_.clear();
}

}  // namespace sspc::cli
