// Scene loading and ray queries against analytic answers.
#include <gtest/gtest.h>

#include <omp.h>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "common/read_bytes.hpp"
#include "common/temp_dir.hpp"
#include "mmx/common/random.hpp"
#include "mmx/experiment/io.hpp"
#include "mmx/experiment/scene_files.hpp"
#include "mmx/scene/office.hpp"
#include "mmx/scene/scene.hpp"

namespace mmx {
namespace {

namespace fs = std::filesystem;

fs::path tempDir(const std::string& name) { return mmx::test::tempDir("scene_" + name, true); }

// A closed room [0,4] x [0,3] x [0,2.5] with a temperature that is linear in x.
TriangleMesh boxRoom(double max_edge = 0.25) {
  MeshBuilder b(max_edge);
  b.box(
      poseFromXyzYaw(Vec3(2.0, 1.5, 1.25), 0.0), Vec3(4.0, 3.0, 2.5),
      [](const Vec3& p) { return static_cast<float>(10.0 + 5.0 * p.x()); }, 0x3F, true);
  return b.take();
}

TEST(Scene, BarycentricInterpolationOnOneTriangle) {
  TriangleMesh m;
  m.vertices = {Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(0, 1, 0)};
  m.temperature = {10.0f, 20.0f, 40.0f};
  m.rgb.assign(3, {0, 0, 0});
  m.indices = {0, 1, 2};
  m.source = {-1};
  const Scene scene(m);
  // Point with barycentric weights (0.5, 0.3, 0.2) on vertices 0, 1, 2.
  const Vec3 p(0.3, 0.2, 0.0);
  const RayHit hit = scene.intersect(p + Vec3(0, 0, 2), Vec3(0, 0, -1), 0.0, 10.0);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.distance, 2.0, 1e-6);
  EXPECT_NEAR(hit.temperature, 0.5 * 10 + 0.3 * 20 + 0.2 * 40, 1e-4);
  EXPECT_NEAR((hit.point - p).norm(), 0.0, 1e-6);
  // Outside the triangle and outside [t_min, t_max]: no hit.
  EXPECT_FALSE(scene.intersect(Vec3(0.8, 0.8, 1), Vec3(0, 0, -1), 0.0, 10.0).hit);
  EXPECT_FALSE(scene.intersect(p + Vec3(0, 0, 2), Vec3(0, 0, -1), 0.0, 1.5).hit);
}

TEST(Scene, DistanceToSurfaceIsExact) {
  const Scene scene(boxRoom());
  EXPECT_NEAR(scene.distanceToSurface(Vec3(1.0, 1.5, 1.25), 5.0), 1.0, 1e-5);
  EXPECT_NEAR(scene.distanceToSurface(Vec3(2.0, 1.5, 0.3), 5.0), 0.3, 1e-5);
  EXPECT_DOUBLE_EQ(scene.distanceToSurface(Vec3(2.0, 1.5, 1.25), 0.5), 0.5);  // nothing closer
}

TEST(Scene, EmptyMeshIsRefused) { EXPECT_THROW(Scene(TriangleMesh{}), SceneError); }

// Hits of a fan of rays against a loaded mesh, for comparing file formats.
std::vector<RayHit> fan(const Scene& s) {
  std::vector<RayHit> hits;
  for (int i = 0; i < 60; ++i) {
    const double a = 0.1 * i;
    const Vec3 d = Vec3(std::cos(a), std::sin(a), 0.3 * std::sin(3 * a)).normalized();
    hits.push_back(s.intersect(Vec3(1.3, 1.1, 1.0), d, 0.0, 20.0));
  }
  return hits;
}

void writeObj(const fs::path& path, const TriangleMesh& m, double scale, bool y_up) {
  std::ofstream out(path);
  for (std::size_t i = 0; i < m.numVertices(); ++i) {
    Vec3 p = m.vertices[i].cast<double>() * scale;
    if (y_up) p = Vec3(p.x(), p.z(), -p.y());  // z-up -> y-up
    out << "v " << p.x() << " " << p.y() << " " << p.z() << " " << m.rgb[i][0] / 255.0 << " "
        << m.rgb[i][1] / 255.0 << " " << m.rgb[i][2] / 255.0 << "\n";
  }
  for (std::size_t t = 0; t < m.numTriangles(); ++t)
    out << "f " << m.indices[3 * t] + 1 << " " << m.indices[3 * t + 1] + 1 << " "
        << m.indices[3 * t + 2] + 1 << "\n";
}

TEST(SceneFiles, PlyBinaryPlyAsciiAndObjGiveTheSameHits) {
  const fs::path dir = tempDir("formats");
  const TriangleMesh room = boxRoom();
  writeMeshPly((dir / "room_bin.ply").string(), room, true);
  writeMeshPly((dir / "room_ascii.ply").string(), room, false);
  writeObj(dir / "room.obj", room, 1.0, false);
  std::vector<std::vector<RayHit>> all;
  for (const char* f : {"room_bin.ply", "room_ascii.ply", "room.obj"}) {
    SceneConfig c;
    c.mesh = (dir / f).string();
    all.push_back(fan(loadScene(c)));
  }
  for (std::size_t k = 1; k < all.size(); ++k) {
    for (std::size_t i = 0; i < all[0].size(); ++i) {
      ASSERT_TRUE(all[k][i].hit);
      EXPECT_NEAR(all[k][i].distance, all[0][i].distance, 1e-5) << "format " << k << " ray " << i;
      // Vertex colours survive every format: red byte -> degC.
      EXPECT_NEAR(all[k][i].temperature, all[0][i].temperature, 1e-3);
    }
  }
}

TEST(SceneFiles, TransformLoadsAYUpCentimetreMesh) {
  const fs::path dir = tempDir("transform");
  const TriangleMesh room = boxRoom();
  writeMeshPly((dir / "room.ply").string(), room, true);
  writeObj(dir / "room_cm_yup.obj", room, 100.0, true);
  SceneConfig metric;
  metric.mesh = (dir / "room.ply").string();
  SceneConfig cm;
  cm.mesh = (dir / "room_cm_yup.obj").string();
  cm.transform.scale = 0.01;
  cm.transform.up_axis = SceneTransformConfig::UpAxis::kY;
  const Scene a = loadScene(metric), b = loadScene(cm);
  EXPECT_NEAR((a.boundsMin() - b.boundsMin()).norm(), 0.0, 1e-5);
  EXPECT_NEAR((a.boundsMax() - b.boundsMax()).norm(), 0.0, 1e-5);
  const auto ha = fan(a), hb = fan(b);
  for (std::size_t i = 0; i < ha.size(); ++i) EXPECT_NEAR(ha[i].distance, hb[i].distance, 1e-5);

  // Rotation and translation: yaw 90 deg then +1 m in x.
  SceneConfig moved = metric;
  moved.transform.rpy_deg = Vec3(0, 0, 90);
  moved.transform.translation = Vec3(1, 0, 0);
  const Scene c = loadScene(moved);
  EXPECT_NEAR((c.boundsMin() - Vec3(-2.0, 0.0, 0.0)).norm(), 0.0, 1e-5);
  EXPECT_NEAR((c.boundsMax() - Vec3(1.0, 4.0, 2.5)).norm(), 0.0, 1e-5);
}

TEST(SceneFiles, MaterialColoursAndTexturesGiveTemperature) {
  const fs::path dir = tempDir("materials");
  // Two triangles with per-face colour through materials (red 30 and 60), one textured quad.
  {
    std::ofstream mtl(dir / "m.mtl");
    mtl << "newmtl warm\nKd " << 60 / 255.0 << " 0 0\n"
        << "newmtl cool\nKd " << 30 / 255.0 << " 0 0\n"
        << "newmtl tex\nKd 1 1 1\nmap_Kd tex.png\n";
    std::ofstream obj(dir / "m.obj");
    obj << "mtllib m.mtl\n"
        << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
        << "v 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n"
        << "vt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n"
        << "usemtl warm\nf 1 2 3\nusemtl cool\nf 2 4 3\n"
        << "usemtl tex\nf 5/1 6/2 8/4\nf 5/1 8/4 7/3\n";
    // A 2x2 texture whose every texel has red = 45.
    writePng((dir / "tex.png").string(), 2, 2, std::vector<std::uint8_t>(12, 45));
  }
  SceneConfig c;
  c.mesh = (dir / "m.obj").string();
  std::vector<std::string> warnings;
  const Scene s = loadScene(c, ".", &warnings);
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  EXPECT_NEAR(s.intersect(Vec3(0.2, 0.2, -1), Vec3(0, 0, 1), 0, 5).temperature, 60.0, 1e-3);
  EXPECT_NEAR(s.intersect(Vec3(0.8, 0.8, -1), Vec3(0, 0, 1), 0, 5).temperature, 30.0, 1e-3);
  EXPECT_NEAR(s.intersect(Vec3(0.5, 0.3, 2), Vec3(0, 0, -1), 0, 5).temperature, 45.0, 1e-3);
}

TEST(SceneFiles, TemperatureEncodingAndAmbientForUncolouredMeshes) {
  const fs::path dir = tempDir("encoding");
  TriangleMesh room = boxRoom();
  writeMeshPly((dir / "room.ply").string(), room, true);
  SceneConfig c;
  c.mesh = (dir / "room.ply").string();
  c.temperature.scale = 0.5;
  c.temperature.offset = -10.0;
  const Scene s = loadScene(c);
  const RayHit h = s.intersect(Vec3(2.0, 1.5, 1.0), Vec3(1, 0, 0), 0, 10);  // wall x = 4
  EXPECT_NEAR(h.temperature, 0.5 * std::lround(10.0 + 5.0 * 4.0) - 10.0, 1e-4);

  // An OBJ without colours: ambient everywhere and exactly one warning.
  {
    std::ofstream obj(dir / "plain.obj");
    obj << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  }
  SceneConfig plain;
  plain.mesh = (dir / "plain.obj").string();
  plain.temperature.ambient = 17.5;
  std::vector<std::string> warnings;
  const Scene p = loadScene(plain, ".", &warnings);
  EXPECT_EQ(warnings.size(), 1u);
  EXPECT_FLOAT_EQ(p.intersect(Vec3(0.2, 0.2, 1), Vec3(0, 0, -1), 0, 5).temperature, 17.5f);
}

TEST(SceneFiles, LoaderErrorsNameTheFile) {
  const fs::path dir = tempDir("errors");
  const auto expectError = [&](const std::string& file, const std::string& fragment) {
    SceneConfig c;
    c.mesh = file;
    try {
      loadScene(c);
      ADD_FAILURE() << "no error for " << file;
    } catch (const SceneError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(file), std::string::npos) << what;
      EXPECT_NE(what.find(fragment), std::string::npos) << what;
    }
  };
  expectError((dir / "missing.ply").string(), "no such file");
  {
    std::ofstream f(dir / "corrupt.ply", std::ios::binary);
    f << "ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\n"
         "property float y\nproperty float z\nelement face 5\nproperty list uchar int "
         "vertex_indices\nend_header\n\x01\x02";
  }
  expectError((dir / "corrupt.ply").string(), "truncated");
  {
    // A well-formed binary PLY whose face refers to a vertex that does not exist.
    std::ofstream f(dir / "badindex.ply", std::ios::binary);
    f << "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
         "property float y\nproperty float z\nelement face 1\n"
         "property list uchar int vertex_indices\nend_header\n";
    const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    f.write(reinterpret_cast<const char*>(v), sizeof(v));
    const unsigned char n = 3;
    const std::int32_t idx[3] = {0, 1, 255};
    f.write(reinterpret_cast<const char*>(&n), 1);
    f.write(reinterpret_cast<const char*>(idx), sizeof(idx));
  }
  expectError((dir / "badindex.ply").string(), "corrupt");
  {
    std::ofstream f(dir / "noise.obj", std::ios::binary);
    for (int i = 0; i < 3000; ++i) f.put(static_cast<char>((i * 7919) % 251));
  }
  expectError((dir / "noise.obj").string(), "");
  {
    std::ofstream f(dir / "mesh.unknownformat");
    f << "this is not a mesh\n";
  }
  expectError((dir / "mesh.unknownformat").string(), "cannot be read");
  {
    std::ofstream f(dir / "points.ply");
    f << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
         "property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
  }
  expectError((dir / "points.ply").string(), "no element 'face'");
  {
    std::ofstream f(dir / "lines.obj");
    f << "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n";
  }
  expectError((dir / "lines.obj").string(), "no triangles");
  expectError(dir.string(), "directory");
}

TEST(HeatSources, InsertedPersonAndPaintedPatch) {
  TriangleMesh room = boxRoom(0.05);
  HeatSourceConfig person;
  person.name = "victim";
  person.shape = HeatSourceConfig::Shape::kPersonStanding;
  person.mode = HeatSourceConfig::Mode::kInsert;
  person.position = Vec3(3.0, 1.5, 0.0);
  person.temperature = 36.0;
  person.clothed_temperature = 30.0;
  HeatSourceConfig patch;
  patch.name = "radiator";
  patch.kind = "radiator";
  patch.shape = HeatSourceConfig::Shape::kBox;
  patch.mode = HeatSourceConfig::Mode::kPaint;
  patch.position = Vec3(1.0, 0.0, 1.0);  // on the wall y = 0
  patch.size = Vec3(0.6, 0.1, 0.4);
  patch.temperature = 55.0;
  patch.falloff = 0.0;
  const auto info = applyHeatSources({person, patch}, 0.05, room);
  ASSERT_EQ(info.size(), 2u);
  EXPECT_GT(info[0].triangles, 100u);
  EXPECT_GT(info[1].triangles, 10u);
  const Scene s(room, info);
  // Head (skin) and torso (clothing) of the standing person, seen from -x.
  EXPECT_NEAR(s.intersect(Vec3(1.0, 1.5, 1.64), Vec3(1, 0, 0), 0, 10).temperature, 36.0, 1e-4);
  EXPECT_NEAR(s.intersect(Vec3(1.0, 1.5, 1.10), Vec3(1, 0, 0), 0, 10).temperature, 30.0, 1e-4);
  const RayHit torso = s.intersect(Vec3(1.0, 1.5, 1.10), Vec3(1, 0, 0), 0, 10);
  EXPECT_EQ(s.mesh().source[torso.triangle], 0);
  // The painted patch on the wall, and the wall beside it unchanged.
  const RayHit hot = s.intersect(Vec3(1.0, 1.0, 1.0), Vec3(0, -1, 0), 0, 10);
  EXPECT_NEAR(hot.temperature, 55.0, 1e-4);
  EXPECT_EQ(s.mesh().source[hot.triangle], 1);
  const RayHit wall = s.intersect(Vec3(2.0, 1.0, 1.0), Vec3(0, -1, 0), 0, 10);
  EXPECT_NEAR(wall.temperature, 10.0 + 5.0 * 2.0, 1e-3);
  EXPECT_EQ(s.mesh().source[wall.triangle], -1);
}

// intersectMany (packets of 16 rays) gives each ray the hit of Scene::intersect (one ray at a
// time) to the last bits of the float, and no hit where it has none. Random rays
// from points of the office, in a count that leaves a partial packet and chunk, with one
// thread and two.
TEST(Scene, PacketsGiveTheSingleRayHits) {
  const Scene s(makeOffice(0.1).mesh);
  Rng rng(5);
  const int n = 5120 + 37;
  std::vector<Vec3> dirs(n);
  const int saved = omp_get_max_threads();
  for (const int threads : {1, 2}) {
    omp_set_num_threads(threads);
    for (const Vec3& o : {Vec3(1.0, 1.0, 1.2), Vec3(3.0, 2.5, 0.4), Vec3(5.5, 4.5, 2.5)}) {
      for (Vec3& d : dirs)
        d = Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5).normalized();
      std::vector<float> distance(n), temperature(n);
      s.intersectMany(o, dirs.data(), n, 0.05, 4.0, distance.data(), temperature.data());
      int hits = 0;
      for (int k = 0; k < n; ++k) {
        const RayHit h = s.intersect(o, dirs[k], 0.05, 4.0);
        ASSERT_EQ(h.hit, !std::isnan(distance[k])) << k;
        if (!h.hit) continue;
        ++hits;
        // Embree's 16-wide kernel rounds the distance and the barycentric u, v of a few rays
        // differently in the last bits of the float.
        ASSERT_NEAR(h.distance, distance[k], 1e-6 * h.distance) << k;
        ASSERT_NEAR(h.temperature, temperature[k], 1e-5f * std::abs(h.temperature)) << k;
      }
      EXPECT_GT(hits, n / 2);  // most rays reach a surface within 4 m in the office
      EXPECT_LT(hits, n);      // and some do not (the range cut)
    }
  }
  omp_set_num_threads(saved);
}

TEST(Office, DeterministicAndComplete) {
  const OfficeScene a = makeOffice(0.1), b = makeOffice(0.1);
  ASSERT_EQ(a.mesh.numTriangles(), b.mesh.numTriangles());
  EXPECT_EQ(a.mesh.vertices, b.mesh.vertices);
  EXPECT_EQ(a.mesh.temperature, b.mesh.temperature);
  ASSERT_GE(a.sources.size(), 3u);
  const Scene s(a.mesh);
  // The lying person is on the floor at body temperature, seen from above.
  const Vec3 victim = a.sources[1].position;
  const Vec3 torso = victim + Eigen::AngleAxisd(a.sources[1].yaw_deg * kDegToRad, Vec3::UnitZ()) *
                                  Vec3(1.16, 0, 0);
  const RayHit h = s.intersect(torso + Vec3(0, 0, 2.0), Vec3(0, 0, -1), 0, 5);
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.point.z(), 0.24, 1e-3);
  EXPECT_NEAR(h.temperature, a.sources[1].clothed_temperature, 1e-4);
  // Room bounds: 6 x 5 x 2.8 m.
  EXPECT_NEAR((s.boundsMax() - Vec3(6, 5, 2.8)).norm(), 0.0, 1e-5);
}

TEST(Office, BundledSceneFileMatchesTheGenerator) {
  // The whole file, byte for byte (written by the same writer), and the labels beside it.
  const fs::path dir = tempDir("office_bundled");
  const OfficeScene generated = makeOffice();
  writeMeshPly((dir / "office.ply").string(), generated.mesh, true);
  writeHeatSources((dir / "office.sources.yaml").string(), generated.sources);
  const auto bytes = [](const fs::path& path) { return test::readBytes(path); };
  const std::string scenes = std::string(MMX_SOURCE_DIR) + "/scenes/";
  EXPECT_TRUE(bytes(scenes + "office.ply") == bytes(dir / "office.ply"))
      << "scenes/office.ply is stale: regenerate it with build/apps/make_scene";
  EXPECT_EQ(bytes(scenes + "office.sources.yaml"), bytes(dir / "office.sources.yaml"))
      << "scenes/office.sources.yaml is stale: regenerate it with build/apps/make_scene";
}

}  // namespace
}  // namespace mmx

namespace mmx {
namespace {

TEST(Scene, EllipsoidContactIsExact) {
  MeshBuilder b(0.25);
  b.box(poseFromXyzYaw(Vec3(2.0, 1.5, 1.25), 0.0), Vec3(4.0, 3.0, 2.5), constantTemperature(20.0f),
        0x3F, true);
  const Scene s(b.take());
  const Vec3 axes(0.34, 0.34, 0.1);
  // 0.11 m above the floor: clear vertically; 0.09 m: touching.
  EXPECT_FALSE(s.touchesEllipsoid(Vec3(2.0, 1.5, 0.11), axes));
  EXPECT_TRUE(s.touchesEllipsoid(Vec3(2.0, 1.5, 0.09), axes));
  // 0.35 m from the wall x = 0: clear; 0.33 m: touching.
  EXPECT_FALSE(s.touchesEllipsoid(Vec3(0.35, 1.5, 1.0), axes));
  EXPECT_TRUE(s.touchesEllipsoid(Vec3(0.33, 1.5, 1.0), axes));
  // Between the axes: 0.1 m above the floor and 0.2 m tilted out, the ellipsoid's own shape
  // decides (a point of the floor at horizontal distance r is inside iff r^2/a^2 + h^2/b^2 < 1).
  EXPECT_FALSE(s.touchesEllipsoid(Vec3(2.0, 1.5, 0.1001), axes));
  EXPECT_TRUE(s.touchesEllipsoid(Vec3(2.0, 1.5, 0.0999), axes));
}

}  // namespace
}  // namespace mmx

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>

namespace mmx {
namespace {

// glTF 2 and COLLADA: the box room written by assimp's own exporters, read back as scenes.
TEST(SceneFiles, GltfAndColladaGiveTheSameHitsAsPly) {
  const fs::path dir = tempDir("gltf_collada");
  const TriangleMesh room = boxRoom();
  writeMeshPly((dir / "room.ply").string(), room, true);
  Assimp::Importer importer;
  const aiScene* s = importer.ReadFile((dir / "room.ply").string(), aiProcess_Triangulate);
  ASSERT_NE(s, nullptr);
  Assimp::Exporter exporter;
  ASSERT_EQ(exporter.Export(s, "gltf2", (dir / "room.gltf").string()), AI_SUCCESS)
      << exporter.GetErrorString();
  ASSERT_EQ(exporter.Export(s, "collada", (dir / "room.dae").string()), AI_SUCCESS)
      << exporter.GetErrorString();
  SceneConfig ply;
  ply.mesh = (dir / "room.ply").string();
  const auto reference = fan(loadScene(ply));
  for (const char* f : {"room.gltf", "room.dae"}) {
    SceneConfig c;
    c.mesh = (dir / f).string();
    std::vector<std::string> warnings;
    const auto hits = fan(loadScene(c, ".", &warnings));
    for (std::size_t i = 0; i < hits.size(); ++i) {
      ASSERT_TRUE(hits[i].hit) << f;
      EXPECT_NEAR(hits[i].distance, reference[i].distance, 1e-5) << f << " ray " << i;
    }
    // Both formats keep vertex colours: the same temperatures.
    EXPECT_TRUE(warnings.empty()) << f << ": " << warnings.front();
    for (std::size_t i = 0; i < hits.size(); ++i)
      EXPECT_NEAR(hits[i].temperature, reference[i].temperature, 1e-3) << f;
  }
}

}  // namespace
}  // namespace mmx
