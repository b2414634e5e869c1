// SPDX-License-Identifier: GPL-3.0-or-later
// Faults while the output is written (issue 7): the output directory disappears during the run,
// the file system fills up during the write, the process is killed at any moment. Whatever
// happens, the target name holds nothing, its old content or the complete new file; no
// temporary file is left behind (except by SIGKILL, which nothing can clean up after); the
// inputs are untouched.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "checked_output_proxy.hpp"
#include "native_image.hpp"
#include "run_report.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using sspc::test::channel_bits;
using sspc::test::fast_options;
using sspc::test::ScratchDir;
using sspc::test::operator+;

std::string read_bytes(const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Seed copies in a scratch directory, with their bytes as they were before the run.
struct Inputs {
    explicit Inputs(const ScratchDir& dir) : a(dir.file("seed_a.exr")), b(dir.file("seed_b.exr")) {
        fs::copy_file(sspc::test::example_file("example_A.exr"), a);
        fs::copy_file(sspc::test::example_file("example_B.exr"), b);
        a_bytes = read_bytes(a);
        b_bytes = read_bytes(b);
    }
    void expect_untouched() const {
        EXPECT_TRUE(read_bytes(a) == a_bytes) << a << " changed";
        EXPECT_TRUE(read_bytes(b) == b_bytes) << b << " changed";
    }
    std::string a, b, a_bytes, b_bytes;
};

// Whether `file` is a complete output of the example frame: every channel of every pixel reads
// back (a truncated EXR fails here) and the corrected pass is there.
bool is_complete_output(const std::string& file, std::string& why) {
    const OIIO::ImageSpec spec = sspc::test::file_spec(file);
    if (spec.nchannels != 22 + 4) {
        why = file + " has " + std::to_string(spec.nchannels) + " channels, not 26";
        return false;
    }
    for (const std::string& channel : spec.channelnames)
        if (channel_bits(file, channel).size() != 128u * 128u) {
            why = file + ": channel " + channel + " does not read back whole";
            return false;
        }
    return true;
}

std::string host_name() {
    char host[256] = {};
    return gethostname(host, sizeof host - 1) == 0 && host[0] ? host : "localhost";
}

// The temporary file of the sspc process `pid` on host `host` writing `target`
// (atomic_output_file.hpp).
std::string temporary_of(const std::string& target, int pid,
                         const std::string& host = host_name()) {
    const fs::path t(target);
    return (t.parent_path() / ("." + t.filename().string() + "." + host + "." +
                               std::to_string(pid) + ".sspc-tmp" + t.extension().string()))
        .string();
}

long file_size_or(const std::string& file, long missing) {
    struct stat st {};
    return stat(file.c_str(), &st) == 0 ? long(st.st_size) : missing;
}

TEST(OutputFaults, OutputDirectoryRemovedDuringTheRunIsAnErrorNamingIt) {
    ScratchDir dir;
    const Inputs in(dir);
    const std::string out_dir = dir.file("out");
    fs::create_directory(out_dir);
    const std::string target = out_dir + "/corrected.exr";
    bool removed = false;
    sspc::file_route::RunHooks hooks;
    hooks.progress = [&](float, std::string_view) {
        if (!removed) removed = fs::remove_all(out_dir) > 0;  // its temporary file goes with it
        return true;
    };
    const sspc::file_route::RunResult r = sspc::test::run_sspc_in_process(
        std::vector<std::string>{in.a, in.b, "-o", target} + fast_options(), hooks);
    ASSERT_TRUE(removed);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(r.error.rfind(target + ": ", 0), 0u) << r.error;
    EXPECT_NE(r.error.find("the directory '" + out_dir + "' was removed during the run"),
              std::string::npos)
        << r.error;
    EXPECT_FALSE(fs::exists(out_dir)) << "the run recreated the output directory";
    in.expect_untouched();
}

TEST(OutputFaults, OutputDirectoryReplacedDuringTheRunGetsNoFile) {
    ScratchDir dir;
    const Inputs in(dir);
    const std::string out_dir = dir.file("out");
    fs::create_directory(out_dir);
    const std::string target = out_dir + "/corrected.exr";
    bool replaced = false;
    sspc::file_route::RunHooks hooks;
    hooks.progress = [&](float, std::string_view) {
        if (!replaced) replaced = fs::remove_all(out_dir) > 0 && fs::create_directory(out_dir);
        return true;
    };
    const sspc::file_route::RunResult r = sspc::test::run_sspc_in_process(
        std::vector<std::string>{in.a, in.b, "-o", target} + fast_options(), hooks);
    ASSERT_TRUE(replaced);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(r.error.rfind(target + ": ", 0), 0u) << r.error;
    EXPECT_NE(r.error.find("the temporary file was removed during the run"), std::string::npos)
        << r.error;
    EXPECT_TRUE(fs::is_empty(out_dir)) << "a file appeared in the new directory";
    in.expect_untouched();
}

// /dev/full fails every write with ENOSPC, as a full disk does: the writers must say so.
TEST(OutputFaults, WritersThroughTheCheckedProxyReportAFullDevice) {
    const int fd = open("/dev/full", O_WRONLY | O_CLOEXEC);
    if (fd < 0) GTEST_SKIP() << "no /dev/full";
    sspc::file_route::NativeImage image;
    std::string error;
    ASSERT_TRUE(sspc::file_route::read_native_image(sspc::test::example_file("example_A.exr"),
                                                    sspc::exr::kDefaultMaxPixels, image, error))
        << error;
    sspc::file_route::CheckedOutputProxy exr(fd, "full.exr");
    EXPECT_FALSE(sspc::file_route::write_native_image(exr, image, error));
    EXPECT_EQ(error.rfind("full.exr: ", 0), 0u) << error;
    EXPECT_NE(error.find("No space left on device"), std::string::npos) << error;
    EXPECT_EQ(exr.error(), "No space left on device");

    sspc::file_route::CheckedOutputProxy report(fd, "report.json");
    EXPECT_FALSE(sspc::file_route::write_text_file(report, "report.json", "{}\n", error));
    EXPECT_EQ(error, "report.json: cannot write: No space left on device");
    close(fd);
}

// Runs the sspc binary with `args`, its files limited to `max_file_bytes` (RLIMIT_FSIZE) and
// SIGXFSZ ignored, so that a write past the limit fails with EFBIG as on a full disk. stderr
// goes to `err_file`. Returns the exit status (128 + signal when killed by one).
int run_with_file_size_limit(const std::vector<std::string>& args, rlim_t max_file_bytes,
                             const std::string& err_file) {
    std::vector<std::string> argv_text = {sspc::test::sspc_binary()};
    argv_text.insert(argv_text.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : argv_text) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t pid = fork();
    if (pid == 0) {  // only async-signal-safe calls until exec
        const int err = open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int null = open("/dev/null", O_RDWR);
        if (err < 0 || null < 0) _exit(125);
        dup2(null, STDIN_FILENO);
        dup2(null, STDOUT_FILENO);
        dup2(err, STDERR_FILENO);
        signal(SIGXFSZ, SIG_IGN);  // ignored dispositions survive exec
        const rlimit limit{max_file_bytes, max_file_bytes};
        if (setrlimit(RLIMIT_FSIZE, &limit) != 0) _exit(126);
        execv(argv[0], argv.data());
        _exit(127);
    }
    return sspc::test::wait_for(int(pid));
}

TEST(OutputFaults, FullFileSystemDuringTheWriteLeavesTheOldTargetAndNoTemporaryFile) {
    ScratchDir dir, logs;
    const Inputs in(dir);
    const std::string target = dir.file("out.exr");
    const std::vector<std::string> args = {in.a, in.b, "-o", target};

    // The size of the complete output, from a run without a limit.
    ASSERT_EQ(run_with_file_size_limit(args + fast_options(), RLIM_INFINITY, logs.file("full")), 0)
        << read_bytes(logs.file("full"));
    const long full_size = file_size_or(target, 0);
    ASSERT_GT(full_size, 100000);
    const std::vector<std::uint32_t> corrected = channel_bits(target, "ViewLayer.SSPC.R");
    const std::string old_target = read_bytes(target);  // the previous result, to be kept
    const std::vector<std::string> before = dir.entries();

    // Full in the header, in the pixels, and one byte short: the last bytes are written when
    // OpenEXR closes the file, where a failed write went unnoticed before.
    for (long limit : {1024L, full_size / 2, full_size - 1}) {
        SCOPED_TRACE("file size limit " + std::to_string(limit) + " of " +
                     std::to_string(full_size));
        const int status =
            run_with_file_size_limit(args + fast_options(), rlim_t(limit), logs.file("err"));
        const std::string err = read_bytes(logs.file("err"));
        EXPECT_EQ(status, 1) << err;
        EXPECT_NE(err.find("sspc: error: " + target + ": "), std::string::npos) << err;
        EXPECT_NE(err.find("File too large"), std::string::npos) << err;
        EXPECT_EQ(dir.entries(), before) << "a temporary file was left behind";
        EXPECT_TRUE(read_bytes(target) == old_target) << "the previous output was damaged";
    }
    // Room for exactly the complete file: the limit above was what made those runs fail.
    ASSERT_EQ(run_with_file_size_limit(args + fast_options(), rlim_t(full_size), logs.file("err")),
              0)
        << read_bytes(logs.file("err"));
    std::string why;
    EXPECT_TRUE(is_complete_output(target, why)) << why;
    EXPECT_EQ(channel_bits(target, "ViewLayer.SSPC.R"), corrected);
    EXPECT_EQ(dir.entries(), before);
    in.expect_untouched();
}

// When to kill a run, and what it has done by then.
enum class Moment { AtStart, WhenTheTemporaryFileAppears, WhileTheOutputIsWritten };

struct KillOutcome {
    bool killed = false;         ///< the process was still running when it was stopped
    bool mid_write = false;      ///< it was stopped with its output partly written
    std::string target_at_kill;  ///< the target's bytes while it was stopped
    std::string temporary_path;  ///< its temporary file
};

// Starts sspc writing `target`, stops it (SIGSTOP) at `moment`, records what is on disk, and
// kills it (SIGKILL). Polls as fast as it can: which moment is caught depends on the machine.
KillOutcome kill_run(const std::vector<std::string>& args, const std::string& target, Moment moment,
                     const ScratchDir& logs) {
    KillOutcome o;
    const int pid = sspc::test::start_sspc(args, logs.path());
    EXPECT_GT(pid, 0);
    if (pid <= 0) return o;
    o.temporary_path = temporary_of(target, pid);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    int status = 0;
    bool exited = false;
    while (moment != Moment::AtStart && std::chrono::steady_clock::now() < deadline) {
        const long size = file_size_or(o.temporary_path, -1);
        if (moment == Moment::WhenTheTemporaryFileAppears ? size >= 0 : size > 0) break;
        if (waitpid(pid_t(pid), &status, WNOHANG) == pid) {
            exited = true;  // finished before the moment came
            break;
        }
        std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    if (!exited) {
        // Frozen first, so that what is on disk can be looked at while it cannot change.
        kill(pid_t(pid), SIGSTOP);
        waitpid(pid_t(pid), &status, WUNTRACED);  // returns once stopped (or if it had exited)
        o.killed = WIFSTOPPED(status);
        o.target_at_kill = read_bytes(target);
        o.mid_write = o.killed && file_size_or(o.temporary_path, -1) > 0;
        if (o.killed) {
            kill(pid_t(pid), SIGKILL);
            waitpid(pid_t(pid), &status, 0);
        }
    }
    return o;
}

TEST(OutputFaults, KilledRunLeavesTheTargetOldOrCompleteAndTheInputsUntouched) {
    int caught_mid_write = 0;
    for (Moment moment :
         {Moment::AtStart, Moment::WhenTheTemporaryFileAppears, Moment::WhileTheOutputIsWritten,
          Moment::WhileTheOutputIsWritten, Moment::WhileTheOutputIsWritten}) {
        SCOPED_TRACE("moment " + std::to_string(int(moment)));
        ScratchDir dir, logs;
        const Inputs in(dir);
        const std::string target = dir.file("out.exr");
        // A previous result under the target name (any valid EXR differing from the new one).
        fs::copy_file(sspc::test::example_file("example_ref.exr"), target);
        const std::string old_target = read_bytes(target);
        const std::vector<std::string> before = dir.entries();

        const KillOutcome o =
            kill_run(std::vector<std::string>{in.a, in.b, "-o", target} + fast_options(), target,
                     moment, logs);
        caught_mid_write += o.mid_write;
        const std::string now = read_bytes(target);
        if (now != old_target) {  // the rename happened: it must be the whole new file
            std::string why;
            EXPECT_TRUE(is_complete_output(target, why)) << why;
        }
        if (o.mid_write)
            EXPECT_TRUE(o.target_at_kill == old_target) << "the target changed mid-write";
        // Nothing but the hidden temporary file a SIGKILL cannot remove may have appeared.
        std::vector<std::string> after = dir.entries();
        std::erase(after, fs::path(o.temporary_path).filename().string());
        EXPECT_EQ(after, before);
        in.expect_untouched();
    }
    // How often the write itself was caught depends on the machine's speed; not asserted.
    ::testing::Test::RecordProperty("runs_killed_mid_write", caught_mid_write);
}

// A pid no process has: a child's, once it has exited and been reaped.
int dead_pid() {
    const pid_t child = fork();
    if (child == 0) _exit(0);
    int status = 0;
    waitpid(child, &status, 0);
    return int(child);
}

TEST(OutputFaults, TheNextRunRemovesWhatAKilledRunLeftAndNothingElse) {
    ScratchDir dir, logs;
    const Inputs in(dir);
    const std::string target = dir.file("out.exr");
    const KillOutcome o =
        kill_run(std::vector<std::string>{in.a, in.b, "-o", target} + fast_options(), target,
                 Moment::WhenTheTemporaryFileAppears, logs);
    if (o.killed) EXPECT_TRUE(fs::exists(o.temporary_path)) << o.temporary_path;
    // Not debris: a live process's file (this test's), another host's, another target's.
    const std::string live = temporary_of(target, int(getpid()));
    const std::string other_host = temporary_of(target, dead_pid(), "render-node-7");
    const std::string other_target = temporary_of(dir.file("other.exr"), dead_pid());
    const std::string dead = temporary_of(target, dead_pid());
    for (const std::string& f : {live, other_host, other_target, dead}) std::ofstream(f) << "x";

    std::vector<std::string> args =
        std::vector<std::string>{in.a, in.b, "-o", target} + fast_options();
    std::erase(args, "-q");  // the removal is a note
    const auto r = sspc::test::run_sspc(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_FALSE(fs::exists(dead));
    EXPECT_NE(r.err.find("removed " + dead + ", left by an interrupted run"), std::string::npos)
        << r.err;
    if (o.killed) EXPECT_FALSE(fs::exists(o.temporary_path)) << o.temporary_path;
    for (const std::string& f : {live, other_host, other_target}) EXPECT_TRUE(fs::exists(f)) << f;
}

}  // namespace
