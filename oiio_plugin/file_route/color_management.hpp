// SPDX-License-Identifier: GPL-3.0-or-later
// OpenColorIO for the command: finding the config, converting the inputs to scene-linear and
// back (--colorspace), and the view transform of the preview (--preview).
#pragma once

#include <OpenColorIO/OpenColorIO.h>

#include <string>
#include <vector>

#include "sspc/exr/pass_image.hpp"

namespace sspc::file_route {

/// One loaded OpenColorIO config.
class ColorManagement {
  public:
    /// The config files tried, in order: $OCIO, Blender's on Debian
    /// (/usr/share/blender/datafiles/colormanagement/config.ocio), and
    /// <dir of `blender` on $PATH>/<version>/datafiles/colormanagement/config.ocio.
    static std::vector<std::string> candidate_configs();

    /// Loads $OCIO when set (an error if that file is missing), else the first existing
    /// candidate. Returns false with `error` naming the file, or listing what was tried.
    bool load(std::string& error);

    /// The file the config came from.
    const std::string& config_path() const { return path_; }

    /// Checks that `name` is a colour space (or role) of the config. Returns "" or a message
    /// listing the colour spaces it has.
    std::string check_colorspace(const std::string& name) const;

    /// Resolves empty `display`/`view` to the config's defaults and checks both exist.
    /// Returns "" or a message listing the displays/views the config has.
    std::string resolve_display_view(std::string& display, std::string& view) const;

    /// Converts R G B (the channels exr::select_channels() picks for a colour; alpha and
    /// others untouched) of every pixel of `image` from colour space `from` to `to` in place.
    /// Returns false with `error` on an unknown space, an image without three colour channels
    /// or an OCIO failure.
    bool convert(exr::PassImage& image, const std::string& from, const std::string& to,
                 std::string& error) const;

    /// Applies the view transform `view` of `display` (from scene-linear) to R G B of `image`
    /// in place, as convert() does. Returns false with `error` on failure.
    bool to_display(exr::PassImage& image, const std::string& display, const std::string& view,
                    std::string& error) const;

  private:
    bool apply(exr::PassImage& image, const OCIO_NAMESPACE::ConstProcessorRcPtr& processor,
               std::string& error) const;

    OCIO_NAMESPACE::ConstConfigRcPtr config_;
    std::string path_;
};

}  // namespace sspc::file_route
