// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/exr/pass_correction.hpp"

#include <cstring>
#include <vector>

#include "sspc/exr/channel_selection.hpp"

namespace sspc::exr {

namespace {

// One input, named as sspc::correct() names it ("albedo_b").
struct NamedPass {
    std::string name;
    const PassImage* image;
    Half half;
    BufferKind kind;
};

// The passes of both halves, kind by kind (A before B): the order errors are checked in.
std::vector<NamedPass> named_passes(const PassImages& a, const PassImages& b) {
    std::vector<NamedPass> passes;
    for (BufferKind k : kAllBufferKinds)
        for (Half h : kBothHalves)
            passes.push_back({buffer_name(h, k), (h == Half::A ? a : b)[k], h, k});
    return passes;
}

// Presence, pairing and data windows; "" or the problem.
std::string check_passes(const std::vector<NamedPass>& passes) {
    for (const NamedPass& n : passes)
        if (buffer_kind_required(n.kind) && !n.image) return n.name + " is missing";
    for (size_t i = 0; i + 1 < passes.size(); i += 2) {
        const NamedPass &first = passes[i], &second = passes[i + 1];
        if (bool(first.image) != bool(second.image)) {
            const NamedPass& given = first.image ? first : second;
            const NamedPass& missing = first.image ? second : first;
            return given.name + " is given but " + missing.name +
                   " is not: give both halves or neither";
        }
    }
    const DataWindow& ref = passes[0].image->window;
    for (const NamedPass& n : passes)
        if (n.image && n.image->window != ref)
            return n.name + " is " + n.image->window.text() + " but noisy_a is " + ref.text();
    return {};
}

}  // namespace

bool correct_passes(const PassImages& a, const PassImages& b, const sspc::Options& options,
                    sspc::Report* report, const sspc::ProgressFn& progress, PassImage& out,
                    std::string& error, const AnimationLink& link) {
    const std::vector<NamedPass> passes = named_passes(a, b);
    if (error = check_passes(passes); !error.empty()) return false;
    std::vector<FloatPlanes> planes(passes.size());
    sspc::Inputs in;
    for (size_t i = 0; i < passes.size(); ++i) {
        const NamedPass& n = passes[i];
        if (!n.image) continue;
        const ChannelRole role = channel_role(n.kind);
        const std::vector<int> channels = select_channels(n.image->channel_names, role);
        if (channels.empty()) {
            error = n.name + " has channels (" + channel_list(n.image->channel_names) +
                    ") but needs " + std::string(needed_channels(role));
            return false;
        }
        planes[i] = n.image->select(channels);
        in.view(n.half, n.kind) = planes[i].view();
    }
    const PassImage& noisy_a = *a[BufferKind::Noisy];
    const std::vector<std::string>& names = noisy_a.channel_names;
    const int alpha = select_alpha_channel(names, select_channels(names, ChannelRole::Colour)[0]);
    std::vector<std::string> out_names = {"R", "G", "B"};
    if (alpha >= 0) out_names.push_back("A");
    PassImage corrected = PassImage::zeros(noisy_a.window, std::move(out_names));
    // R, G, B are the first three planes.
    const MutableImageView rgb = MutableImageView::planar(corrected.plane(0), noisy_a.window.width,
                                                          noisy_a.window.height, 3);
    in.warm_start = link.warm_start;
    FloatPlanes motion;
    if (link.motion) {
        std::vector<int> xy = select_channels(link.motion->channel_names, ChannelRole::Vector);
        if (xy.empty()) {
            error = "motion has channels (" + channel_list(link.motion->channel_names) +
                    ") but needs X, Y";
            return false;
        }
        xy.resize(2);
        motion = link.motion->select(xy);
        in.motion = motion.view();
    }
    sspc::ExtraOutputs extra;
    extra.model_state = link.model_state;
    const sspc::Status status = sspc::correct(rgb, in, options, report, progress, extra);
    if (!status) {
        error = status.code == sspc::Status::Code::Cancelled ? "cancelled" : status.message;
        return false;
    }
    if (alpha >= 0)
        std::memcpy(corrected.plane(3), noisy_a.plane(alpha),
                    noisy_a.window.pixels() * sizeof(float));
    out = std::move(corrected);
    return true;
}

}  // namespace sspc::exr
