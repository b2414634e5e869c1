// SPDX-License-Identifier: GPL-3.0-or-later
// sspc SEED_A.exr SEED_B.exr -o OUT.exr [options]: post-corrects a denoised Blender render.
#include <cstdio>
#include <string>

#include "command_line.hpp"
#include "interrupt_guard.hpp"
#include "sspc/sspc.hpp"
#include "sspc_command.hpp"

int main(int argc, char** argv) {
    sspc::file_route::CommandLine cl;
    std::string error;
    if (!sspc::file_route::parse_command_line(argc, argv, cl, error)) {
        std::fprintf(stderr, "sspc: error: %s\n", error.c_str());
        return sspc::file_route::kExitUsage;
    }
    if (cl.help) {
        std::fputs(sspc::file_route::usage_text().c_str(), stdout);
        return sspc::file_route::kExitOk;
    }
    if (cl.version) {
        std::printf("sspc %s\n", sspc::version());
        return sspc::file_route::kExitOk;
    }
    sspc::file_route::install_interrupt_handlers();
    return sspc::file_route::run_sspc(cl.request);
}
