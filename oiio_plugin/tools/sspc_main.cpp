// sspc SEED_A.exr SEED_B.exr -o OUT.exr [options]: post-corrects a denoised Blender render.
#include <cstdio>
#include <string>

#include "command_line.hpp"
#include "interrupt_guard.hpp"
#include "sspc/sspc.hpp"
#include "sspc_command.hpp"

int main(int argc, char** argv) {
    sspc::cli::CommandLine cl;
    std::string error;
    if (!sspc::cli::parse_command_line(argc, argv, cl, error)) {
        std::fprintf(stderr, "sspc: error: %s\n", error.c_str());
        return sspc::cli::kExitUsage;
    }
    if (cl.help) {
        std::fputs(sspc::cli::usage_text().c_str(), stdout);
        return sspc::cli::kExitOk;
    }
    if (cl.version) {
        std::printf("sspc %s\n", sspc::version());
        return sspc::cli::kExitOk;
    }
    sspc::cli::install_interrupt_handlers();
    return sspc::cli::run_sspc(cl);
}
