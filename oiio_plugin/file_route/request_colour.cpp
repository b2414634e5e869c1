// SPDX-License-Identifier: GPL-3.0-or-later
#include "request_colour.hpp"

#include "color_management.hpp"

namespace sspc::file_route {

struct RequestColour::State {
    ColorManagement config;
    std::string colorspace, display, view;
};

RequestColour::RequestColour() = default;
RequestColour::~RequestColour() = default;

bool RequestColour::available() { return true; }

std::string RequestColour::prepare(const FileRequest& r, std::string& config) {
    config.clear();
    if (r.colorspace.empty() && r.preview.empty()) return {};
    auto state = std::make_unique<State>();
    std::string error;
    if (!state->config.load(error)) return error;
    config = state->config.config_path();
    state->colorspace = r.colorspace;
    if (!r.colorspace.empty())
        if (std::string m = state->config.check_colorspace(r.colorspace); !m.empty()) return m;
    state->display = r.preview_display;
    state->view = r.preview_view;
    if (!r.preview.empty())
        if (std::string m = state->config.resolve_display_view(state->display, state->view);
            !m.empty())
            return m;
    state_ = std::move(state);
    return {};
}

std::string RequestColour::to_linear(exr::PassImage& image) const {
    std::string error;
    if (state_ && !state_->colorspace.empty())
        state_->config.convert(image, state_->colorspace, OCIO_NAMESPACE::ROLE_SCENE_LINEAR, error);
    return error;
}

std::string RequestColour::from_linear(exr::PassImage& image) const {
    std::string error;
    if (state_ && !state_->colorspace.empty())
        state_->config.convert(image, OCIO_NAMESPACE::ROLE_SCENE_LINEAR, state_->colorspace, error);
    return error;
}

std::string RequestColour::to_display(exr::PassImage& image) const {
    if (!state_) return "no OpenColorIO config loaded";
    std::string error;
    state_->config.to_display(image, state_->display, state_->view, error);
    return error;
}

}  // namespace sspc::file_route
