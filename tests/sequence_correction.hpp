// SPDX-License-Identifier: GPL-3.0-or-later
// One frame of a test sequence corrected from the state of the frame before.
#pragma once

#include <gtest/gtest.h>

#include "sspc/sspc.hpp"

namespace sspc::testing {

/// Corrects `f` (anything with `inputs` and `dst()`) with `o`, from `warm` (nullptr: from
/// scratch), expecting success; returns the state it leaves for the next frame.
template <class Frame>
ModelState correct_frame(Frame& f, const Options& o, const ModelState* warm = nullptr,
                         Report* report = nullptr) {
    f.inputs.warm_start = warm;
    ModelState state;
    ExtraOutputs extra;
    extra.model_state = &state;
    const Status s = correct(f.dst(), f.inputs, o, report, {}, extra);
    EXPECT_TRUE(s) << s.message;
    return state;
}

}  // namespace sspc::testing
