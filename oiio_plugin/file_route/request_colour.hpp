// SPDX-License-Identifier: GPL-3.0-or-later
// The file route's colour management, behind one interface: the inputs' colour space to
// scene-linear and back (colorspace) and the preview's view transform (preview). Built with
// OpenColorIO (request_colour.cpp) it does both; built without (request_colour_none.cpp) a
// request that needs it is refused. CMake picks the implementation.
#pragma once

#include <memory>
#include <string>

#include "file_request.hpp"
#include "sspc/exr/pass_image.hpp"

namespace sspc::file_route {

class RequestColour {
  public:
    RequestColour();
    ~RequestColour();

    /// Whether this build has OpenColorIO.
    static bool available();

    /// Loads the config when `request` names a colour space or a preview, and checks both
    /// (the display and view default to the config's). Returns "" or the problem; `config` is
    /// set to the file the config came from ("" when none was needed).
    std::string prepare(const FileRequest& request, std::string& config);

    /// Converts R G B of `image` from the request's colour space to scene-linear (to_linear) or
    /// back (from_linear) in place; nothing without a colour space. Returns "" or the problem.
    std::string to_linear(exr::PassImage& image) const;
    std::string from_linear(exr::PassImage& image) const;

    /// Applies the preview's view transform to R G B of `image` (scene-linear) in place.
    std::string to_display(exr::PassImage& image) const;

  private:
    struct State;
    std::unique_ptr<State> state_;
};

}  // namespace sspc::file_route
