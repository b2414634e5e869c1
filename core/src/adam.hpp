// SPDX-License-Identifier: GPL-3.0-or-later
// Adam in the form Keras uses, which the paper's script ran.
#pragma once

#include <cstddef>
#include <vector>

namespace sspc {

/// Adam state for one parameter tensor: lr_t = lr sqrt(1 - beta2^t) / (1 - beta1^t),
/// m = b1 m + (1 - b1) g, v = b2 v + (1 - b2) g^2, p -= lr_t m / (sqrt(v) + eps).
class Adam {
  public:
    static constexpr float kBeta1 = 0.9f, kBeta2 = 0.999f, kEpsilon = 1e-7f;

    explicit Adam(std::size_t size) : m_(size, 0.0f), v_(size, 0.0f) {}

    /// Applies one step with step count `t` (1-based) to `params` from `grad`.
    void step(float* params, const float* grad, float learning_rate, int t);

    /// The first and second moments (a warm start carries them to the next frame).
    const std::vector<float>& first_moment() const { return m_; }
    const std::vector<float>& second_moment() const { return v_; }
    /// Replaces both moments from `m` and `v` (size() values each).
    void set_moments(const float* m, const float* v) {
        m_.assign(m, m + m_.size());
        v_.assign(v, v + v_.size());
    }

  private:
    std::vector<float> m_, v_;
};

}  // namespace sspc
