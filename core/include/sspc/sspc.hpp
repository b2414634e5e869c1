// SPDX-License-Identifier: GPL-3.0-or-later
// sspc: self-supervised post-correction of denoised Monte Carlo renders
// (Back, Hua, Hachisuka, Moon, SIGGRAPH 2022). The one header an application needs.
//
//   sspc::Inputs in;
//   in.view(sspc::Half::A, sspc::BufferKind::Noisy) = sspc::ImageView::interleaved(ya, w, h, 3);
//   ... (name every image)
//   sspc::Options opt = *sspc::preset("paper");
//   sspc::Report report;
//   sspc::Status s = sspc::correct(out_view, in, opt, &report, progress);
//   if (!s) std::cerr << s.message << "\n";
#pragma once

#include <array>
#include <functional>
#include <string>
#include <string_view>

#include "sspc/buffer_kind.hpp"
#include "sspc/image_view.hpp"
#include "sspc/metrics.hpp"
#include "sspc/model_state.hpp"
#include "sspc/options.hpp"
#include "sspc/report.hpp"

namespace sspc {

/// The library version, "MAJOR.MINOR.PATCH".
const char* version();

/// The images of one frame rendered as two independent halves A and B (two seeds, each half
/// the sample budget), one view per half and buffer kind. Colour buffers need >= 3 channels
/// (only RGB is read; alpha ignored); buffer_kind_channels() gives what each kind needs.
/// Noisy (y) and denoised (z = D(y)) are required; the feature kinds are optional but must
/// be given for both halves or neither: a missing kind is removed from the model (its weight
/// term, slope and network inputs), as is one its Options::use_* switch leaves out.
struct Inputs {
    std::array<std::array<ImageView, kBufferKinds>, 2> views;  ///< [half][kind]
    /// Optional: the network the previous frame of an animation trained (its
    /// ExtraOutputs::model_state). This frame then trains that network further, for
    /// Options::warm_start_epochs epochs in sample, instead of a new one: its model (setting,
    /// window, network size, features) is the state's, which must match the options' (for
    /// `auto`, whose search it replaces, the setting only) and the buffers given.
    const ModelState* warm_start = nullptr;
    /// Optional: the frame's motion pass, >= 2 channels (Blender's Vector pass: X and Y, in
    /// pixels, from each pixel to where it was in the previous frame, Y upwards). With depth
    /// and a warm_start that holds the previous frame's output, Options::temporal_history
    /// blends towards that output, moved along these vectors.
    ImageView motion;

    ImageView& view(Half half, BufferKind kind) { return views[size_t(half)][size_t(kind)]; }
    const ImageView& view(Half half, BufferKind kind) const {
        return views[size_t(half)][size_t(kind)];
    }
};

/// Outcome of a call. Converts to true on success; `message` names the argument at fault.
struct Status {
    enum class Code { Ok, InvalidArgument, Cancelled, Internal };
    Code code = Code::Ok;
    std::string message;

    explicit operator bool() const { return code == Code::Ok; }
    static Status ok() { return {}; }
    static Status invalid(std::string m) { return {Code::InvalidArgument, std::move(m)}; }
    static Status cancelled() { return {Code::Cancelled, "cancelled"}; }
};

/// Called on the calling thread after every unit of work (an Adam step, an evaluation, an
/// inference) and at checkpoints inside one (a few patch images, a network layer, a band of
/// rows), with the overall fraction done in [0, 1] (never decreasing; repeated at checkpoints)
/// and the stage name ("warm-up", "epoch 3/20", "inference"). Return false to cancel:
/// correct() then returns Code::Cancelled within one checkpoint's work, without calling it
/// again and without writing `dst`.
using ProgressFn = std::function<bool(float fraction, std::string_view stage)>;

/// Optional outputs of correct() besides the corrected image.
struct ExtraOutputs {
    /// The corrected halves g_A and g_B as output per half (after the safety net when it is
    /// on; before averaging and clamping): e.g. to check the report's error estimates, which
    /// are estimates of these halves' relMSE. RGB, >= 3 channels, the inputs' size; absent
    /// views are not written.
    MutableImageView corrected_a, corrected_b;
    /// Receives the trained network (the one that corrected the frame; held out, the first
    /// network at its best epoch) and Adam's state: the next frame's Inputs::warm_start.
    ModelState* model_state = nullptr;
};

/// Corrects one frame: trains the parameter network on this frame alone (self-supervised,
/// each half's combination against the other half's noisy image) and writes
/// max(0.5 * (g(y_A, z_A) + g(y_B, z_B)), 0) into `dst` (RGB, >= 3 channels, the inputs' size;
/// extra channels untouched). `report` (optional) receives timings, losses and settings.
/// Returns InvalidArgument (nothing written) for missing or mismatched images or bad options,
/// Cancelled (nothing written) when `progress` returned false.
/// `extra` (optional) receives the corrected halves.
Status correct(const MutableImageView& dst, const Inputs& inputs, const Options& options = {},
               Report* report = nullptr, const ProgressFn& progress = {},
               const ExtraOutputs& extra = {});

}  // namespace sspc
