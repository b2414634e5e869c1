// SPDX-License-Identifier: GPL-3.0-or-later
// Wall-clock seconds per named stage, accumulated into a report.
#pragma once

#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace sspc {

using Clock = std::chrono::steady_clock;

/// Adds the time since construction (or the last lap) to a named stage.
class StageTimer {
  public:
    explicit StageTimer(std::vector<std::pair<std::string, double>>& timings) : t_(timings) {}
    void lap(const std::string& stage) {
        const auto now = Clock::now();
        const double s = std::chrono::duration<double>(now - last_).count();
        last_ = now;
        for (auto& [name, seconds] : t_)
            if (name == stage) {
                seconds += s;
                return;
            }
        t_.emplace_back(stage, s);
    }

  private:
    std::vector<std::pair<std::string, double>>& t_;
    Clock::time_point last_ = Clock::now();
};

}  // namespace sspc
