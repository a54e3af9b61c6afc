#include "mmx/experiment/render.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "mmx/experiment/io.hpp"
#include "mmx/sensors/simulator.hpp"

namespace mmx {

namespace {

constexpr std::array<std::uint8_t, 3> kNoReturn = {100, 100, 100};

std::vector<std::uint8_t> colourImage(const CameraFrame& f, double lo, double hi, bool inferno,
                                      int upscale) {
  const int w = f.model.width * upscale, h = f.model.height * upscale;
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(3 * w * h));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float v =
          f.values[static_cast<std::size_t>((y / upscale) * f.model.width + x / upscale)];
      const double t = (v - lo) / (hi - lo);
      const auto c = std::isnan(v) ? kNoReturn : (inferno ? colourInferno(t) : colourViridis(t));
      std::copy(c.begin(), c.end(), rgb.begin() + 3 * (static_cast<std::ptrdiff_t>(y) * w + x));
    }
  }
  return rgb;
}

void writeCsv(const std::string& path, const CameraFrame& f) {
  AtomicFile file(path);
  auto& out = file.stream();
  out.precision(7);
  for (int v = 0; v < f.model.height; ++v) {
    for (int u = 0; u < f.model.width; ++u) {
      const float x = f.values[static_cast<std::size_t>(v * f.model.width + u)];
      if (u) out << ',';
      if (!std::isnan(x)) out << x;
    }
    out << '\n';
  }
  file.commit();
}

std::string describe(const char* name, const CameraFrame& f, const char* unit) {
  int returns = 0;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (float v : f.values) {
    if (std::isnan(v)) continue;
    ++returns;
    lo = std::min<double>(lo, v);
    hi = std::max<double>(hi, v);
  }
  std::ostringstream s;
  s << name << ": " << returns << "/" << f.values.size() << " returns";
  if (returns) s << ", " << lo << " to " << hi << " " << unit;
  return s.str();
}

}  // namespace

std::string renderViews(const ExperimentConfig& config, const Scene& scene, const Vec3& position,
                        double yaw_rad, const std::string& out_dir, const RenderOptions& options) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw OutputError(out_dir + ": cannot create the folder (" + ec.message() + ")");
  const Isometry3 T_world_body = poseFromXyzYaw(position, yaw_rad);
  const auto seed = static_cast<std::uint64_t>(config.run.seed);
  const bool noise = options.noise && config.sensors.noise;
  const CameraSimulator tof(config.sensors.tof, SensorKind::kDepth);
  const CameraSimulator thermal(config.sensors.thermal, SensorKind::kThermal);
  const CameraFrame depth = tof.render(scene, T_world_body, 0, 0.0, seed, noise);
  const CameraFrame heat = thermal.render(scene, T_world_body, 0, 0.0, seed, noise);

  const std::string dir = out_dir + "/";
  const int s = std::max(1, options.upscale);
  writePng(dir + "depth.png", depth.model.width * s, depth.model.height * s,
           colourImage(depth, depth.min_range, depth.max_range, false, s));
  writePng(dir + "thermal.png", heat.model.width * s, heat.model.height * s,
           colourImage(heat, options.thermal_min, options.thermal_max, true, s));
  writePfm(dir + "depth.pfm", depth.model.width, depth.model.height, depth.values);
  writePfm(dir + "thermal.pfm", heat.model.width, heat.model.height, heat.values);
  writeCsv(dir + "depth.csv", depth);
  writeCsv(dir + "thermal.csv", heat);
  return describe("depth", depth, "m") + "; " + describe("thermal", heat, "degC");
}

}  // namespace mmx
