// libFuzzer target of the mesh path: bytes -> a mesh file (PLY if they start with "ply",
// else OBJ, whose material library is what follows the first '\0') -> loadScene (the
// project's PLY/OBJ checks, assimp, the temperature encoding, the Embree BVH) -> the run's
// resource checks with the default config. Only SceneError and ConfigError may come out.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "mmx/experiment/config.hpp"
#include "mmx/experiment/resources.hpp"
#include "mmx/scene/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mmx;
  const std::string input(reinterpret_cast<const char*>(data), size);
  ExperimentConfig config;
  if (input.rfind("ply", 0) == 0) {
    config.scene.mesh = fuzz::writeScratch("mesh.ply", input);
  } else {
    const std::size_t cut = input.find('\0');
    config.scene.mesh = fuzz::writeScratch("mesh.obj", input.substr(0, cut));
    fuzz::writeScratch("m.mtl", cut == std::string::npos ? std::string() : input.substr(cut + 1));
  }
  try {
    std::vector<std::string> warnings;
    const Scene scene = loadScene(config.scene, ".", &warnings);
    checkRunResources(config, scene);
  } catch (const SceneError&) {
  } catch (const ConfigError&) {
  }
  return 0;
}
