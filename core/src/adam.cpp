// SPDX-License-Identifier: GPL-3.0-or-later
#include "adam.hpp"

#include <cmath>

namespace sspc {

void Adam::step(float* params, const float* grad, float learning_rate, int t) {
    const double lr_t = learning_rate * std::sqrt(1.0 - std::pow(double(kBeta2), t)) /
                        (1.0 - std::pow(double(kBeta1), t));
    const float lr = float(lr_t);
    for (std::size_t i = 0; i < m_.size(); ++i) {
        m_[i] = kBeta1 * m_[i] + (1.0f - kBeta1) * grad[i];
        v_[i] = kBeta2 * v_[i] + (1.0f - kBeta2) * grad[i] * grad[i];
        params[i] -= lr * m_[i] / (std::sqrt(v_[i]) + kEpsilon);
    }
}

}  // namespace sspc
