// `mmexplore scene` on generated meshes with known answers: a y-up centimetre room with its
// floor off zero, and the same room already z-up in metres.
#include <gtest/gtest.h>
#include <png.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "common/temp_dir.hpp"
#include "mmx/experiment/io.hpp"
#include "mmx/experiment/scene_report.hpp"
#include "mmx/scene/mesh.hpp"
#include "mmx/scene/scene.hpp"

namespace mmx {
namespace {

namespace fs = std::filesystem;

struct Box {
  Vec3 lo, hi;
};

// An 8 x 6 x 2.8 m room (z up, metres, floor at 0) with a table, a cabinet and two stools.
const std::vector<Box> kFurniture = {{Vec3(2.0, 1.0, 0.0), Vec3(3.5, 1.8, 0.75)},
                                     {Vec3(6.5, 4.0, 0.0), Vec3(7.5, 5.5, 2.0)},
                                     {Vec3(1.2, 1.2, 0.0), Vec3(1.6, 1.6, 0.45)},
                                     {Vec3(4.0, 1.2, 0.0), Vec3(4.4, 1.6, 0.45)}};

TriangleMesh room() {
  MeshBuilder b(0.5);
  const auto temp = constantTemperature(20.0f);
  Isometry3 T = Isometry3::Identity();
  T.translation() = Vec3(4.0, 3.0, 1.4);
  b.box(T, Vec3(8.0, 6.0, 2.8), temp, 0x3F, true);
  for (const Box& f : kFurniture) {
    T.translation() = 0.5 * (f.lo + f.hi);
    b.box(T, f.hi - f.lo, temp);
  }
  return b.take();
}

// Distance from p to the box (0 inside).
double boxDistance(const Box& b, const Vec3& p) {
  return (p.cwiseMax(b.lo).cwiseMin(b.hi) - p).norm();
}

ExperimentConfig configFor(const std::string& mesh) {
  ExperimentConfig c;
  c.scene.mesh = mesh;
  c.scene.heat_sources.clear();
  c.scene.heat_sources_file.clear();
  c.run.start_position = Vec3(3.0, 1.4, 1.0);  // 0.25 m above the table: not free
  return c;
}

TEST(SceneReport, YUpCentimetreMeshGetsScaleUpAxisAndFloor) {
  // World (x, y, z) m -> file 100 * (x, z + 0.5, -y): y up, centimetres, floor at y = 50.
  TriangleMesh m = room();
  for (Vec3f& v : m.vertices) v = 100.0f * Vec3f(v.x(), v.z() + 0.5f, -v.y());
  const fs::path dir = test::tempDir("scene_report", true);
  const std::string mesh = (dir / "room_yup_cm.ply").string();
  writeMeshPly(mesh, m);
  const ExperimentConfig config = configFor(mesh);
  SceneReportOptions opt;
  const SceneReport r = analyseScene(config, opt, (dir / "out").string());

  EXPECT_EQ(r.up_name, "+y");
  EXPECT_NEAR(r.floor_height, 50.0, 1.0);  // the file's units: centimetres
  EXPECT_DOUBLE_EQ(r.unit_factor, 0.01);
  EXPECT_NEAR(r.height, 2.8, 0.05);
  EXPECT_FALSE(r.transform_ok);
  EXPECT_DOUBLE_EQ(r.suggested.scale, 0.01);
  EXPECT_EQ(r.suggested.up_axis, SceneTransformConfig::UpAxis::kY);
  EXPECT_EQ(r.suggested.rpy_deg, Vec3::Zero());
  EXPECT_NEAR(r.suggested.translation.x(), 0.0, 1e-9);
  EXPECT_NEAR(r.suggested.translation.y(), 0.0, 1e-9);
  EXPECT_NEAR(r.suggested.translation.z(), -0.5, 0.01);
  EXPECT_NEAR(r.fixed_min.z(), 0.0, 0.01);
  EXPECT_NEAR(r.fixed_max.x(), 8.0, 0.01);
  EXPECT_NEAR(r.fixed_max.y(), 6.0, 0.01);

  // The suggested start poses are free, inside the room, at altitude, with the clearance,
  // in the frame of the suggested transform - checked against the boxes and the mesh loaded
  // with that transform.
  ASSERT_FALSE(r.start_poses.empty());
  ExperimentConfig fixed = config;
  fixed.scene.transform = r.suggested;
  const Scene scene = loadScene(fixed.scene);
  for (const SceneSpot& s : r.start_poses) {
    const Vec3& p = s.position;
    EXPECT_DOUBLE_EQ(p.z(), config.run.start_position.z());  // the flight altitude
    EXPECT_GE(s.clearance, opt.clearance);
    EXPECT_GE(scene.distanceToSurface(p, 10.0), opt.clearance - 1e-6);
    for (int k = 0; k < 2; ++k) {
      EXPECT_GE(p[k], opt.clearance);
      EXPECT_LE(p[k], (k == 0 ? 8.0 : 6.0) - opt.clearance);
    }
    for (const Box& f : kFurniture) EXPECT_GE(boxDistance(f, p), opt.clearance) << p.transpose();
  }
  EXPECT_NEAR(r.configured_start_clearance, 0.25, 1e-3);
  // Floor spots clear of the furniture, on the floor.
  ASSERT_FALSE(r.standing_spots.empty());
  ASSERT_FALSE(r.lying_spots.empty());
  for (const SceneSpot& s : r.standing_spots) {
    EXPECT_DOUBLE_EQ(s.position.z(), 0.0);
    for (const Box& f : kFurniture)
      EXPECT_GE(boxDistance(f, s.position + Vec3(0, 0, 0.5)), 0.2) << s.position.transpose();
  }
  // The files.
  for (const char* f : {"top.png", "side.png", "scene.json"})
    EXPECT_GT(fs::file_size(dir / "out" / f), 100u) << f;
  std::ifstream in(dir / "out" / "scene.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["suggested_transform"]["up_axis"], "y");
  EXPECT_EQ(j["start_poses"].size(), r.start_poses.size());
  const std::string screen = formatSceneReport(r);
  EXPECT_NE(screen.find("up_axis: y"), std::string::npos) << screen;
  EXPECT_NE(screen.find("centimetres"), std::string::npos) << screen;
}

// The README's claim: assimp applies COLLADA's <unit> and turns Z_UP into y-up, so a Z_UP
// centimetre room arrives in metres and y-up, and needs up_axis: y, scale 1.
TEST(SceneReport, ColladaUnitAndUpAxisAreAppliedByAssimp) {
  const fs::path dir = test::tempDir("scene_report_dae", true);
  // A 500 x 400 x 250 cm box room, z up in the file.
  std::ostringstream pos, tris;
  for (int z : {0, 250})
    for (int y : {0, 400})
      for (int x : {0, 500}) pos << x << " " << y << " " << z << " ";
  for (const auto& f : std::vector<std::array<int, 4>>{
           {0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}})
    tris << f[0] << " " << f[1] << " " << f[2] << " " << f[0] << " " << f[2] << " " << f[3] << " ";
  const std::string mesh = (dir / "room_zup_cm.dae").string();
  std::ofstream(mesh)
      << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
         "<COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" version=\"1.4.1\">\n"
         "<asset><unit name=\"centimeter\" meter=\"0.01\"/><up_axis>Z_UP</up_axis></asset>\n"
         "<library_geometries><geometry id=\"room\"><mesh><source id=\"pos\">"
         "<float_array id=\"pa\" count=\"24\">"
      << pos.str()
      << "</float_array><technique_common><accessor source=\"#pa\" count=\"8\" stride=\"3\">"
         "<param name=\"X\" type=\"float\"/><param name=\"Y\" type=\"float\"/>"
         "<param name=\"Z\" type=\"float\"/></accessor></technique_common></source>"
         "<vertices id=\"v\"><input semantic=\"POSITION\" source=\"#pos\"/></vertices>"
         "<triangles count=\"12\"><input semantic=\"VERTEX\" source=\"#v\" offset=\"0\"/><p>"
      << tris.str()
      << "</p></triangles></mesh></geometry></library_geometries><library_visual_scenes>"
         "<visual_scene id=\"s\"><node id=\"n\"><instance_geometry url=\"#room\"/></node>"
         "</visual_scene></library_visual_scenes><scene><instance_visual_scene url=\"#s\"/>"
         "</scene></COLLADA>\n";
  const SceneReport r = analyseScene(configFor(mesh), SceneReportOptions(), (dir / "out").string());
  // As loaded: metres, y up (the file's z), the file's y along -z.
  EXPECT_NEAR(r.bounds_max.x(), 5.0, 1e-6);
  EXPECT_NEAR(r.bounds_max.y(), 2.5, 1e-6);
  EXPECT_NEAR(r.bounds_min.z(), -4.0, 1e-6);
  EXPECT_DOUBLE_EQ(r.unit_factor, 1.0);
  EXPECT_EQ(r.suggested.up_axis, SceneTransformConfig::UpAxis::kY);
  EXPECT_DOUBLE_EQ(r.suggested.scale, 1.0);
  EXPECT_NEAR(r.fixed_max.y(), 4.0, 1e-6);
  EXPECT_NEAR(r.fixed_max.z(), 2.5, 1e-6);
  bool noted = false;
  for (const std::string& n : r.notes) noted = noted || n.find("Z_UP") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(SceneReport, ARightMeshKeepsItsTransform) {
  const fs::path dir = test::tempDir("scene_report_ok", true);
  const std::string mesh = (dir / "room.ply").string();
  writeMeshPly(mesh, room());
  const SceneReport r = analyseScene(configFor(mesh), SceneReportOptions(), (dir / "out").string());
  EXPECT_EQ(r.up_name, "+z");
  EXPECT_NEAR(r.floor_height, 0.0, 0.01);
  EXPECT_DOUBLE_EQ(r.unit_factor, 1.0);
  EXPECT_TRUE(r.transform_ok);
  EXPECT_DOUBLE_EQ(r.suggested.scale, 1.0);
  EXPECT_EQ(r.suggested.up_axis, SceneTransformConfig::UpAxis::kZ);
  EXPECT_EQ(r.suggested.translation, Vec3::Zero());
  EXPECT_EQ(r.colour_source, "vertex colours");
}

// The share of each labelled source the thermal camera can see from the flight band: a
// standing person in the open is seen nearly all round (its soles on the floor are not); a
// warm box sealed inside the cabinet is never seen, and the report says it cannot be found.
TEST(SceneReport, SourceVisibilityFromTheFlightBand) {
  const fs::path dir = test::tempDir("scene_report_sources", true);
  const std::string mesh = (dir / "room.ply").string();
  writeMeshPly(mesh, room());
  ExperimentConfig c = configFor(mesh);
  HeatSourceConfig person;
  person.name = "person_in_the_open";
  person.position = Vec3(5.0, 3.0, 0.0);
  HeatSourceConfig sealed;
  sealed.name = "box_in_the_cabinet";
  sealed.kind = "machine";
  sealed.shape = HeatSourceConfig::Shape::kBox;
  sealed.position = Vec3(7.0, 4.75, 1.0);
  sealed.size = Vec3(0.3, 0.3, 0.3);
  c.scene.heat_sources = {person, sealed};
  const SceneReport r = analyseScene(c, SceneReportOptions(), (dir / "out").string());
  ASSERT_EQ(r.sources.size(), 2u);
  EXPECT_EQ(r.sources[0].name, "person_in_the_open");
  EXPECT_GT(r.sources[0].cells, 100);
  EXPECT_GT(r.sources[0].visible_fraction, 0.8);
  EXPECT_LT(r.sources[0].visible_fraction, 1.0);
  EXPECT_GT(r.sources[1].cells, 10);
  EXPECT_EQ(r.sources[1].visible_fraction, 0.0);
  bool noted = false;
  for (const std::string& n : r.notes) noted |= n.rfind("box_in_the_cabinet:", 0) == 0;
  EXPECT_TRUE(noted);
  const nlohmann::json j = nlohmann::json::parse(sceneReportJson(r));
  EXPECT_EQ(j["sources"][1]["visible_fraction"], 0.0);
}

// The top view classifies each column by its own floor and ceiling: a cave's floor rises and
// its crown arches, a room's are planes. Two halls side by side: the west one 5 m long with
// its floor at 0 and its ceiling at 2.8 m, the east one 3 m long with its floor 0.3 m higher
// and its ceiling 0.5 m lower. Both floors are floor in top.png (before, the east one's floor
// and ceiling lay between the room's floor and ceiling cuts and were drawn as obstacles).
TEST(SceneReport, TopViewFollowsEachColumnsFloorAndCeiling) {
  const fs::path dir = test::tempDir("scene_report_halls", true);
  MeshBuilder b(0.25);
  const auto temp = constantTemperature(20.0f);
  Isometry3 T = Isometry3::Identity();
  T.translation() = Vec3(2.5, 3.0, 1.4);
  b.box(T, Vec3(5.0, 6.0, 2.8), temp, 0x3D, true);  // without its +x face
  T.translation() = Vec3(6.5, 3.0, 1.3);
  b.box(T, Vec3(3.0, 6.0, 2.0), temp, 0x3E, true);  // z in [0.3, 2.3], without its -x face
  const std::string mesh = (dir / "halls.ply").string();
  writeMeshPly(mesh, b.take());
  ExperimentConfig c = configFor(mesh);
  c.run.start_position = Vec3(2.5, 3.0, 1.2);
  analyseScene(c, SceneReportOptions(), (dir / "out").string());
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_file(&image, (dir / "out" / "top.png").c_str()));
  image.format = PNG_FORMAT_RGB;
  std::vector<png_byte> rgb(PNG_IMAGE_SIZE(image));
  ASSERT_TRUE(png_image_finish_read(&image, nullptr, rgb.data(), 0, nullptr));
  // The image spans the 8 x 6 m bounds (and at most a cell more): sample the halls' middles,
  // off the metre grid lines.
  auto pixel = [&](double x, double y) {
    const auto px = static_cast<std::size_t>(x / 8.0 * image.width);
    const auto py = static_cast<std::size_t>((6.0 - y) / 6.0 * image.height);
    const std::size_t k = 3 * (py * image.width + px);
    return std::vector<int>{rgb[k], rgb[k + 1], rgb[k + 2]};
  };
  const std::vector<int> west = pixel(2.5, 2.5), east = pixel(6.5, 2.5);
  EXPECT_EQ(west, east);
  EXPECT_GT(west[0], 200) << "light: floor";  // floor is light grey, obstacles dark
}

}  // namespace
}  // namespace mmx
