// SPDX-License-Identifier: GPL-3.0-or-later
#include "color_management.hpp"

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "sspc/exr/channel_selection.hpp"

namespace sspc::file_route {

namespace OCIO = OCIO_NAMESPACE;

std::vector<std::string> ColorManagement::candidate_configs() {
    std::vector<std::string> files;
    if (const char* env = std::getenv("OCIO"); env && *env) files.push_back(env);
    files.push_back("/usr/share/blender/datafiles/colormanagement/config.ocio");
    // Upstream Blender builds: <install dir>/<version>/datafiles/colormanagement/config.ocio.
    if (const char* path = std::getenv("PATH")) {
        std::stringstream dirs(path);
        for (std::string dir; std::getline(dirs, dir, ':');) {
            std::error_code ec;
            const std::filesystem::path exe = std::filesystem::path(dir) / "blender";
            if (dir.empty() || !std::filesystem::exists(exe, ec)) continue;
            const std::filesystem::path real = std::filesystem::canonical(exe, ec);
            if (ec) continue;
            for (const auto& entry : std::filesystem::directory_iterator(real.parent_path(), ec)) {
                const auto config = entry.path() / "datafiles" / "colormanagement" / "config.ocio";
                if (entry.is_directory(ec) && std::filesystem::exists(config, ec))
                    files.push_back(config.string());
            }
            break;
        }
    }
    return files;
}

bool ColorManagement::load(std::string& error) {
    if (const char* env = std::getenv("OCIO"); env && *env && !std::filesystem::exists(env)) {
        error = std::string("$OCIO names '") + env + "', which does not exist";
        return false;
    }
    std::string tried;
    for (const std::string& file : candidate_configs()) {
        std::error_code ec;
        if (!std::filesystem::exists(file, ec)) {
            tried += (tried.empty() ? "" : ", ") + file;
            continue;
        }
        try {
            config_ = OCIO::Config::CreateFromFile(file.c_str());
            path_ = file;
            return true;
        } catch (const OCIO::Exception& e) {
            error = file + ": not a usable OpenColorIO config: " + e.what();
            return false;
        }
    }
    error = "no OpenColorIO config found (set $OCIO; tried: " + tried + ")";
    return false;
}

std::string ColorManagement::check_colorspace(const std::string& name) const {
    if (config_->getColorSpace(name.c_str())) return {};
    std::string have;
    for (int i = 0; i < config_->getNumColorSpaces(); ++i)
        have += (i ? ", " : "") + std::string(config_->getColorSpaceNameByIndex(i));
    return "--colorspace: no colour space '" + name + "' in " + path_ + " (have: " + have + ")";
}

std::string ColorManagement::resolve_display_view(std::string& display, std::string& view) const {
    if (display.empty()) display = config_->getDefaultDisplay();
    bool display_found = false;
    std::string displays;
    for (int i = 0; i < config_->getNumDisplays(); ++i) {
        const std::string d = config_->getDisplay(i);
        displays += (i ? ", " : "") + d;
        display_found |= d == display;
    }
    if (!display_found)
        return "--preview-display: no display '" + display + "' in " + path_ +
               " (have: " + displays + ")";
    if (view.empty()) view = config_->getDefaultView(display.c_str());
    std::string views;
    bool view_found = false;
    for (int i = 0; i < config_->getNumViews(display.c_str()); ++i) {
        const std::string v = config_->getView(display.c_str(), i);
        views += (i ? ", " : "") + v;
        view_found |= v == view;
    }
    if (!view_found)
        return "--preview-view: no view '" + view + "' for display '" + display +
               "' (have: " + views + ")";
    return {};
}

bool ColorManagement::apply(exr::PassImage& image, const OCIO::ConstProcessorRcPtr& processor,
                            std::string& error) const {
    const std::vector<int> rgb =
        exr::select_channels(image.channel_names, exr::ChannelRole::Colour);
    // A grey image (one channel read as R = G = B) has no colour to convert.
    if (rgb.size() != 3 || rgb[0] == rgb[1] || rgb[1] == rgb[2] || rgb[0] == rgb[2]) {
        error = "needs R, G, B channels";
        return false;
    }
    try {
        OCIO::PlanarImageDesc planes(image.plane(rgb[0]), image.plane(rgb[1]), image.plane(rgb[2]),
                                     nullptr, image.window.width, image.window.height);
        processor->getDefaultCPUProcessor()->apply(planes);
    } catch (const OCIO::Exception& e) {
        error = e.what();
        return false;
    }
    return true;
}

bool ColorManagement::convert(exr::PassImage& image, const std::string& from, const std::string& to,
                              std::string& error) const {
    try {
        return apply(image, config_->getProcessor(from.c_str(), to.c_str()), error);
    } catch (const OCIO::Exception& e) {
        error = "cannot convert '" + from + "' to '" + to + "': " + e.what();
        return false;
    }
}

bool ColorManagement::to_display(exr::PassImage& image, const std::string& display,
                                 const std::string& view, std::string& error) const {
    try {
        OCIO::DisplayViewTransformRcPtr transform = OCIO::DisplayViewTransform::Create();
        transform->setSrc(OCIO::ROLE_SCENE_LINEAR);
        transform->setDisplay(display.c_str());
        transform->setView(view.c_str());
        return apply(image, config_->getProcessor(transform), error);
    } catch (const OCIO::Exception& e) {
        error = "cannot apply view '" + view + "' of display '" + display + "': " + e.what();
        return false;
    }
}

}  // namespace sspc::file_route
