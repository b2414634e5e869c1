// SPDX-License-Identifier: GPL-3.0-or-later
#include "atomic_output_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <utility>
#include <vector>

#include "interrupt_guard.hpp"

namespace sspc::file_route {

namespace {

std::string directory_of(const std::string& path) {
    const std::filesystem::path dir = std::filesystem::path(path).parent_path();
    return dir.empty() ? "." : dir.string();
}

std::string host_name() {
    char host[256] = {};
    if (gethostname(host, sizeof host - 1) != 0 || host[0] == '\0') return "localhost";
    return host;
}

// "<name>.<host>.<pid>" begins every temporary name of this process for `name`.
std::string temporary_stem(const std::string& name, const std::string& host, long pid) {
    return "." + name + "." + host + "." + std::to_string(pid);
}

// The process that made temporary file `file` of target `name` on this host, or 0 when the
// file is not such a temporary: ".<name>.<host>.<pid>[-k].sspc-tmp<ext>".
long temporary_owner(const std::string& file, const std::string& name, const std::string& host,
                     const std::string& ext) {
    const std::string head = "." + name + "." + host + ".", tail = ".sspc-tmp" + ext;
    if (file.size() <= head.size() + tail.size() || file.rfind(head, 0) != 0 ||
        file.compare(file.size() - tail.size(), tail.size(), tail) != 0)
        return 0;
    const std::string middle = file.substr(head.size(), file.size() - head.size() - tail.size());
    const std::string pid = middle.substr(0, middle.find('-'));
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) return 0;
    return std::stol(pid);
}

bool process_alive(long pid) { return kill(pid_t(pid), 0) == 0 || errno == EPERM; }

}  // namespace

std::vector<std::string> remove_debris(const std::string& target) {
    const std::filesystem::path path(target);
    const std::string name = path.filename().string(), ext = path.extension().string();
    const std::string host = host_name();
    std::vector<std::string> removed;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(directory_of(target), ec)) {
        const std::string file = entry.path().filename().string();
        const long owner = temporary_owner(file, name, host, ext);
        if (owner <= 0 || owner == long(getpid()) || process_alive(owner)) continue;
        if (entry.is_regular_file(ec) && std::filesystem::remove(entry.path(), ec))
            removed.push_back(entry.path().string());
    }
    return removed;
}

namespace {}  // namespace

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
    const std::string dir_text = directory_of(target);
    const std::string stem = temporary_stem(name, host_name(), long(getpid()));
    for (int attempt = 0; attempt < 100; ++attempt) {
        std::string temporary_name = stem;
        if (attempt > 0) temporary_name.append("-").append(std::to_string(attempt));
        temporary_name.append(".sspc-tmp").append(path.extension().string());
        const std::string candidate = (dir / temporary_name).string();
        const int fd = open(candidate.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd >= 0) {
            target_ = target;
            temporary_ = candidate;
            descriptor_ = fd;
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
    if (temporary_.empty() || committed_ || descriptor_ < 0) {
        error = target_ + ": nothing to commit";
        return false;
    }
    // Written data can still fail to reach the disk (a full or remote file system reports it
    // only now); and without fsync a power loss after the rename could leave an empty target.
    if (fsync(descriptor_) != 0 || close(std::exchange(descriptor_, -1)) != 0) {
        error = target_ + ": cannot write '" + temporary_ + "': " + std::strerror(errno);
        discard();
        return false;
    }
    if (std::rename(temporary_.c_str(), target_.c_str()) != 0) {
        const int rename_errno = errno;
        const std::string dir = directory_of(target_);
        std::error_code ec;
        std::string why = std::strerror(rename_errno);
        if (rename_errno == ENOENT)
            why = std::filesystem::is_directory(dir, ec)
                      ? "the temporary file was removed during the run"
                      : "the directory '" + dir + "' was removed during the run";
        error = target_ + ": cannot rename '" + temporary_ + "' into place: " + why;
        discard();
        return false;
    }
    committed_ = true;
    forget_temporary_path(guard_slot_);
    guard_slot_ = -1;
    // The rename itself reaches the disk with the directory; the target is in place either way,
    // so a failure here (rare: an I/O error) only weakens durability and is not reported.
    const int dir_fd = open(directory_of(target_).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dir_fd >= 0) {
        fsync(dir_fd);
        close(dir_fd);
    }
    return true;
}

void AtomicOutputFile::discard() {
    if (descriptor_ >= 0) close(std::exchange(descriptor_, -1));
    if (!temporary_.empty() && !committed_) std::remove(temporary_.c_str());
    forget_temporary_path(guard_slot_);
    guard_slot_ = -1;
    temporary_.clear();
}

}  // namespace sspc::file_route
