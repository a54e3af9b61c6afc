// Corrupt meshes are refused before assimp sees them or right after (issue 13, class 9):
// truncated PLY bodies at every cut, non-finite vertices in every coordinate and format, an
// OBJ whose material library is missing.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <set>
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
  huge.replace(huge.find("vertex 4"), 8, "vertex 400000000");
  EXPECT_NE(loadError(write(dir / "huge.ply", huge)).find("truncated"), std::string::npos);
  // Beyond what assimp can count (it would wrap the number to 32 bits).
  std::string beyond = binaryPly();
  beyond.replace(beyond.find("vertex 4"), 8, "vertex 4000000000000");
  EXPECT_NE(loadError(write(dir / "beyond.ply", beyond)).find("more than 2147483647"),
            std::string::npos);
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

// A binary big-endian PLY whose body assimp's reader parses into faces without indices (and
// points), where checkPlyStructure reads valid triangles: assimp's post-processing aborted on
// it (found by fuzz_mesh; tests/fuzz/corpus/mesh/regression-ply-binary-body-read-as-empty-faces).
TEST(MeshChecks, FacesWithoutIndicesAreACorruptMesh) {
  const std::string f = std::string(MMX_SOURCE_DIR) +
                        "/tests/fuzz/corpus/mesh/regression-ply-binary-body-read-as-empty-faces";
  const std::string e = loadError(f);
  EXPECT_NE(e.find(f), std::string::npos) << e;
  EXPECT_NE(e.find("corrupt mesh: face 0 of mesh 0 has no vertex indices"), std::string::npos) << e;
}

// Expects the load of `bytes` (written to dir/name) to fail with a message naming the file,
// saying "corrupt" (or "unsupported"/"truncated") and holding `what`.
void expectRefused(const fs::path& dir, const std::string& name, const std::string& bytes,
                   const std::string& what) {
  const std::string f = write(dir / name, bytes);
  const std::string e = loadError(f);
  EXPECT_NE(e.find(f), std::string::npos) << name << ": " << e;
  EXPECT_TRUE(e.find("corrupt") != std::string::npos ||
              e.find("unsupported") != std::string::npos ||
              e.find("truncated") != std::string::npos)
      << name << ": " << e;
  EXPECT_NE(e.find(what), std::string::npos) << name << ": " << e;
}

// The ASCII PLY with its first face line replaced by `face`.
std::string asciiWithFace(const std::string& face) {
  std::string s = asciiPly();
  const std::size_t at = s.find("3 0 1 2\n");
  return s.replace(at, 8, face + "\n");
}

// Class: ASCII tokens the check and assimp read differently. assimp reads "0x3" as 0 (then
// a face of 0 vertices trips an ai_assert in its triangulation: found by fuzzing,
// tests/fuzz/corpus/mesh/regression-ply-ascii-hex-list-count), "3.0" as 3 followed by a
// stray ".0", "+3" as 0 for unsigned types, "1e1" as 1.
TEST(MeshChecks, AsciiTokensMustBeWellFormedNumbersOfTheirType) {
  const fs::path dir = tempDir("tokens");
  expectRefused(dir, "hex.ply", asciiWithFace("0x3 0 1 2"), "'0x3', expected an integer (uint8)");
  expectRefused(dir, "realcount.ply", asciiWithFace("3.0 0 1 2"), "expected an integer");
  expectRefused(dir, "plus.ply", asciiWithFace("+3 0 1 2"), "expected an integer");
  expectRefused(dir, "exp.ply", asciiWithFace("1e1 0 1 2"), "expected an integer");
  expectRefused(dir, "realindex.ply", asciiWithFace("3 0 1 2.0"), "expected an integer (int32)");
  expectRefused(dir, "negindex.ply", asciiWithFace("3 0 1 -1"), "uses vertex -1 of 4");
  std::string wide = asciiPly();
  wide.replace(wide.find(" 30\n"), 4, " 256\n");  // red is a uchar
  expectRefused(dir, "wide.ply", wide, "within the range of uint8");
  std::string hexreal = asciiPly();
  hexreal.replace(hexreal.find("\n4 0 0"), 6, "\n0x4 0 0");
  expectRefused(dir, "hexreal.ply", hexreal, "expected a decimal number");
  // 1e39 is finite as a double but not as the float property it is.
  std::string big = asciiPly();
  big.replace(big.find("\n4 0 0"), 6, "\n1e39 0 0");
  expectRefused(dir, "floatrange.ply", big, "within the range of float");
  EXPECT_EQ(loadError(write(dir / "fine.ply", asciiWithFace("3   0\t1 2  "))), "");
}

// Class: ASCII rows that are not one per line (assimp parses a PLY row per line and skips a
// short one, reading values it never filled), and text after the last row.
TEST(MeshChecks, AsciiRowsAreOnePerLineWithNothingAfterTheLast) {
  const fs::path dir = tempDir("rows");
  std::string joined = asciiPly();
  joined.replace(joined.find(" 30\n4 0 0 30"), 12, " 30 4 0 0 30");
  expectRefused(dir, "joined.ply", joined, "after the last property (one row per line)");
  expectRefused(dir, "split.ply", asciiWithFace("3 0 1\n2"), "the line ends before property");
  expectRefused(dir, "trailing.ply", asciiPly() + "3 0 1 2\n", "text after the last row");
  expectRefused(dir, "blank.ply", asciiWithFace("\n3 0 1 2"), "the line ends before property");
  expectRefused(dir, "nul.ply", asciiWithFace(std::string("3 0 1 2\0", 8)), "not text");
  EXPECT_EQ(loadError(write(dir / "crlf.ply",
                            [] {
                              std::string s = asciiPly(), out;
                              for (char c : s)
                                out += c == '\n' ? std::string("\r\n") : std::string(1, c);
                              return out;
                            }())),
            "");
  EXPECT_EQ(loadError(write(dir / "spaces.ply", asciiPly() + "\n  \n")), "");
}

// Class: binary bytes after the last face (garbage assimp would not notice, or a body of a
// different layout than the header says).
TEST(MeshChecks, BinaryBodyEndsWithTheLastRow) {
  const fs::path dir = tempDir("binary_end");
  expectRefused(dir, "extra.ply", binaryPly() + "x", "1 bytes after the last row");
  std::string crlf = binaryPly();
  crlf.replace(crlf.find("end_header\n"), 11, "end_header\r\n");
  expectRefused(dir, "crlf.ply", crlf, "CR LF");
}

// Class: face and vertex lists assimp mishandles: a face list other than the indices
// (assimp indexes the face's vertices by a texcoord list's length: out of bounds; found by
// reading its loader, tests/fuzz/corpus/mesh/regression-ply-face-texcoord-list), lists in
// the vertex element, index lists of reals, faces beyond kMaxFaceVertices (assimp's
// triangulation is quadratic in the face size).
TEST(MeshChecks, OnlyTheFaceIndexListIsAList) {
  const fs::path dir = tempDir("lists");
  std::string tex = asciiPly();
  tex.replace(tex.find("end_header"), 10, "property list uchar float texcoord\nend_header");
  expectRefused(dir, "texcoord.ply", tex, "list property 'texcoord' in element 'face'");
  std::string vlist = asciiPly();
  vlist.replace(vlist.find("property uchar red"), 18, "property list uchar uchar red");
  expectRefused(dir, "vlist.ply", vlist, "list property 'red' in element 'vertex'");
  std::string real = asciiPly();
  real.replace(real.find("list uchar int"), 14, "list uchar float");
  expectRefused(dir, "realidx.ply", real, "expected an integer type");
  std::string realcount = asciiPly();
  realcount.replace(realcount.find("list uchar int"), 14, "list float int");
  expectRefused(dir, "realcount.ply", realcount, "expected 'property list <integer type>");
  std::ostringstream huge;
  huge << "300";
  for (int i = 0; i < 300; ++i) huge << " " << i % 4;
  std::string big = asciiPly();
  big.replace(big.find("list uchar int"), 14, "list ushort int");
  big.replace(big.find("3 0 1 2\n"), 8, huge.str() + "\n");
  expectRefused(dir, "bigface.ply", big, "a face of 300 vertices, expected 3 to 256");
  std::string two = asciiWithFace("2 0 1");
  expectRefused(dir, "twoface.ply", two, "a face of 2 vertices");
}

// Class: a header assimp reads differently from the check: PLY in capitals (assimp takes it
// for a PLY, the check did not), a .ply that is not a PLY, a missing format version, no x.
TEST(MeshChecks, EveryFileAssimpReadsAsPlyIsChecked) {
  const fs::path dir = tempDir("header");
  std::string upper = asciiPly();
  upper.replace(0, 3, "PLY");
  expectRefused(dir, "upper.ply", upper, "expected 'ply'");
  expectRefused(dir, "upper.dat", upper, "expected 'ply'");
  expectRefused(dir, "notply.ply", obj(), "expected 'ply'");
  std::string version = asciiPly();
  version.replace(version.find(" 1.0"), 4, "");
  expectRefused(dir, "version.ply", version, "expected 'format ascii|binary_little_endian");
  std::string nox = asciiPly();
  nox.replace(nox.find("property float x\n"), 17, "property float w\n");
  expectRefused(dir, "nox.ply", nox, "no property 'x'");
  std::string faceFirst =
      "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\n"
      "element vertex 0\nproperty float x\nend_header\n";
  expectRefused(dir, "facefirst.ply", faceFirst, "out of order");
}

// Class: OBJ vertex lines assimp counts differently: it skips a 'v' of 5 or 7 values
// silently (every later index then points elsewhere), divides by w (0: inf).
TEST(MeshChecks, ObjVerticesAreCountedAsAssimpCountsThem) {
  const fs::path dir = tempDir("obj_counts");
  expectRefused(dir, "five.obj", "v 0 0 0 1 1\n" + obj(), "'v' with 5 values, expected 3, 4 or 6");
  expectRefused(dir, "seven.obj", "v 0 0 0 1 1 1 1\n" + obj(), "'v' with 7 values");
  expectRefused(dir, "w0.obj", "v 1 0 0 0\n" + obj(), "x/w is not finite");
  expectRefused(dir, "vt1.obj", "vt 0.5\n" + obj(), "'vt' with 1 values, expected 2 or 3");
  expectRefused(dir, "hex.obj", "v 0x1 0 0\n" + obj(), "'0x1' is not finite");
  expectRefused(dir, "big.obj", "v 1e39 0 0\n" + obj(), "'1e39' is not finite");
  std::string f = obj() + "f";
  for (int i = 0; i < 300; ++i) f += " " + std::to_string(1 + i % 4);
  expectRefused(dir, "bigface.obj", f + "\n", "of 300 vertices (at most 256)");
  // assimp ends a line at a CR: what follows one inside a line is a statement to it.
  expectRefused(dir, "cr.obj", "# note\rmtllib m.mtl\n" + obj(), "not a text line");
  write(dir / "cr.mtl", "newmtl a\rKd 0 0 nan\n");
  expectRefused(dir, "crmtl.obj", "mtllib cr.mtl\n" + obj(), "cr.mtl:1: corrupt MTL");
  EXPECT_EQ(loadError(write(dir / "crlf.obj", "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\n")), "");
  EXPECT_EQ(loadError(write(dir / "w.obj", "v 2 0 0 2\n" + obj())), "");
}

// Class: material libraries assimp opens other than the check read: a named pipe (assimp
// blocked opening it: a hang), and assimp's fallback <name>.mtl when the named one is
// missing (read unchecked before).
TEST(MeshChecks, MaterialLibrariesAreTheFilesAssimpReads) {
  const fs::path dir = tempDir("mtl_files");
  ASSERT_EQ(::mkfifo((dir / "pipe.mtl").c_str(), 0600), 0);
  std::vector<std::string> warnings;
  EXPECT_EQ(loadError(write(dir / "piped.obj", "mtllib pipe.mtl\n" + obj()), &warnings), "");
  bool named = false;
  for (const auto& w : warnings) named |= w.find("pipe.mtl") != std::string::npos;
  EXPECT_TRUE(named);
  write(dir / "room.mtl", "newmtl warm\nKd nan 0 0\n");
  expectRefused(dir, "room.obj", "mtllib gone.mtl\nusemtl warm\n" + obj(),
                "room.mtl:2: corrupt MTL");
  write(dir / "room.mtl", "newmtl warm\nKd 0.2 0 0\n");
  warnings.clear();
  SceneConfig c;
  c.mesh = (dir / "room.obj").string();
  const Scene s = loadScene(c, ".", &warnings);
  named = false;
  for (const auto& w : warnings) named |= w.find("room.mtl instead") != std::string::npos;
  EXPECT_TRUE(named);
  // The fallback's colour is used, as assimp reads it: red byte 51 -> 51 degC.
  EXPECT_FLOAT_EQ(s.intersect(Vec3(1, 1, 2), Vec3(0, 0, -1), 0, 5).temperature, 51.0f);
}

// The checks let the real scenes through unchanged: every triangle of the loaded mesh has
// exactly the positions and colours the file gives its face (read here independently of
// assimp), in the file's order. The Replica scan is checked where it is (MMX_REPLICA_PLY, or
// /work/shared/scenes/replica_office0.ply), skipped if absent.
TEST(MeshChecks, BundledScenesKeepTheFilesPositionsAndColours) {
  std::vector<std::string> files = {std::string(MMX_SOURCE_DIR) + "/scenes/office.ply",
                                    std::string(MMX_SOURCE_DIR) + "/scenes/building.ply"};
  const char* replica = std::getenv("MMX_REPLICA_PLY");
  const std::string scan = replica ? replica : "/work/shared/scenes/replica_office0.ply";
  if (fs::exists(scan)) files.push_back(scan);
  for (const std::string& file : files) {
    std::ifstream in(file, std::ios::binary);
    std::string line;
    std::size_t nv = 0, nf = 0, props = 0;
    while (std::getline(in, line) && line != "end_header") {
      std::istringstream ls(line);
      std::string word, name;
      ls >> word >> name;
      if (word == "element")
        (name == "vertex" ? nv : nf) = std::stoul(line.substr(line.rfind(' ')));
      if (word == "property" && nf == 0) ++props;  // float x y z, then uchar colours
    }
    ASSERT_GE(props, 6u) << file;
    const std::size_t row = 12 + (props - 3);
    std::vector<char> body((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_GE(body.size(), nv * row) << file;
    SceneConfig c;
    c.mesh = file;
    const TriangleMesh m = loadMesh(c, ".", nullptr, nullptr);
    ASSERT_EQ(m.numTriangles(), nf) << file;
    // Colours by position: assimp's JoinIdenticalVertices (5.2) merges vertices of one
    // position whatever their colours, keeping the first one's (an open issue of the loader,
    // not of the checks); a corner's colour must be one the file gives that position.
    std::map<std::array<float, 3>, std::set<std::array<std::uint8_t, 3>>> colours;
    for (std::size_t v = 0; v < nv; ++v) {
      std::array<float, 3> p;
      std::memcpy(p.data(), &body[v * row], 12);
      const auto* c = reinterpret_cast<const std::uint8_t*>(&body[v * row + 12]);
      colours[p].insert({c[0], c[1], c[2]});
    }
    std::size_t pos = nv * row;
    std::size_t mismatches = 0, merged = 0;
    for (std::size_t f = 0; f < nf; ++f) {
      ASSERT_EQ(body[pos], 3) << file << " face " << f;
      for (int k = 0; k < 3; ++k) {
        std::int32_t i;
        std::memcpy(&i, &body[pos + 1 + 4 * k], 4);
        float xyz[3];
        std::memcpy(xyz, &body[static_cast<std::size_t>(i) * row], 12);
        const auto* rgb = reinterpret_cast<const std::uint8_t*>(&body[i * row + 12]);
        const std::uint32_t j = m.indices[3 * f + k];
        mismatches += m.vertices[j] != Vec3f(xyz[0], xyz[1], xyz[2]) ||
                      !colours[{xyz[0], xyz[1], xyz[2]}].count(m.rgb[j]);
        merged += m.rgb[j] != std::array<std::uint8_t, 3>{rgb[0], rgb[1], rgb[2]};
      }
      pos += 13;
    }
    EXPECT_EQ(mismatches, 0u) << file;
    std::cout << file << ": " << nf << " faces, " << merged
              << " corners with the colour of another vertex at their position\n";
  }
}

// Class: MTL statements assimp writes into a material that does not exist yet (before the
// first newmtl: a SEGV inside assimp, found by fuzzing,
// tests/fuzz/corpus/mesh/regression-mtl-map-before-newmtl), and words assimp takes for
// another statement by their first letters; texture options without their values (assimp
// skips that many tokens, past the line's end).
TEST(MeshChecks, MtlStatementsAreThoseAssimpReadsInsideAMaterial) {
  const fs::path dir = tempDir("mtl_statements");
  const auto withMtl = [&](const std::string& name, const std::string& mtl) {
    write(dir / (name + ".mtl"), mtl);
    return "mtllib " + name + ".mtl\nusemtl a\n" + obj();
  };
  expectRefused(dir, "before.obj", withMtl("before", "map_emissive 0\nnewmtl a\n"),
                "before.mtl:1: corrupt MTL");
  expectRefused(dir, "before2.obj", withMtl("before2", "Kd 1 0 0\nnewmtl a\n"),
                "'Kd' before the first newmtl");
  expectRefused(dir, "aniso.obj", withMtl("aniso", "aniso 1\n"), "before the first newmtl");
  expectRefused(dir, "unknown.obj", withMtl("unknown", "newmtl a\nKdx 1 0 0\n"),
                "unknown statement 'Kdx'");
  expectRefused(dir, "misspelt.obj", withMtl("misspelt", "nawmtl a\nKd 1 0 0\n"),
                "unknown statement 'nawmtl'");
  expectRefused(dir, "mapv.obj", withMtl("mapv", "newmtl a\nmap_v 0 3 2\n"),
                "unknown statement 'map_v'");
  expectRefused(dir, "option.obj", withMtl("option", "newmtl a\nmap_Kd -o 1 1\n"),
                "texture option '-o' without its 3 value(s)");
  expectRefused(dir, "option2.obj", withMtl("option2", "newmtl a\nmap_Kd -x t.png\n"),
                "unknown texture option '-x'");
  expectRefused(dir, "two.obj", withMtl("two", "newmtl a\nKd 1 0\n"),
                "'Kd' with 2 values, expected 1 or 3");
  std::vector<std::string> warnings;
  EXPECT_EQ(loadError(write(dir / "fine.obj", withMtl("fine",
                                                      "# c\nnewmtl a\nKd 0.2 0 0\nNs 10\n"
                                                      "map_kd -s 1 1 1 -clamp on t.png\n")),
                      &warnings),
            "");
}

}  // namespace
}  // namespace mmx
