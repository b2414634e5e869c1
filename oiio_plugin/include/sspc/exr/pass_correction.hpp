// SPDX-License-Identifier: GPL-3.0-or-later
// The correction of one frame whose passes are PassImages: channels chosen by name, checked,
// handed to sspc::correct. The file route and the ImageBufAlgo-style operator both run it.
#pragma once

#include <array>
#include <string>

#include "sspc/buffer_kind.hpp"
#include "sspc/exr/pass_image.hpp"
#include "sspc/sspc.hpp"

namespace sspc::exr {

/// The passes of one half (one seed) by kind; absent optional kinds are nullptr. Noisy and
/// denoised are required. Channels are chosen by name (channel_role(), channel_selection.hpp):
/// R G B for the colours and albedo (alpha A of the noisy image is carried over), X Y Z (or
/// R G B) for the normal, one channel for visibility (e.g. AO's R) and depth (Z).
struct PassImages {
    std::array<const PassImage*, kBufferKinds> by_kind{};

    const PassImage*& operator[](BufferKind kind) { return by_kind[size_t(kind)]; }
    const PassImage* operator[](BufferKind kind) const { return by_kind[size_t(kind)]; }
};

/// What links a frame of an animation to the frame before it; all optional.
struct AnimationLink {
    const sspc::ModelState* warm_start = nullptr;  ///< sspc::Inputs::warm_start
    /// sspc::Inputs::motion: Blender's Vector pass (channels X, Y, ... or the first two).
    const PassImage* motion = nullptr;
    sspc::ModelState* model_state = nullptr;  ///< sspc::ExtraOutputs::model_state
};

/// Corrects the frame whose halves are `a` and `b` (see sspc::correct) into `out`: channels
/// R, G, B, plus A copied from a.noisy when it has alpha (a channel "A" beside its colour
/// channels), with a.noisy's data window. Every input must have that window. Returns false
/// with `error` naming the buffer as sspc::correct names it ("albedo_b is 64x64+0+0 but
/// noisy_a is 128x128+0+0", "normal_a has channels (X) but needs X, Y, Z (or R, G, B)"), or
/// "cancelled" when `progress` returned false; `out` is then unchanged.
bool correct_passes(const PassImages& a, const PassImages& b, const sspc::Options& options,
                    sspc::Report* report, const sspc::ProgressFn& progress, PassImage& out,
                    std::string& error, const AnimationLink& link = {});

}  // namespace sspc::exr
