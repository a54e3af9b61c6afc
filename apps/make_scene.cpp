// Generates the bundled procedural scenes deterministically: the office (scenes/office.ply),
// the building (scenes/building.ply) or the two rooms, each with the labels of its people
// and heat sources beside it (<name>.sources.yaml).
#include <CLI/CLI.hpp>
#include <iostream>
#include <map>

#include "mmx/experiment/io.hpp"
#include "mmx/experiment/scene_files.hpp"
#include "mmx/scene/building.hpp"
#include "mmx/scene/cave.hpp"
#include "mmx/scene/office.hpp"

int main(int argc, char** argv) {
  CLI::App app{"make_scene: generate a procedural scene (office, building, two rooms, cave)"};
  std::string scene = "office";
  std::string out;
  double max_edge = 0.0;
  bool ascii = false;
  // Per scene: the default output and subdivision.
  struct Defaults {
    std::string out;
    double max_edge;
  };
  const std::map<std::string, Defaults> defaults = {
      {"office", {"scenes/office.ply", 0.05}},
      {"building", {"scenes/building.ply", 0.1}},
      {"two_rooms", {"scenes/two_rooms.ply", 0.1}},
      {"cave", {"scenes/cave.ply", mmx::CaveParams{}.cell}},
  };
  app.add_option("--scene", scene, "which scene")
      ->check(CLI::IsMember({"office", "building", "two_rooms", "cave"}));
  std::uint64_t seed = 1;
  app.add_option("--seed", seed, "cave: the seed of its layout (default 1)");
  app.add_option("-o,--out", out,
                 "output PLY (default scenes/<scene>.ply; the labels go beside it as "
                 ".sources.yaml)");
  app.add_option("--max-edge", max_edge,
                 "subdivision: longest edge (m); default 0.05 for the office, 0.1 otherwise; cave: "
                 "its meshing grid (default 0.2)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--ascii", ascii, "ASCII PLY instead of binary");
  CLI11_PARSE(app, argc, argv);
  const Defaults& d = defaults.at(scene);
  if (out.empty()) out = d.out;
  if (max_edge <= 0.0) max_edge = d.max_edge;
  try {
    mmx::CaveParams cave;
    cave.seed = seed;
    cave.cell = max_edge;
    const mmx::OfficeScene generated = scene == "office"     ? mmx::makeOffice(max_edge)
                                       : scene == "building" ? mmx::makeBuilding(max_edge)
                                       : scene == "cave"     ? mmx::makeCave(cave)
                                                             : mmx::makeTwoRooms(max_edge);
    mmx::writeMeshPly(out, generated.mesh, !ascii);
    std::string labels = out;
    const auto dot = labels.rfind(".ply");
    labels = (dot == std::string::npos ? labels : labels.substr(0, dot)) + ".sources.yaml";
    mmx::writeHeatSources(labels, generated.sources);
    std::cout << out << ": " << generated.mesh.numVertices() << " vertices, "
              << generated.mesh.numTriangles() << " triangles; " << labels << ": "
              << generated.sources.size() << " sources\n";
    if (scene == "cave") {
      const mmx::Vec3 start = mmx::caveStart(cave);
      std::cout << "suggested start (run.start_position): [" << start.x() << ", " << start.y()
                << ", " << start.z() << "]\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "make_scene: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
