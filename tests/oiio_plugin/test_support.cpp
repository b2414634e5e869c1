// SPDX-License-Identifier: GPL-3.0-or-later
#include "test_support.hpp"

#include "command_line.hpp"

#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

extern char** environ;

namespace sspc::test {

namespace fs = std::filesystem;

namespace {

std::string read_all(const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

int spawn(const std::vector<std::string>& args, const std::string& out, const std::string& err) {
    std::vector<std::string> argv_text = {sspc_binary()};
    argv_text.insert(argv_text.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : argv_text) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    return rc == 0 ? int(pid) : -1;
}

}  // namespace

std::string example_file(const std::string& name) {
    return std::string(SSPC_EXAMPLE_DATA) + "/" + name;
}

std::string sspc_binary() { return SSPC_CLI_PATH; }

int wait_for(int pid) {
    int status = 0;
    if (pid < 0 || waitpid(pid_t(pid), &status, 0) < 0) return -1;
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
    return -1;
}

CommandResult run_sspc(const std::vector<std::string>& args) {
    ScratchDir capture;
    CommandResult r;
    const std::string out = capture.file("stdout"), err = capture.file("stderr");
    r.exit_code = wait_for(spawn(args, out, err));
    r.out = read_all(out);
    r.err = read_all(err);
    return r;
}

sspc::file_route::RunResult run_sspc_in_process(const std::vector<std::string>& args,
                                                sspc::file_route::RunHooks hooks) {
    std::vector<const char*> argv = {"sspc"};
    for (const std::string& a : args) argv.push_back(a.c_str());
    sspc::file_route::CommandLine cl;
    sspc::file_route::RunResult r;
    if (!sspc::file_route::parse_command_line(int(argv.size()), argv.data(), cl, r.error)) {
        r.exit_code = sspc::file_route::kExitUsage;
        return r;
    }
    if (!hooks.message) hooks.message = [](const std::string&) {};
    return sspc::file_route::run_sspc(cl.request, hooks);
}

int start_sspc(const std::vector<std::string>& args, const std::string& dir) {
    return spawn(args, dir + "/stdout", dir + "/stderr");
}

ScratchDir::ScratchDir() {
    static std::atomic<int> counter{0};
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string name =
        info ? std::string(info->test_suite_name()) + "." + info->name() : std::string("suite");
    path_ = (fs::path(::testing::TempDir()) / ("sspc_oiio_" + std::to_string(getpid()) + "_" +
                                               std::to_string(counter++) + "_" + name))
                .string();
    fs::create_directories(path_);
}

ScratchDir::~ScratchDir() {
    std::error_code ec;
    fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(path_, ec);
}

std::vector<std::string> ScratchDir::entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(path_)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
}

std::vector<float> channel_values(const std::string& file, const std::string& channel) {
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(file);
    if (!in) return {};
    const OIIO::ImageSpec& spec = in->spec();
    const int c = spec.channelindex(channel);
    if (c < 0) return {};
    std::vector<float> values(size_t(spec.width) * size_t(spec.height));
    if (!in->read_image(0, 0, c, c + 1, OIIO::TypeFloat, values.data())) return {};
    return values;
}

std::vector<std::uint32_t> channel_bits(const std::string& file, const std::string& channel) {
    const std::vector<float> values = channel_values(file, channel);
    std::vector<std::uint32_t> bits(values.size());
    if (!values.empty()) std::memcpy(bits.data(), values.data(), values.size() * sizeof(float));
    return bits;
}

OIIO::ImageSpec file_spec(const std::string& file) {
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(file);
    return in ? in->spec() : OIIO::ImageSpec();
}

std::vector<std::string> fast_options() {
    return {"--epochs",
            "1",
            "--window",
            "5",
            "--hidden-layers",
            "2",
            "--patch-size",
            "64",
            "--batch-size",
            "4",
            "--threads",
            "2",
            "-q"};
}

std::vector<std::string> operator+(std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

}  // namespace sspc::test
