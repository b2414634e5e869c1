// SPDX-License-Identifier: GPL-3.0-or-later
// Helpers shared by the oiio_plugin tests: running the sspc binary, scratch directories, and
// reading channels back from EXR files.
#pragma once

#include <OpenImageIO/imagebuf.h>

#include <cstdint>
#include <string>
#include <vector>

#include "sspc_command.hpp"

namespace sspc::test {

/// The example frame's files (examples/data).
std::string example_file(const std::string& name);

/// The built sspc binary.
std::string sspc_binary();

/// What a finished command did.
struct CommandResult {
    int exit_code = -1;  ///< the exit status, or 128 + signal when killed by one
    std::string out;     ///< stdout
    std::string err;     ///< stderr
};

/// Runs sspc with `args` (no shell), waiting for it to finish.
CommandResult run_sspc(const std::vector<std::string>& args);

/// Runs the command's code with `args` in this process (sspc::file_route::run_sspc with RunHooks
/// `hooks`; notes are dropped unless hooks.message is set): no process start, so tests of
/// many failing runs stay quick. A usage error comes back with exit_code 2 and its message.
sspc::file_route::RunResult run_sspc_in_process(const std::vector<std::string>& args,
                                                sspc::file_route::RunHooks hooks = {});

/// Starts sspc with `args` in the background; returns its process id (stdout/stderr to files
/// in `dir`).
int start_sspc(const std::vector<std::string>& args, const std::string& dir);

/// Waits for process `pid`; returns its exit status (128 + signal when killed by one).
int wait_for(int pid);

/// A fresh empty directory below the test temporary directory, removed at destruction.
class ScratchDir {
  public:
    ScratchDir();
    ~ScratchDir();
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;
    /// `name` inside the directory.
    std::string file(const std::string& name) const { return path_ + "/" + name; }
    const std::string& path() const { return path_; }
    /// Names of the entries in the directory, sorted (temporary files included).
    std::vector<std::string> entries() const;

  private:
    std::string path_;
};

/// The raw 32-bit patterns of float channel `channel` of `file` (empty when missing).
std::vector<std::uint32_t> channel_bits(const std::string& file, const std::string& channel);

/// The float values of channel `channel` of `file` (empty when missing).
std::vector<float> channel_values(const std::string& file, const std::string& channel);

/// The spec of subimage 0 of `file` (empty spec when unreadable).
OIIO::ImageSpec file_spec(const std::string& file);

/// Options that make a run take about a second: one epoch, a 5x5 window, 2 hidden layers,
/// 64-pixel patches in batches of 4, 2 threads, quiet.
std::vector<std::string> fast_options();

/// `a` followed by `b`.
std::vector<std::string> operator+(std::vector<std::string> a, const std::vector<std::string>& b);

}  // namespace sspc::test
