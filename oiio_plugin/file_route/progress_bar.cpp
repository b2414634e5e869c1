// SPDX-License-Identifier: GPL-3.0-or-later
#include "progress_bar.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include "interrupt_guard.hpp"

namespace sspc::file_route {

namespace {

std::string duration_text(double seconds) {
    const long s = long(seconds + 0.5);
    char buf[32];
    if (s >= 3600)
        std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
    else
        std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
    return buf;
}

}  // namespace

ProgressBar::ProgressBar(bool enabled, std::string label)
    : enabled_(enabled),
      terminal_(isatty(STDERR_FILENO) != 0),
      label_(std::move(label)),
      start_(std::chrono::steady_clock::now()) {}

ProgressBar::~ProgressBar() { finish(); }

bool ProgressBar::update(float fraction, std::string_view stage) {
    if (interrupt_requested()) return false;
    if (!enabled_) return true;
    const auto now = std::chrono::steady_clock::now();
    fraction = std::clamp(fraction, 0.0f, 1.0f);
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    std::string eta = "ETA --:--";
    if (fraction > 0.01f) eta = "ETA " + duration_text(elapsed * (1.0 - fraction) / fraction);
    if (!terminal_) {
        const int tenth = int(fraction * 10.0f);
        if (tenth <= last_tenth_) return true;
        last_tenth_ = tenth;
        std::fprintf(stderr, "sspc: %s: %3d%% %.*s, %s elapsed, %s\n", label_.c_str(),
                     int(fraction * 100.0f + 0.5f), int(stage.size()), stage.data(),
                     duration_text(elapsed).c_str(), eta.c_str());
        std::fflush(stderr);
        return true;
    }
    if (drawn_ && fraction < 1.0f && now - last_draw_ < std::chrono::milliseconds(100)) return true;
    last_draw_ = now;
    constexpr int kWidth = 30;
    const int filled = int(fraction * kWidth);
    std::string bar(size_t(filled), '=');
    if (filled < kWidth) bar += '>';
    bar.resize(kWidth, ' ');
    std::fprintf(stderr, "\r%s [%s] %3d%%  %-14.*s %s\x1b[K", label_.c_str(), bar.c_str(),
                 int(fraction * 100.0f + 0.5f), int(stage.size()), stage.data(), eta.c_str());
    std::fflush(stderr);
    drawn_ = true;
    return true;
}

void ProgressBar::finish() {
    if (!drawn_) return;
    std::fprintf(stderr, "\r\x1b[K");
    std::fflush(stderr);
    drawn_ = false;
}

}  // namespace sspc::file_route
