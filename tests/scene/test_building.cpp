// The bundled multi-room scenes: the committed building matches its generator byte for byte,
// both generators are deterministic, and their layout (doors open, shell closed, people in
// rooms, hidden people hidden) holds, checked by ray casts against the documented plan.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "common/read_bytes.hpp"
#include "common/temp_dir.hpp"
#include "mmx/experiment/io.hpp"
#include "mmx/experiment/scene_files.hpp"
#include "mmx/scene/building.hpp"
#include "mmx/scene/scene.hpp"

namespace mmx {
namespace {

namespace fs = std::filesystem;

using test::readBytes;

// An axis-aligned box of free space on the plan (the documented interiors).
struct Box2 {
  const char* name;
  double x0, x1, y0, y1;
  Vec3 centre(double z) const { return Vec3(0.5 * (x0 + x1), 0.5 * (y0 + y1), z); }
  bool contains(const Vec3& p) const {
    return p.x() > x0 && p.x() < x1 && p.y() > y0 && p.y() < y1;
  }
};

// A door: its centre on the plan, the axis it is crossed along (x or y), the wall's span
// along that axis.
struct DoorSpec {
  double x, y;
  bool cross_along_x;
  double w0, w1;
};

const std::vector<Box2> kTwoRoomsSpaces = {{"room 1", 0.1, 4.1, 0.1, 4.1},
                                           {"corridor", 4.2, 8.2, 1.4, 2.8},
                                           {"room 2", 8.3, 12.3, 0.1, 4.1}};
const std::vector<DoorSpec> kTwoRoomsDoors = {{4.15, 2.1, true, 4.1, 4.2},
                                              {8.25, 2.1, true, 8.2, 8.3}};

const std::vector<Box2> kBuildingSpaces = {
    {"corridor", 0.15, 19.85, 5.1, 6.9},   {"S1 office", 0.15, 7.0, 0.15, 5.0},
    {"S2 meeting", 7.1, 13.0, 0.15, 5.0},  {"S3 lounge", 13.1, 19.85, 0.15, 5.0},
    {"N1 storage", 0.15, 5.0, 7.0, 11.85}, {"N2 lab", 5.1, 10.0, 7.0, 11.85},
    {"N3 server", 10.1, 15.0, 7.0, 11.85}, {"N4 rest", 15.1, 19.85, 7.0, 11.85}};
const std::vector<DoorSpec> kBuildingDoors = {
    {6.0, 5.05, false, 5.0, 5.1},  {8.0, 5.05, false, 5.0, 5.1},  {14.0, 5.05, false, 5.0, 5.1},
    {4.0, 6.95, false, 6.9, 7.0},  {6.0, 6.95, false, 6.9, 7.0},  {11.0, 6.95, false, 6.9, 7.0},
    {16.0, 6.95, false, 6.9, 7.0}, {13.05, 1.2, true, 13.0, 13.1}};

// Rays through the door at its centre, 0.4 m to either side and from 0.2 to 2.0 m high cross
// nothing over the wall's depth (plus 5 cm each side); the wall is there 0.6 m to the side
// and 0.1 m above the 2.1 m opening.
void expectDoorsOpen(const Scene& s, const std::vector<DoorSpec>& doors) {
  for (const DoorSpec& d : doors) {
    const Vec3 axis = d.cross_along_x ? Vec3::UnitX() : Vec3::UnitY();
    const Vec3 side = d.cross_along_x ? Vec3::UnitY() : Vec3::UnitX();
    const Vec3 start = (d.cross_along_x ? Vec3(d.w0, d.y, 0) : Vec3(d.x, d.w0, 0)) - 0.05 * axis;
    const double depth = d.w1 - d.w0 + 0.1;
    for (double lateral : {-0.4, 0.0, 0.4})
      for (double z : {0.2, 1.0, 2.0})
        EXPECT_FALSE(s.intersect(start + lateral * side + z * Vec3::UnitZ(), axis, 0, depth).hit)
            << "door at (" << d.x << ", " << d.y << ") blocked at " << lateral << ", z " << z;
    for (double lateral : {-0.6, 0.6})
      EXPECT_TRUE(s.intersect(start + lateral * side + Vec3(0, 0, 1.0), axis, 0, depth).hit)
          << "no wall beside the door at (" << d.x << ", " << d.y << ")";
    EXPECT_TRUE(s.intersect(start + Vec3(0, 0, 2.2), axis, 0, depth).hit)
        << "no lintel over the door at (" << d.x << ", " << d.y << ")";
  }
}

// From the middle of every space at 1.2 m, the 26 directions of a cube's faces, edges and
// corners all hit a surface within 30 m: nothing leaks out of the shell.
void expectShellClosed(const Scene& s, const std::vector<Box2>& spaces) {
  for (const Box2& b : spaces)
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j)
        for (int k = -1; k <= 1; ++k) {
          if (i == 0 && j == 0 && k == 0) continue;
          const Vec3 dir = Vec3(i, j, k).normalized();
          EXPECT_TRUE(s.intersect(b.centre(1.2), dir, 0, 30.0).hit)
              << b.name << ": a ray leaves along (" << i << ", " << j << ", " << k << ")";
        }
}

void expectSourcesInRooms(const OfficeScene& scene, const std::vector<Box2>& spaces,
                          double height) {
  for (const HeatSourceConfig& src : scene.sources) {
    bool inside = false;
    for (const Box2& b : spaces) inside = inside || b.contains(src.position);
    EXPECT_TRUE(inside) << src.name << " is in no room";
    EXPECT_GE(src.position.z(), 0.0);
    EXPECT_LT(src.position.z(), height);
  }
}

// Points inside a person's parts (centres and corners pulled 20 % in), in the world frame.
std::vector<Vec3> personPoints(const HeatSourceConfig& src) {
  const Posture posture = src.shape == HeatSourceConfig::Shape::kPersonStanding ? Posture::kStanding
                          : src.shape == HeatSourceConfig::Shape::kPersonSitting ? Posture::kSitting
                                                                                 : Posture::kLying;
  const Isometry3 T = poseFromXyzYaw(src.position, src.yaw_deg * kDegToRad);
  std::vector<Vec3> points;
  for (const PartBox& part : personParts(posture)) {
    points.push_back(T * part.center);
    for (int c = 0; c < 8; ++c) {
      const Vec3 corner((c & 1) ? 0.4 : -0.4, (c & 2) ? 0.4 : -0.4, (c & 4) ? 0.4 : -0.4);
      points.push_back(T * (part.center + corner.cwiseProduct(part.size)));
    }
  }
  return points;
}

// How many of the lines from viewpoints on a 0.5 m grid in `from` (z 0.4, 1.2, 2.0 m, at
// least 0.4 m from its walls) to the points of source `id` first meet that person.
int sightLines(const Scene& s, const OfficeScene& scene, int id, const Box2& from) {
  int seen = 0;
  const std::vector<Vec3> targets = personPoints(scene.sources[id]);
  for (double x = from.x0 + 0.4; x <= from.x1 - 0.4; x += 0.5)
    for (double y = from.y0 + 0.4; y <= from.y1 - 0.4; y += 0.5)
      for (double z : {0.4, 1.2, 2.0}) {
        const Vec3 v(x, y, z);
        for (const Vec3& p : targets) {
          const double range = (p - v).norm();
          const RayHit h = s.intersect(v, (p - v) / range, 0, range + 0.05);
          if (h.hit && s.mesh().source[h.triangle] == id) ++seen;
        }
      }
  return seen;
}

void expectSameScene(const OfficeScene& a, const OfficeScene& b) {
  EXPECT_EQ(a.mesh.vertices, b.mesh.vertices);
  EXPECT_EQ(a.mesh.temperature, b.mesh.temperature);
  EXPECT_EQ(a.mesh.rgb, b.mesh.rgb);
  EXPECT_EQ(a.mesh.indices, b.mesh.indices);
  EXPECT_EQ(a.mesh.source, b.mesh.source);
  ASSERT_EQ(a.sources.size(), b.sources.size());
  for (std::size_t i = 0; i < a.sources.size(); ++i) {
    EXPECT_EQ(a.sources[i].name, b.sources[i].name);
    EXPECT_EQ(a.sources[i].position, b.sources[i].position);
  }
}

TEST(TwoRooms, DeterministicAndSmall) {
  const OfficeScene a = makeTwoRooms(), b = makeTwoRooms();
  expectSameScene(a, b);
  EXPECT_LT(a.mesh.numTriangles(), 60000u);  // CI-sized
  ASSERT_EQ(a.sources.size(), 1u);
  EXPECT_EQ(a.sources[0].shape, HeatSourceConfig::Shape::kPersonStanding);
  const Scene s(a.mesh);
  EXPECT_NEAR((s.boundsMin() - Vec3(0, 0, 0)).norm(), 0.0, 1e-5);
  EXPECT_NEAR((s.boundsMax() - Vec3(12.4, 4.2, 2.6)).norm(), 0.0, 1e-5);
  // The suggested start, the centre of room 1 at 1.2 m, is clear by more than 0.6 m.
  EXPECT_GT(s.distanceToSurface(Vec3(2.1, 2.1, 1.2), 5.0), 0.6);
}

TEST(TwoRooms, DoorsOpenShellClosedPersonHiddenFromRoom1) {
  const OfficeScene scene = makeTwoRooms();
  const Scene s(scene.mesh);
  expectDoorsOpen(s, kTwoRoomsDoors);
  expectShellClosed(s, kTwoRoomsSpaces);
  expectSourcesInRooms(scene, {kTwoRoomsSpaces[2]}, 2.6);
  EXPECT_EQ(sightLines(s, scene, 0, kTwoRoomsSpaces[0]), 0) << "the person is seen from room 1";
  EXPECT_GT(sightLines(s, scene, 0, kTwoRoomsSpaces[2]), 100) << "the person is not in room 2";
}

TEST(Building, BundledSceneFileMatchesTheGenerator) {
  // The whole file, byte for byte, and the labels beside it.
  const fs::path dir = mmx::test::tempDir("building_bundled", true);
  const OfficeScene generated = makeBuilding();
  writeMeshPly((dir / "building.ply").string(), generated.mesh, true);
  writeHeatSources((dir / "building.sources.yaml").string(), generated.sources);
  const std::string scenes = std::string(MMX_SOURCE_DIR) + "/scenes/";
  const std::string regenerate =
      " is stale: regenerate it with build/apps/make_scene --scene building";
  EXPECT_TRUE(readBytes(scenes + "building.ply") == readBytes(dir / "building.ply"))
      << "scenes/building.ply" << regenerate;
  EXPECT_EQ(readBytes(scenes + "building.sources.yaml"), readBytes(dir / "building.sources.yaml"))
      << "scenes/building.sources.yaml" << regenerate;
}

TEST(Building, DeterministicAndWithinBudget) {
  const OfficeScene a = makeBuilding(), b = makeBuilding();
  expectSameScene(a, b);
  EXPECT_LT(a.mesh.numTriangles(), 400000u);
  int people = 0;
  for (const HeatSourceConfig& src : a.sources) people += src.kind == "person" ? 1 : 0;
  EXPECT_GE(people, 5);
  EXPECT_GE(a.sources.size(), 7u);
  const Scene s(a.mesh);
  EXPECT_NEAR((s.boundsMax() - Vec3(20, 12, 2.8)).norm(), 0.0, 1e-5);
  // Every source's triangles are tagged with its index (the labels match the mesh).
  std::vector<int> tagged(a.sources.size(), 0);
  for (int id : a.mesh.source)
    if (id >= 0) ++tagged.at(id);
  for (std::size_t i = 0; i < a.sources.size(); ++i) EXPECT_GT(tagged[i], 0) << a.sources[i].name;
  // The configured start (configs/building.yaml) is clear by more than 0.6 m.
  EXPECT_GT(s.distanceToSurface(Vec3(10.0, 6.0, 1.2), 5.0), 0.6);
}

TEST(Building, DoorsOpenShellClosedPeopleInRooms) {
  const OfficeScene scene = makeBuilding();
  const Scene s(scene.mesh);
  expectDoorsOpen(s, kBuildingDoors);
  expectShellClosed(s, kBuildingSpaces);
  expectSourcesInRooms(scene, {kBuildingSpaces.begin() + 1, kBuildingSpaces.end()}, 2.8);
}

TEST(Building, SomePeopleAreHiddenFromTheCorridor) {
  const OfficeScene scene = makeBuilding();
  const Scene s(scene.mesh);
  const auto id = [&](const std::string& name) {
    for (std::size_t i = 0; i < scene.sources.size(); ++i)
      if (scene.sources[i].name == name) return static_cast<int>(i);
    ADD_FAILURE() << "no source " << name;
    return 0;
  };
  const Box2& corridor = kBuildingSpaces[0];
  EXPECT_EQ(sightLines(s, scene, id("standing_person_storage"), corridor), 0);
  EXPECT_EQ(sightLines(s, scene, id("lying_person_lounge"), corridor), 0);
  EXPECT_GT(sightLines(s, scene, id("standing_person_meeting"), corridor), 0);
}

}  // namespace
}  // namespace mmx
