// SPDX-License-Identifier: GPL-3.0-or-later
// Loads a scene of the data folder (../shared/data layout) for the benchmarks.
#pragma once

#include <string>
#include <vector>

#include "half_frame.hpp"
#include "sspc/sspc.hpp"

namespace sspc::bench {

/// The data folder: $SSPC_DATA, else ../shared/data beside the source tree.
std::string scene_data_dir();

/// Both halves of one scene and budget, with the bilateral (Composite.Combined of the seed
/// files) or NFOR (the _nfor files) denoiser, and the reference.
struct SceneFrame {
    int width = 0, height = 0;
    std::vector<float> noisy_a, noisy_b, denoised_a, denoised_b, albedo_a, albedo_b, normal_a,
        normal_b, visibility_a, visibility_b, reference;

    Inputs inputs() const;
    Features features() const { return {true, true, true, false}; }
    ImageView reference_view() const;
    double denoised_relmse() const;  ///< of (zA + zB) / 2
    double noisy_relmse() const;     ///< of (yA + yB) / 2
};

/// Reads `dir`/`scene`/`scene`_`spp`spp_{A,B}[_nfor].exr and the reference. Returns false
/// with `error` naming the file and pass when something is missing.
bool load_scene(const std::string& dir, const std::string& scene, const std::string& spp,
                SceneFrame& frame, std::string& error, bool nfor = false);

}  // namespace sspc::bench
