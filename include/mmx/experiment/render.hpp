#pragma once
// `mmexplore render`: what the two cameras see from one pose, as images a person can look at
// and as raw values for tools.
#include <string>

#include "mmx/experiment/config.hpp"
#include "mmx/scene/scene.hpp"

namespace mmx {

struct RenderOptions {
  double thermal_min = 10.0;  // degC at the bottom of the colour map
  double thermal_max = 40.0;  // degC at the top
  int upscale = 8;            // nearest-neighbour magnification of the PNGs
  bool noise = true;
};

/// Writes depth.png, thermal.png (colour-mapped, upscaled), depth.pfm, thermal.pfm and
/// depth.csv, thermal.csv (raw values, empty cell = no return) into out_dir (created).
/// Returns a one-line description of the frames (returns, ranges).
std::string renderViews(const ExperimentConfig& config, const Scene& scene, const Vec3& position,
                        double yaw_rad, const std::string& out_dir, const RenderOptions& options);

}  // namespace mmx
