// SPDX-License-Identifier: GPL-3.0-or-later
// RequestColour in a build without OpenColorIO: nothing to convert, and a request that needs
// colour management is refused.
#include "request_colour.hpp"

namespace sspc::file_route {

struct RequestColour::State {};

RequestColour::RequestColour() = default;
RequestColour::~RequestColour() = default;

bool RequestColour::available() { return false; }

std::string RequestColour::prepare(const FileRequest& r, std::string& config) {
    config.clear();
    if (r.colorspace.empty() && r.preview.empty()) return {};
    return "this sspc was built without OpenColorIO: no colorspace or preview";
}

std::string RequestColour::to_linear(exr::PassImage&) const { return {}; }
std::string RequestColour::from_linear(exr::PassImage&) const { return {}; }
std::string RequestColour::to_display(exr::PassImage&) const {
    return "this sspc was built without OpenColorIO";
}

}  // namespace sspc::file_route
