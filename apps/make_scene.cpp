// Generates the bundled default scene deterministically: scenes/office.ply and the labels of
// its people and heat sources, scenes/office.sources.yaml.
#include <CLI/CLI.hpp>
#include <iostream>

#include "mmx/experiment/io.hpp"
#include "mmx/experiment/scene_files.hpp"
#include "mmx/scene/office.hpp"

int main(int argc, char** argv) {
  CLI::App app{"make_scene: generate the procedural office scene"};
  std::string out = "scenes/office.ply";
  double max_edge = 0.05;
  bool ascii = false;
  app.add_option("-o,--out", out, "output PLY (the labels go beside it as .sources.yaml)");
  app.add_option("--max-edge", max_edge, "subdivision: longest edge (m)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--ascii", ascii, "ASCII PLY instead of binary");
  CLI11_PARSE(app, argc, argv);
  try {
    const mmx::OfficeScene office = mmx::makeOffice(max_edge);
    mmx::writeMeshPly(out, office.mesh, !ascii);
    std::string labels = out;
    const auto dot = labels.rfind(".ply");
    labels = (dot == std::string::npos ? labels : labels.substr(0, dot)) + ".sources.yaml";
    mmx::writeHeatSources(labels, office.sources);
    std::cout << out << ": " << office.mesh.numVertices() << " vertices, "
              << office.mesh.numTriangles() << " triangles; " << labels << ": "
              << office.sources.size() << " sources\n";
  } catch (const std::exception& e) {
    std::cerr << "make_scene: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
