// SPDX-License-Identifier: GPL-3.0-or-later
// Sets the OpenMP thread count for a scope and restores the caller's on every exit path.
#pragma once

#include <omp.h>

namespace sspc {

class ThreadCountScope {
  public:
    /// threads <= 0 keeps the current count.
    explicit ThreadCountScope(int threads) : saved_(omp_get_max_threads()) {
        if (threads > 0) omp_set_num_threads(threads);
    }
    ~ThreadCountScope() { omp_set_num_threads(saved_); }
    ThreadCountScope(const ThreadCountScope&) = delete;
    ThreadCountScope& operator=(const ThreadCountScope&) = delete;

  private:
    int saved_;
};

}  // namespace sspc
