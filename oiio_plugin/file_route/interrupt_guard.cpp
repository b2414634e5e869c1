// SPDX-License-Identifier: GPL-3.0-or-later
#include "interrupt_guard.hpp"

#include <unistd.h>

#include <csignal>
#include <cstring>

namespace sspc::file_route {

namespace {

constexpr int kSlots = 8;
constexpr size_t kPathMax = 4096;

volatile std::sig_atomic_t g_signal = 0;
char g_paths[kSlots][kPathMax];
volatile std::sig_atomic_t g_in_use[kSlots];

extern "C" void on_signal(int sig) {
    if (g_signal != 0) {  // the second signal: clean up and leave now
        for (int i = 0; i < kSlots; ++i)
            if (g_in_use[i]) unlink(g_paths[i]);
        _exit(128 + sig);
    }
    g_signal = sig;
}

}  // namespace

void install_interrupt_handlers() {
    struct sigaction action {};
    action.sa_handler = on_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART;
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &action, nullptr);
}

bool interrupt_requested() { return g_signal != 0; }

int interrupt_signal() { return int(g_signal); }

int guard_temporary_path(const std::string& path) {
    if (path.size() + 1 > kPathMax) return -1;
    for (int i = 0; i < kSlots; ++i)
        if (!g_in_use[i]) {
            std::memcpy(g_paths[i], path.c_str(), path.size() + 1);
            g_in_use[i] = 1;
            return i;
        }
    return -1;
}

void forget_temporary_path(int slot) {
    if (slot >= 0 && slot < kSlots) g_in_use[slot] = 0;
}

}  // namespace sspc::file_route
