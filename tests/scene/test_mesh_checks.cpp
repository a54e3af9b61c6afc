// Corrupt meshes are refused before assimp sees them or right after (issue 13, class 9):
// truncated PLY bodies at every cut, non-finite vertices in every coordinate and format, an
// OBJ whose material library is missing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/temp_dir.hpp"
#include "mmx/scene/scene.hpp"

namespace mmx {
namespace {

namespace fs = std::filesystem;

fs::path tempDir(const std::string& name) { return mmx::test::tempDir("mesh_checks/" + name); }

// Two triangles of a floor 4 x 3 m with a vertex colour.
const float kVertices[4][3] = {{0, 0, 0}, {4, 0, 0}, {0, 3, 0}, {4, 3, 1}};
const int kFaces[2][3] = {{0, 1, 2}, {1, 3, 2}};

std::string plyHeader(const std::string& format) {
  return "ply\nformat " + format +
         " 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
         "property uchar red\nelement face 2\nproperty list uchar int vertex_indices\n"
         "end_header\n";
}

std::string asciiPly(int bad_vertex = -1, int bad_axis = 0, const char* bad = "nan") {
  std::ostringstream s;
  s << plyHeader("ascii");
  for (int i = 0; i < 4; ++i) {
    for (int a = 0; a < 3; ++a) {
      if (i == bad_vertex && a == bad_axis)
        s << bad << " ";
      else
        s << kVertices[i][a] << " ";
    }
    s << "30\n";
  }
  for (const auto& f : kFaces) s << "3 " << f[0] << " " << f[1] << " " << f[2] << "\n";
  return s.str();
}

std::string binaryPly(int bad_vertex = -1, int bad_axis = 0, float bad = NAN) {
  std::string s = plyHeader("binary_little_endian");
  for (int i = 0; i < 4; ++i) {
    for (int a = 0; a < 3; ++a) {
      const float v = i == bad_vertex && a == bad_axis ? bad : kVertices[i][a];
      s.append(reinterpret_cast<const char*>(&v), 4);
    }
    s.push_back(static_cast<char>(30));
  }
  for (const auto& f : kFaces) {
    s.push_back(3);
    s.append(reinterpret_cast<const char*>(f), 12);
  }
  return s;
}

std::string obj(int bad_vertex = -1, int bad_axis = 0, const char* bad = "nan") {
  std::ostringstream s;
  for (int i = 0; i < 4; ++i) {
    s << "v";
    for (int a = 0; a < 3; ++a) {
      if (i == bad_vertex && a == bad_axis)
        s << " " << bad;
      else
        s << " " << kVertices[i][a];
    }
    s << "\n";
  }
  for (const auto& f : kFaces) s << "f " << f[0] + 1 << " " << f[1] + 1 << " " << f[2] + 1 << "\n";
  return s.str();
}

std::string write(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
  return p.string();
}

// Loads the file; returns the SceneError's message, or "" if it loaded.
std::string loadError(const std::string& file, std::vector<std::string>* warnings = nullptr) {
  SceneConfig c;
  c.mesh = file;
  try {
    loadScene(c, ".", warnings);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

TEST(MeshChecks, IntactFilesLoad) {
  const fs::path dir = tempDir("intact");
  EXPECT_EQ(loadError(write(dir / "a.ply", asciiPly())), "");
  EXPECT_EQ(loadError(write(dir / "b.ply", binaryPly())), "");
  EXPECT_EQ(loadError(write(dir / "c.obj", obj())), "");
}

// Every cut of the body, ASCII and binary: refused with the file named, never a crash.
class TruncatedPly : public ::testing::TestWithParam<bool> {};

TEST_P(TruncatedPly, EveryCutOfTheBodyIsRefused) {
  const bool ascii = GetParam();
  const std::string full = ascii ? asciiPly() : binaryPly();
  const std::size_t body = plyHeader(ascii ? "ascii" : "binary_little_endian").size();
  const fs::path dir = tempDir(ascii ? "cut_ascii" : "cut_binary");
  // The last line's digits may be cut short into another valid index: stop before it.
  const std::size_t last = ascii ? full.rfind('\n', full.size() - 2) + 3 : full.size();
  for (std::size_t cut = body; cut < last; ++cut) {
    const std::string f = write(dir / ("cut" + std::to_string(cut) + ".ply"), full.substr(0, cut));
    const std::string e = loadError(f);
    EXPECT_NE(e.find(f), std::string::npos) << "cut at " << cut << ": " << e;
    EXPECT_TRUE(e.find("truncated") != std::string::npos || e.find("corrupt") != std::string::npos)
        << "cut at " << cut << ": " << e;
  }
}

INSTANTIATE_TEST_SUITE_P(AsciiAndBinary, TruncatedPly, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "ascii" : "binary"; });

// Every coordinate of every vertex, NaN and both infinities, in each format.
struct NonFiniteVertex {
  std::string format;  // ascii, binary, obj
  int vertex;
  int axis;
  int value;  // 0 nan, 1 inf, 2 -inf
};

std::vector<NonFiniteVertex> nonFiniteVertices() {
  std::vector<NonFiniteVertex> out;
  for (const char* f : {"ascii", "binary", "obj"})
    for (int v = 0; v < 4; ++v)
      for (int a = 0; a < 3; ++a)
        for (int k = 0; k < 3; ++k) out.push_back({f, v, a, k});
  return out;
}

void PrintTo(const NonFiniteVertex& c, std::ostream* os) {
  *os << c.format << " vertex " << c.vertex << " axis " << c.axis << " value " << c.value;
}

class NonFiniteVertices : public ::testing::TestWithParam<NonFiniteVertex> {};

TEST_P(NonFiniteVertices, AreACorruptMesh) {
  const NonFiniteVertex& c = GetParam();
  const char* text[] = {"nan", "inf", "-inf"};
  const float value[] = {NAN, INFINITY, -INFINITY};
  const fs::path dir = tempDir("nonfinite");
  const std::string name = c.format + std::to_string(c.vertex) + std::to_string(c.axis) +
                           std::to_string(c.value) + (c.format == "obj" ? ".obj" : ".ply");
  std::string bytes;
  if (c.format == "ascii") bytes = asciiPly(c.vertex, c.axis, text[c.value]);
  if (c.format == "binary") bytes = binaryPly(c.vertex, c.axis, value[c.value]);
  if (c.format == "obj") bytes = obj(c.vertex, c.axis, text[c.value]);
  const std::string f = write(dir / name, bytes);
  const std::string e = loadError(f);
  EXPECT_NE(e.find(f), std::string::npos) << e;
  EXPECT_NE(e.find("corrupt"), std::string::npos) << e;
  EXPECT_NE(e.find("finite"), std::string::npos) << e;
}

INSTANTIATE_TEST_SUITE_P(EveryCoordinate, NonFiniteVertices,
                         ::testing::ValuesIn(nonFiniteVertices()), [](const auto& info) {
                           const auto& p = info.param;
                           return p.format + "_v" + std::to_string(p.vertex) + "_a" +
                                  std::to_string(p.axis) + "_" +
                                  (p.value == 0   ? "nan"
                                   : p.value == 1 ? "inf"
                                                  : "minf");
                         });

TEST(MeshChecks, ObjWithoutItsMaterialLibraryIsAmbientWithAWarning) {
  const fs::path dir = tempDir("nomtl");
  const std::string f = write(dir / "room.obj", "mtllib gone.mtl\nusemtl warm\n" + obj());
  SceneConfig c;
  c.mesh = f;
  c.temperature.ambient = 21.5;
  std::vector<std::string> warnings;
  const Scene s = loadScene(c, ".", &warnings);
  bool named = false;
  for (const auto& w : warnings) named |= w.find("gone.mtl") != std::string::npos;
  EXPECT_TRUE(named) << "no warning names gone.mtl";
  // Not assimp's default grey (0.6 -> red byte 153 -> 153 degC).
  EXPECT_FLOAT_EQ(s.intersect(Vec3(1, 1, 2), Vec3(0, 0, -1), 0, 5).temperature, 21.5f);

  // A usemtl of a material the (readable) library does not define: the same.
  write(dir / "other.mtl", "newmtl cold\nKd 0.1 0 0\n");
  const std::string g = write(dir / "room2.obj", "mtllib other.mtl\nusemtl warm\n" + obj());
  c.mesh = g;
  warnings.clear();
  const Scene t = loadScene(c, ".", &warnings);
  named = false;
  for (const auto& w : warnings) named |= w.find("'warm'") != std::string::npos;
  EXPECT_TRUE(named);
  EXPECT_FLOAT_EQ(t.intersect(Vec3(1, 1, 2), Vec3(0, 0, -1), 0, 5).temperature, 21.5f);
}

TEST(MeshChecks, HeaderCountsBeyondTheBodyAreRefused) {
  const fs::path dir = tempDir("counts");
  std::string huge = binaryPly();
  huge.replace(huge.find("vertex 4"), 8, "vertex 4000000000000");
  EXPECT_NE(loadError(write(dir / "huge.ply", huge)).find("truncated"), std::string::npos);
  std::string empty_element = asciiPly();
  empty_element.replace(empty_element.find("end_header"), 10,
                        "element nothing 99999999999\nend_header");
  EXPECT_NE(loadError(write(dir / "noprops.ply", empty_element)).find("unsupported PLY element"),
            std::string::npos);
}

TEST(MeshChecks, OnlyOneVertexAndOneFaceElementAreRead) {
  // assimp 5.2 crashed on an element other than vertex and face before the vertices (found
  // by fuzzing; tests/fuzz/corpus/mesh/regression-ply-unknown-element).
  const fs::path dir = tempDir("elements");
  std::string extra = asciiPly();
  extra.replace(extra.find("element vertex"), 14,
                "element vortex 2\nproperty float x0\nelement vertex");
  EXPECT_NE(loadError(write(dir / "extra.ply", extra)).find("unsupported PLY element 'vortex'"),
            std::string::npos);
  std::string twice = asciiPly();
  twice.replace(twice.find("end_header"), 10,
                "element face 0\nproperty list uchar int vertex_indices\nend_header");
  EXPECT_NE(loadError(write(dir / "twice.ply", twice)).find("given twice"), std::string::npos);
  EXPECT_EQ(loadError(write(dir / "plain.ply", asciiPly())), "");
}

}  // namespace
}  // namespace mmx
