// Bad input never crashes, hangs, grabs memory or gives a complete run of nonsense (issue
// 13): one test per class of bad input, parameterised over the keys of that class as the
// visit() lists give them (config_keys.hpp), so that new keys are covered automatically.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "common/temp_dir.hpp"
#include "config_keys.hpp"
#include "mmx/experiment/config.hpp"
#include "mmx/experiment/resources.hpp"
#include "mmx/scene/mesh.hpp"
#include "mmx/scene/scene.hpp"

namespace mmx {
namespace {

namespace fs = std::filesystem;
using test::KeyInfo;

fs::path tempDir(const std::string& name) { return test::tempDir("robustness/" + name); }

std::string writeFile(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
  return p.string();
}

// A config with one heat source, so that the list items' keys can be set with --set.
const std::string& baseConfig() {
  static const std::string f =
      writeFile(tempDir("base") / "base.yaml",
                "scene:\n  heat_sources:\n    - {name: a, mode: label, position: [1, 1, 0]}\n");
  return f;
}

std::vector<std::string> problemsOf(const std::string& file, const std::vector<std::string>& sets) {
  std::vector<Override> o;
  for (const auto& s : sets) o.push_back(parseOverride(s));
  try {
    loadConfig(file, o);
  } catch (const ConfigError& e) {
    return e.problems();
  }
  return {};
}

// The one problem that names `key` and contains `what` (or a failure listing them all).
::testing::AssertionResult hasProblem(const std::vector<std::string>& problems,
                                      const std::string& key, const std::string& what) {
  // The key itself, or one entry of it (`key[1]`).
  for (const std::string& p : problems)
    if ((p.find("'" + key + "'") != std::string::npos ||
         p.find("'" + key + "[") != std::string::npos) &&
        p.find(what) != std::string::npos)
      return ::testing::AssertionSuccess();
  auto r = ::testing::AssertionFailure()
           << "no problem naming '" << key << "' with '" << what << "' among:";
  for (const std::string& p : problems) r << "\n  " << p;
  return r;
}

template <class T>
std::string nameOf(const ::testing::TestParamInfo<T>& info) {
  return test::testName(info.param.name);
}

// --- Classes 1 and 5: every real number (scalars, each entry of Vec3s and lists) is finite.

struct ValueCase {
  std::string name;
  std::string set;       // KEY=VALUE
  std::string key;       // as the problem names it
  std::string expected;  // fragment of the message
};

std::vector<ValueCase> nonFiniteCases() {
  std::vector<ValueCase> out;
  for (const KeyInfo& k : test::configKeys().keys) {
    const std::string set = test::setPath(k.path), key = test::problemPath(k.path);
    if (k.kind == KeyInfo::Kind::kReal) {
      for (const char* v : {".nan", ".inf", "-.inf"})
        out.push_back({k.path + "_" + (v + 1), set + "=" + v, key, "finite"});
    } else if (k.kind == KeyInfo::Kind::kVec3) {
      for (int i = 0; i < 3; ++i) {
        std::string v = "[0.5, 0.5, 0.5]";
        v.replace(1 + 5 * static_cast<std::size_t>(i), 3, i == 1 ? "inf" : "nan");
        v.insert(1 + 5 * static_cast<std::size_t>(i), ".");
        out.push_back({k.path + "_" + std::to_string(i), set + "=" + v,
                       key + "[" + std::to_string(i) + "]", "finite"});
      }
    } else if (k.kind == KeyInfo::Kind::kList && !k.in_list &&
               k.path.find("heat_sources") == std::string::npos) {
      out.push_back({k.path + "_1", set + "=[0, .nan]", key + "[1]", "finite"});
    }
  }
  return out;
}

void PrintTo(const ValueCase& c, std::ostream* os) { *os << c.set; }

class NonFinite : public ::testing::TestWithParam<ValueCase> {};

TEST_P(NonFinite, IsRefusedNamingTheKeyAndTheSet) {
  const ValueCase& c = GetParam();
  const auto p = problemsOf(baseConfig(), {c.set});
  EXPECT_TRUE(hasProblem(p, c.key, c.expected));
  EXPECT_TRUE(hasProblem(p, c.key, "--set " + c.set));
}

INSTANTIATE_TEST_SUITE_P(EveryRealKey, NonFinite, ::testing::ValuesIn(nonFiniteCases()),
                         nameOf<ValueCase>);

TEST(NonFinite, CoversEveryRealValuedKey) {
  // Guards the generator itself: every real scalar and vector key yields cases.
  std::set<std::string> covered;
  for (const ValueCase& c : nonFiniteCases()) covered.insert(c.set.substr(0, c.set.find('=')));
  for (const KeyInfo& k : test::configKeys().keys) {
    if (k.kind == KeyInfo::Kind::kReal || k.kind == KeyInfo::Kind::kVec3) {
      EXPECT_TRUE(covered.count(test::setPath(k.path))) << k.path;
    }
  }
  EXPECT_GT(covered.size(), 60u);
}

// --- Class 2: integers are range-checked in their own type, never wrapped.

std::vector<ValueCase> integerCases() {
  std::vector<ValueCase> out;
  for (const KeyInfo& k : test::configKeys().keys) {
    const std::string set = test::setPath(k.path), key = test::problemPath(k.path);
    if (k.kind == KeyInfo::Kind::kInt) {
      out.push_back({k.path + "_2pow32", set + "=4294967296", key, "expected an integer"});
      out.push_back({k.path + "_intmax1", set + "=2147483648", key, "expected an integer"});
      out.push_back({k.path + "_negative_wrap", set + "=-4294967295", key, "expected an integer"});
    } else if (k.kind == KeyInfo::Kind::kInt64) {
      out.push_back(
          {k.path + "_2pow64", set + "=18446744073709551617", key, "expected an integer"});
      out.push_back({k.path + "_real", set + "=1.5", key, "expected an integer"});
    }
  }
  return out;
}

class IntegerWrap : public ::testing::TestWithParam<ValueCase> {};

TEST_P(IntegerWrap, IsRefusedNotWrapped) {
  const ValueCase& c = GetParam();
  EXPECT_TRUE(hasProblem(problemsOf(baseConfig(), {c.set}), c.key, c.expected));
}

INSTANTIATE_TEST_SUITE_P(EveryIntegerKey, IntegerWrap, ::testing::ValuesIn(integerCases()),
                         nameOf<ValueCase>);

// --- Class 8: YAML that would be misread.

struct KeyCase {
  std::string name;
  KeyInfo key;
};

std::vector<KeyCase> allKeys() {
  std::vector<KeyCase> out;
  for (const KeyInfo& k : test::configKeys().keys)
    if (!k.in_list) out.push_back({k.path, k});
  return out;
}

// YAML setting `path` (dotted) to `value` `times` times in its section.
std::string nestedYaml(const std::string& path, const std::string& value, int times = 1,
                       const std::string& extra_key = "") {
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string part; std::getline(ss, part, '.');) parts.push_back(part);
  std::string y, indent;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    y += indent + parts[i] + ":\n";
    indent += "  ";
  }
  for (int t = 0; t < times; ++t) y += indent + parts.back() + ": " + value + "\n";
  if (!extra_key.empty()) y += indent + extra_key + ": 1\n";
  return y;
}

void PrintTo(const KeyCase& c, std::ostream* os) { *os << c.name; }

class DuplicateKey : public ::testing::TestWithParam<KeyCase> {};

TEST_P(DuplicateKey, IsRefusedWithBothPlaces) {
  const std::string& key = GetParam().key.path;
  const std::string f =
      writeFile(tempDir("duplicate") / (test::testName(key) + ".yaml"), nestedYaml(key, "1", 2));
  const auto p = problemsOf(f, {});
  EXPECT_TRUE(hasProblem(p, key, "given twice"));
  EXPECT_TRUE(hasProblem(p, key, f + ":"));
}

INSTANTIATE_TEST_SUITE_P(EveryKey, DuplicateKey, ::testing::ValuesIn(allKeys()), nameOf<KeyCase>);

// A problem in an included file is reported in that file, at its own line and column.
class IncludedProblem : public ::testing::TestWithParam<KeyCase> {};

TEST_P(IncludedProblem, IsBlamedOnTheIncludedFile) {
  const std::string& key = GetParam().key.path;
  const fs::path dir = tempDir("include") / test::testName(key);
  const std::string base = writeFile(dir / "base.yaml", "# base\n" + nestedYaml(key, "[[]]"));
  const std::string top = writeFile(dir / "top.yaml", "# top\ninclude: base.yaml\n");
  const auto p = problemsOf(top, {});
  // A list of a list is no valid value of any key; the line is the key's, after the comment.
  const int line = 1 + static_cast<int>(std::count(key.begin(), key.end(), '.')) + 1;
  EXPECT_TRUE(hasProblem(p, key, base + ":" + std::to_string(line) + ":"));
}

INSTANTIATE_TEST_SUITE_P(EveryKey, IncludedProblem, ::testing::ValuesIn(allKeys()),
                         nameOf<KeyCase>);

TEST(YamlMisread, SecondDocumentAndIncludedListAreRefused) {
  const fs::path dir = tempDir("documents");
  const std::string two = writeFile(dir / "two.yaml", "run:\n  seed: 1\n---\nrun:\n  seed: 2\n");
  auto p = problemsOf(two, {});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find(two + ":3:"), std::string::npos) << p[0];
  EXPECT_NE(p[0].find("second YAML document"), std::string::npos) << p[0];

  const std::string list = writeFile(dir / "list.yaml", "- run\n- map\n");
  const std::string inc = writeFile(dir / "inc.yaml", "include: list.yaml\n");
  p = problemsOf(inc, {});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find(list + ":1:1"), std::string::npos) << p[0];
  EXPECT_NE(p[0].find("expected a mapping"), std::string::npos) << p[0];
}

// A check that relates two keys of a section is blamed on the --set that broke it.
TEST(YamlMisread, SetThatBreaksASectionCheckIsBlamed) {
  const std::string f =
      writeFile(tempDir("check") / "c.yaml", "sensors:\n  tof:\n    max_range: 5\n");
  for (const char* cam : {"tof", "thermal"}) {
    const std::string set = std::string("sensors.") + cam + ".min_range=6";
    EXPECT_TRUE(hasProblem(problemsOf(f, {set}), std::string("sensors.") + cam + ".max_range",
                           "--set " + set));
  }
  EXPECT_TRUE(hasProblem(problemsOf(f, {"feasibility.z_min=5"}), "feasibility.z_max",
                         "--set feasibility.z_min=5"));
}

TEST(YamlMisread, DuplicateHeatSourceNamesAreRefused) {
  const fs::path dir = tempDir("names");
  const std::string inline_dup =
      writeFile(dir / "inline.yaml",
                "scene:\n  heat_sources:\n    - {name: a}\n    - {name: b}\n    - {name: a}\n");
  EXPECT_TRUE(hasProblem(problemsOf(inline_dup, {}), "scene.heat_sources[2].name",
                         "already used by scene.heat_sources[0]"));
  writeFile(dir / "more.yaml", "- {name: b}\n");
  const std::string mixed =
      writeFile(dir / "mixed.yaml",
                "scene:\n  heat_sources_file: more.yaml\n  heat_sources:\n    - {name: b}\n");
  EXPECT_TRUE(hasProblem(problemsOf(mixed, {}), "heat_sources[0].name", "must be unique"));
}

// --- Class 7: a directory (or a device) where a file is expected: exit 3, the key named.

class DirectoryAsFile : public ::testing::TestWithParam<KeyCase> {};

std::vector<KeyCase> fileKeys() {
  std::vector<KeyCase> out;
  for (const KeyInfo& k : test::configKeys().keys)
    if (k.kind == KeyInfo::Kind::kString && k.doc.find("file") != std::string::npos)
      out.push_back({k.path, k});
  return out;
}

TEST_P(DirectoryAsFile, IsAnInputError) {
  const std::string& key = GetParam().key.path;
  const std::string dir = tempDir("a_directory").string();
  for (const std::string& value : {dir, std::string("/dev/zero")}) {
    try {
      const ExperimentConfig c = loadConfig("", {parseOverride(key + "=" + value)});
      loadScene(c.scene);  // the mesh is only opened here
      ADD_FAILURE() << key << "=" << value << " accepted";
    } catch (const ConfigFileError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(value), std::string::npos) << e.what();
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(value), std::string::npos) << e.what();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(EveryFileKey, DirectoryAsFile, ::testing::ValuesIn(fileKeys()),
                         nameOf<KeyCase>);

TEST(DirectoryAsFile, ConfigAndIncludeToo) {
  const fs::path dir = tempDir("dir_config");
  EXPECT_THROW(loadConfig(dir.string(), {}), ConfigFileError);
  const std::string inc = writeFile(dir / "inc.yaml", "include: .\n");
  try {
    loadConfig(inc, {});
    ADD_FAILURE() << "include of a folder accepted";
  } catch (const ConfigFileError& e) {
    EXPECT_NE(std::string(e.what()).find(inc + ":1:10: key 'include'"), std::string::npos)
        << e.what();
  }
  EXPECT_GE(fileKeys().size(), 2u);  // scene.mesh, scene.heat_sources_file
}

// --- Classes 3 and 4: sizes and counts derived from the config are bounded up front.

struct ResourceCase {
  std::string name;
  std::vector<std::string> sets;
  std::string key;       // the key the refusal names
  std::string expected;  // fragment of the message
};

const std::vector<ResourceCase>& resourceCases() {
  static const std::vector<ResourceCase> cases = {
      {"tof_pixels",
       {"sensors.tof.width=2000", "sensors.tof.height=2000", "map.memory_budget_mb=100"},
       "sensors.tof.width",
       "memory_budget_mb"},
      {"thermal_pixels",
       {"sensors.thermal.width=65536", "sensors.thermal.height=65536"},
       "sensors.thermal.width",
       "pixels"},
      {"tof_range", {"sensors.tof.max_range=1e12"}, "sensors.tof.max_range", "per-beam scratch"},
      {"thermal_range", {"sensors.thermal.max_range=1e9"}, "sensors.thermal.max_range", "scratch"},
      {"sample_spacing", {"lattice.sample_spacing=1e-7"}, "lattice.sample_spacing", "samples"},
      {"max_edge",
       {"scene.max_edge=1e-4", "scene.heat_sources.0.mode=insert"},
       "scene.max_edge",
       "triangles"},
      {"source_size",
       {"scene.heat_sources.0.shape=box", "scene.heat_sources.0.mode=insert",
        "scene.heat_sources.0.size=[1e6, 1, 1]"},
       "scene.heat_sources[0].size",
       "triangles"},
      {"duration", {"run.duration=1e300"}, "run.duration", "physics steps"},
      {"duration_rate",
       {"run.duration=1e9", "vehicle.physics_rate_hz=1000"},
       "run.duration",
       "physics steps"},
      {"trajectory_rate",
       {"run.trajectory_rate_hz=1e-300"},
       "run.trajectory_rate_hz",
       "physics steps"},
      {"trajectory_rate_high",
       {"run.trajectory_rate_hz=1000"},
       "run.trajectory_rate_hz",
       "at most vehicle.physics_rate_hz"},
      {"frame_rate",
       {"sensors.tof.rate_hz=1e-300", "sensors.thermal.rate_hz=1e-300"},
       "sensors.tof.rate_hz",
       "physics steps"},
  };
  return cases;
}

void PrintTo(const ResourceCase& c, std::ostream* os) { *os << c.name; }

class ResourceBound : public ::testing::TestWithParam<ResourceCase> {};

TEST_P(ResourceBound, IsRefusedBeforeAnythingIsAllocated) {
  const ResourceCase& c = GetParam();
  const ExperimentConfig config = [&] {
    std::vector<Override> o;
    for (const auto& s : c.sets) o.push_back(parseOverride(s));
    return loadConfig(baseConfig(), o);
  }();
  try {
    checkConfigResources(config);
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(hasProblem(e.problems(), c.key, c.expected));
  }
}

INSTANTIATE_TEST_SUITE_P(EveryBound, ResourceBound, ::testing::ValuesIn(resourceCases()),
                         nameOf<ResourceCase>);

// A box room 6 x 5 x 4 m from the origin.
const Scene& boxScene() {
  static const Scene s = [] {
    MeshBuilder b(0.5);
    Isometry3 T = Isometry3::Identity();
    T.translation() = Vec3(3, 2.5, 2);
    b.box(T, Vec3(6, 5, 4), constantTemperature(20.0f), 0x3F, true);
    return Scene(b.take());
  }();
  return s;
}

TEST(ResourceBound, EveryEstimatedAllocationHasACase) {
  // A new entry of estimateResources needs a case above that drives it over the budget.
  std::set<std::string> tested;
  for (const ResourceCase& c : resourceCases()) tested.insert(c.key);
  tested.insert("map.resolution");  // needs the scene: GridNeedsTheScene below
  for (const ResourceItem& item : estimateResources(ExperimentConfig{}, &boxScene()))
    EXPECT_TRUE(tested.count(item.key)) << item.key << " (" << item.what << ") has no case";
  EXPECT_NO_THROW(checkRunResources(loadConfig("", {}), boxScene()));
}

TEST(ResourceBound, GridNeedsTheScene) {
  const ExperimentConfig c = loadConfig("", {parseOverride("map.resolution=0.001")});
  EXPECT_NO_THROW(checkConfigResources(c));
  try {
    checkRunResources(c, boxScene());
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(hasProblem(e.problems(), "map.resolution", "map grid"));
  }
}

// --- Class 6: the start pose inside the scene and the altitude band.

struct StartCase {
  std::string name;
  std::string position;
  std::string expected;
};

void PrintTo(const StartCase& c, std::ostream* os) { *os << c.position; }

class StartPose : public ::testing::TestWithParam<StartCase> {};

TEST_P(StartPose, IsRefusedWithTheValues) {
  const StartCase& s = GetParam();
  const ExperimentConfig c = loadConfig("", {parseOverride("run.start_position=" + s.position),
                                             parseOverride("feasibility.z_max=3")});
  try {
    checkRunResources(c, boxScene());
    ADD_FAILURE() << s.position << " accepted";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(hasProblem(e.problems(), "run.start_position", s.expected));
  }
}

INSTANTIATE_TEST_SUITE_P(
    OutsideOnEachSide, StartPose,
    ::testing::Values(StartCase{"x_low", "[-1, 2, 1]", "outside the scene bounds"},
                      StartCase{"x_high", "[7, 2, 1]", "outside the scene bounds"},
                      StartCase{"y_low", "[1, -0.1, 1]", "outside the scene bounds"},
                      StartCase{"y_high", "[1, 5.5, 1]", "outside the scene bounds"},
                      StartCase{"z_low", "[1, 2, -1]", "outside the scene bounds"},
                      StartCase{"far", "[100, 100, 100]", "[100, 100, 100]"},
                      StartCase{"below_z_min", "[1, 2, 0.1]", "z_min"},
                      StartCase{"above_z_max", "[1, 2, 3.5]", "3.5"}),
    nameOf<StartCase>);

}  // namespace
}  // namespace mmx
