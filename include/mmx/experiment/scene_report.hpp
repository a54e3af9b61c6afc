#pragma once
// `mmexplore scene`: what a run would make of a scene, before any run. Loads the scene as a
// run does (same config, same transform, same heat sources), then measures it: size, bounds,
// where colour and temperature come from, the up axis and floor height from the dominant
// plane normals, whether the units are plausible, and the `scene.transform` that would make
// it z-up with the floor at 0. In that corrected frame it draws occupancy views (top.png,
// side.png) and suggests free start poses at flight altitude and free floor spots for people.
#include <array>
#include <string>
#include <vector>

#include "mmx/common/types.hpp"
#include "mmx/experiment/config.hpp"

namespace mmx {

struct SceneReportOptions {
  double clearance = 0.6;   // m: free radius around a suggested start pose
  double cell = 0.1;        // m: cell of the occupancy views and spot checks (grown for huge
                            //    scenes so that no axis has more than 600 cells)
  int max_start_poses = 5;  // suggestions of each kind
  int max_spots = 3;
};

/// A suggested pose or spot in the corrected frame (z up, floor at 0, metres).
struct SceneSpot {
  Vec3 position = Vec3::Zero();
  double yaw_deg = 0.0;
  double clearance = 0.0;  // m: distance to the nearest surface (start poses: at altitude)
};

/// One dominant plane orientation of the mesh.
struct PlaneAxis {
  Vec3 normal = Vec3::UnitZ();  // config world frame, unit, sign folded
  double area_share = 0.0;      // share of the mesh area within 15 deg of it (either facing)
};

/// How much of a labelled source the thermal camera can see from the flight band.
struct SourceVisibility {
  std::string name, kind;
  int cells = 0;                  // its surface cells (the report's 0.1 m grid)
  double visible_fraction = 0.0;  // of them, seen from some allowed pose
};

struct SceneReport {
  // As loaded with the config (the frame a run would use).
  std::string mesh;
  std::size_t triangles = 0, vertices = 0, file_triangles = 0;  // file: without inserted ones
  Vec3 bounds_min = Vec3::Zero(), bounds_max = Vec3::Zero();
  std::string colour_source;  // "vertex colours", "texture", "material", "none" or a mix
  bool use_colour = true;
  double temperature_min = 0, temperature_max = 0;            // whole scene, degC
  double file_temperature_min = 0, file_temperature_max = 0;  // the file's part
  std::vector<std::string> warnings, notes;
  // Orientation, measured in the config's world frame.
  std::array<PlaneAxis, 3> axes;
  Vec3 up = Vec3::UnitZ();         // detected up direction
  std::string up_name;             // "+z", "-y", ... or "tilted (a, b, c)"
  double tilt_deg = 0.0;           // angle between the detected up and the nearest coordinate axis
  double floor_height = 0.0;       // along `up`, config frame (m)
  double height = 0.0;             // floor to the top of the mesh, in the config's units (m)
  double unit_factor = 1.0;        // extra scale the units suggest (1: plausible)
  std::string units;               // what the height says about the units
  bool transform_ok = true;        // already z-up, floor at 0 (+-2 cm), plausible units
  SceneTransformConfig suggested;  // the transform to use (the config's when transform_ok)
  // In the corrected frame.
  Vec3 fixed_min = Vec3::Zero(), fixed_max = Vec3::Zero();
  double flight_altitude = 1.2;
  double clearance = 0.6;
  Vec3 configured_start = Vec3::Zero();     // run.start_position (taken in the corrected frame)
  double configured_start_clearance = 0.0;  // its distance to the nearest surface (m)
  std::vector<SceneSpot> start_poses, standing_spots, lying_spots;
  std::vector<SourceVisibility> sources;  // labelled sources (scene.heat_sources*)
  std::vector<std::string> images;        // written files
};

/// Loads and measures the scene of `config`, writes top.png, side.png and scene.json into
/// out_dir (created). Throws SceneError (the mesh), OutputError (the folder).
SceneReport analyseScene(const ExperimentConfig& config, const SceneReportOptions& options,
                         const std::string& out_dir);

/// The report as one screen of text.
std::string formatSceneReport(const SceneReport& report);

/// The report as JSON (scene.json).
std::string sceneReportJson(const SceneReport& report);

}  // namespace mmx
