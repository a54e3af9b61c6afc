// The procedural cave (make_scene --scene cave): deterministic whatever the threads and on
// every x86-64 machine (the default cave's PLY bytes are pinned by a hash; the file itself is
// written by the build, target cave_scene, not committed), a closed rock surface whose faces
// look into the free space (also where a chamber reaches the grid's edge), people on the
// floor with their whole body in the free space, the configured start clear.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

#include "common/read_bytes.hpp"
#include "common/temp_dir.hpp"
#include "mmx/experiment/io.hpp"
#include "mmx/experiment/scene_files.hpp"
#include "mmx/scene/cave.hpp"
#include "mmx/scene/scene.hpp"

namespace mmx {
namespace {

namespace fs = std::filesystem;

// A small cave for the checks that look at every triangle: 3 x 3 junctions, 10 m apart.
CaveParams smallCave() {
  CaveParams p;
  p.junctions_x = p.junctions_y = 3;
  p.spacing = 10.0;
  p.jitter = 2.0;
  p.extra_loops = 1;
  p.cell = 0.25;
  return p;
}

std::uint64_t fnv1a(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return h;
}

using test::readBytes;

TEST(Cave, SameMeshWhateverTheThreads) {
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const OfficeScene a = makeCave(smallCave());
  omp_set_num_threads(2);
  const OfficeScene b = makeCave(smallCave());
  omp_set_num_threads(threads);
  EXPECT_EQ(a.mesh.vertices, b.mesh.vertices);
  EXPECT_EQ(a.mesh.temperature, b.mesh.temperature);
  EXPECT_EQ(a.mesh.indices, b.mesh.indices);
  EXPECT_EQ(a.mesh.source, b.mesh.source);
  // Another seed, another cave.
  CaveParams other = smallCave();
  other.seed = 2;
  EXPECT_NE(makeCave(other).mesh.vertices, a.mesh.vertices);
}

// The rock (source -1) of a cave: every edge shared by exactly two of its triangles, once in
// each direction (a closed, consistently oriented surface: no hole a ray could leave by); and
// from the start every ray hits it from the front (normals into the free space).
void expectClosedAndFacingTheFreeSpace(const CaveParams& params) {
  SCOPED_TRACE("seed " + std::to_string(params.seed));
  const OfficeScene cave = makeCave(params);
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  std::size_t rock = 0;
  for (std::size_t t = 0; t < cave.mesh.numTriangles(); ++t) {
    if (cave.mesh.source[t] != -1) continue;
    ++rock;
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = cave.mesh.indices[3 * t + e],
                          b = cave.mesh.indices[3 * t + (e + 1) % 3];
      ++directed[{a, b}];
    }
  }
  ASSERT_GT(rock, 10000u);
  int open = 0, twice = 0;
  for (const auto& [edge, n] : directed) {
    if (n != 1) ++twice;
    const auto back = directed.find({edge.second, edge.first});
    if (back == directed.end() || back->second != 1) ++open;
  }
  EXPECT_EQ(open, 0) << "edges without a partner the other way round";
  EXPECT_EQ(twice, 0) << "edges used twice in one direction";

  const Scene s(cave.mesh);
  const Vec3 start = caveStart(params);
  EXPECT_GT(s.distanceToSurface(start, 5.0), 1.0) << "the start is not clear";
  int rays = 0, front = 0;
  for (int i = 0; i < 36; ++i)
    for (int j = -4; j <= 4; ++j) {
      const double az = i * kPi / 18.0, el = j * kPi / 10.0;
      const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const RayHit hit = s.intersect(start, d, 0.0, 200.0);
      ASSERT_TRUE(hit.hit) << "a ray leaves the cave";
      const std::uint32_t* v = &cave.mesh.indices[3 * static_cast<std::size_t>(hit.triangle)];
      const Vec3 p0 = cave.mesh.vertices[v[0]].cast<double>(),
                 p1 = cave.mesh.vertices[v[1]].cast<double>(),
                 p2 = cave.mesh.vertices[v[2]].cast<double>();
      ++rays;
      front += (p1 - p0).cross(p2 - p0).dot(d) < 0.0;
    }
  EXPECT_EQ(front, rays);
  // The rock's temperature is the documented 10-14 degC.
  for (std::size_t t = 0; t < cave.mesh.numTriangles(); ++t)
    if (cave.mesh.source[t] == -1) {
      const float temp = cave.mesh.temperature[cave.mesh.indices[3 * t]];
      ASSERT_GE(temp, 10.0f);
      ASSERT_LE(temp, 14.0f);
    }
}

TEST(Cave, RockIsClosedAndFacesTheFreeSpace) {
  for (std::uint64_t seed : {1, 2, 3}) {
    CaveParams p = smallCave();
    p.seed = seed;
    expectClosedAndFacingTheFreeSpace(p);
  }
  // Chambers as wide and junctions as far off their places as allowed: the free space reaches
  // the grid's faces, which stay rock.
  CaveParams edge = smallCave();
  edge.jitter = 0.3 * edge.spacing;
  edge.half_width_max = 0.5 * edge.spacing / 1.7;
  expectClosedAndFacingTheFreeSpace(edge);
}

TEST(Cave, PeopleStandOnTheFloorInTheFreeSpace) {
  const OfficeScene cave = makeCave();
  int people = 0;
  for (const HeatSourceConfig& src : cave.sources) people += src.kind == "person";
  EXPECT_EQ(people, 5);
  EXPECT_EQ(cave.sources.size(), 6u);
  std::vector<int> tagged(cave.sources.size(), 0);
  for (int id : cave.mesh.source)
    if (id >= 0) ++tagged.at(static_cast<std::size_t>(id));
  TriangleMesh rock;
  rock.vertices = cave.mesh.vertices;
  rock.temperature = cave.mesh.temperature;
  rock.rgb = cave.mesh.rgb;
  for (std::size_t t = 0; t < cave.mesh.numTriangles(); ++t)
    if (cave.mesh.source[t] == -1) {
      rock.indices.insert(rock.indices.end(), cave.mesh.indices.begin() + 3 * t,
                          cave.mesh.indices.begin() + 3 * t + 3);
      rock.source.push_back(-1);
    }
  const Scene s(rock);
  for (std::size_t i = 0; i < cave.sources.size(); ++i) {
    const HeatSourceConfig& src = cave.sources[i];
    EXPECT_GT(tagged[i], 0) << src.name;
    // The floor is under the base (within 5 cm) and the rock is clear of the body above it.
    const Vec3 base = src.shape == HeatSourceConfig::Shape::kBox
                          ? src.position - Vec3(0, 0, 0.5 * src.size.z())
                          : src.position;
    const RayHit down = s.intersect(base + Vec3(0, 0, 0.3), Vec3(0, 0, -1), 0.0, 1.0);
    ASSERT_TRUE(down.hit) << src.name;
    EXPECT_NEAR(down.distance, 0.3, 0.05) << src.name << ": not on the floor";
    EXPECT_GT(s.distanceToSurface(base + Vec3(0, 0, 0.4), 2.0), 0.25) << src.name;
    // Every part of the body in the free space: rays up and down from its centre meet the
    // rock from the front (the rock faces the free space, test above).
    if (src.shape == HeatSourceConfig::Shape::kBox) continue;
    const Posture posture = src.shape == HeatSourceConfig::Shape::kPersonLying ? Posture::kLying
                            : src.shape == HeatSourceConfig::Shape::kPersonSitting
                                ? Posture::kSitting
                                : Posture::kStanding;
    const Isometry3 T = poseFromXyzYaw(base, src.yaw_deg * kPi / 180.0);
    for (const PartBox& part : personParts(posture))
      for (const Vec3& d : {Vec3(0, 0, 1), Vec3(0, 0, -1)}) {
        const RayHit hit = s.intersect(T * part.center, d, 0.0, 10.0);
        ASSERT_TRUE(hit.hit) << src.name;
        const std::uint32_t* v = &rock.indices[3 * static_cast<std::size_t>(hit.triangle)];
        const Vec3 p0 = rock.vertices[v[0]].cast<double>(), p1 = rock.vertices[v[1]].cast<double>(),
                   p2 = rock.vertices[v[2]].cast<double>();
        EXPECT_LT((p1 - p0).cross(p2 - p0).dot(d), 0.0) << src.name << ": a part inside the rock";
      }
  }
  // The configured start (configs/cave.yaml) is the generator's, and clear by a metre.
  const Vec3 configured(9.2, 8.47, 1.2);
  EXPECT_LT((configured - caveStart()).norm(), 0.01);
  EXPECT_GT(s.distanceToSurface(configured, 5.0), 1.0);
}

TEST(Cave, DefaultCaveBytesArePinned) {
  // The same files on every x86-64 machine: the build writes scenes/cave.ply and its labels
  // with make_scene (the same CaveParams defaults), so configs/cave.yaml flies the same cave
  // everywhere. A change of the generator that changes the cave must change these hashes
  // (and say why in its commit: results/cave/ was flown in it).
  const fs::path dir = mmx::test::tempDir("cave_bytes", true);
  const OfficeScene cave = makeCave();
  writeMeshPly((dir / "cave.ply").string(), cave.mesh, true);
  writeHeatSources((dir / "cave.sources.yaml").string(), cave.sources);
  const std::string bytes = readBytes(dir / "cave.ply");
  EXPECT_EQ(fnv1a(bytes), 0x2781c7845d9d2413ull)
      << std::hex << "0x" << fnv1a(bytes) << " (" << std::dec << bytes.size() << " bytes)";
  const std::string labels = readBytes(dir / "cave.sources.yaml");
  EXPECT_EQ(fnv1a(labels), 0xafa20fa015e391ebull) << std::hex << "0x" << fnv1a(labels);
}

TEST(Cave, RefusesAGridItCannotMesh) {
  // A grid finer than 5 cm would need gigabytes; coarser than 0.5 m loses the narrow tunnels.
  for (double cell : {0.0, 0.01, 0.8}) {
    CaveParams p = smallCave();
    p.cell = cell;
    try {
      makeCave(p);
      ADD_FAILURE() << "cell " << cell << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("--max-edge"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace mmx
