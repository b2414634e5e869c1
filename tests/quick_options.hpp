// SPDX-License-Identifier: GPL-3.0-or-later
// Small training settings for the engine tests: each correction in well under a second.
#pragma once

#include "sspc/options.hpp"

namespace sspc::testing {

/// A 7x7 window, a 2x8 network, 2 epochs over 32² patches of stride 16, batches of 4.
inline Options quick_options() {
    Options o;
    o.epochs = 2;
    o.window = 7;
    o.patch_size = 32;
    o.patch_stride = 16;
    o.batch_size = 4;
    o.hidden_layers = 2;
    o.hidden_width = 8;
    return o;
}

/// quick_options() for a sequence of frames: 3 epochs for a frame from scratch, 2 for a
/// warm-started one, deterministic (a resumed run must give the same bits).
inline Options quick_sequence_options() {
    Options o = quick_options();
    o.epochs = 3;
    o.warm_start_epochs = 2;
    o.deterministic = true;
    return o;
}

}  // namespace sspc::testing
