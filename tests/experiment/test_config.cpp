// The YAML config: defaults, merging of file and --set, and every kind of error reported
// with its file, line, column, key and what was expected, all at once.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/temp_dir.hpp"
#include "mmx/experiment/config.hpp"

namespace mmx {
namespace {

namespace fs = std::filesystem;

std::string writeConfig(const std::string& name, const std::string& text) {
  const fs::path dir = test::tempDir("config");
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

std::vector<std::string> problemsOf(const std::string& file,
                                    const std::vector<std::string>& sets = {}) {
  std::vector<Override> o;
  for (const auto& s : sets) o.push_back(parseOverride(s));
  try {
    loadConfig(file, o);
  } catch (const ConfigError& e) {
    return e.problems();
  }
  return {};
}

TEST(Config, DefaultsAreThePapers) {
  const ExperimentConfig c = loadConfig("", {});
  EXPECT_EQ(c.sensors.tof.width, 80);
  EXPECT_EQ(c.sensors.tof.height, 64);
  EXPECT_DOUBLE_EQ(c.sensors.thermal.fov_x_deg, 43.6);
  EXPECT_DOUBLE_EQ(c.sensors.thermal.max_range, 2.5);
  EXPECT_DOUBLE_EQ(c.sensors.tof.rate_hz, 5.0);
  EXPECT_DOUBLE_EQ(c.run.duration, 600.0);
  EXPECT_DOUBLE_EQ(c.scene.temperature.scale, 1.0);
  EXPECT_DOUBLE_EQ(c.scene.temperature.offset, 0.0);
}

// lattice.blind_speed: 0 (off) or a speed that leaves a start at every lattice speed room
// within it (speed_values [0, 0.25]: above 0.278) and is below the speed limit.
TEST(Config, BlindSpeedIsOffOrAboveTheLatticeSpeeds) {
  EXPECT_TRUE(problemsOf("", {"lattice.blind_speed=0"}).empty());
  EXPECT_TRUE(problemsOf("", {"lattice.blind_speed=0.3"}).empty());
  for (const char* bad :
       {"lattice.blind_speed=0.26", "lattice.blind_speed=1.2", "lattice.blind_speed=-1"}) {
    const std::vector<std::string> p = problemsOf("", {bad});
    ASSERT_EQ(p.size(), 1u) << bad;
    EXPECT_NE(p[0].find("lattice.blind_speed"), std::string::npos) << p[0];
  }
}

// The deep-return margins against the ToF noise they guard against: the defaults (2 sigma of
// the default noise) and larger margins pass; noisier returns, or a smaller margin, warn with
// the keys and values; without noise nothing is carried anywhere.
TEST(Config, SurfaceMarginBelowTwoSigmaOfTheRangeNoiseWarns) {
  const auto warnings = [](const std::vector<std::string>& sets) {
    std::vector<Override> o;
    for (const std::string& s : sets) o.push_back(parseOverride(s));
    return configWarnings(loadConfig("", o));
  };
  EXPECT_TRUE(warnings({}).empty());
  EXPECT_TRUE(warnings({"map.surface_margin0=0.05"}).empty());
  for (const char* bad : {"sensors.tof.noise_sigma0=0.02", "sensors.tof.noise_sigma_per_m=0.01",
                          "map.surface_margin0=0.005", "map.surface_margin_per_m=0"}) {
    const std::vector<std::string> w = warnings({bad});
    ASSERT_EQ(w.size(), 1u) << bad;
    EXPECT_NE(w[0].find("map.surface_margin0"), std::string::npos) << w[0];
    EXPECT_NE(w[0].find("sensors.tof.noise_sigma0"), std::string::npos) << w[0];
  }
  EXPECT_TRUE(warnings({"sensors.tof.noise_sigma0=0.02", "sensors.noise=false"}).empty());
}

// map.thermal_association: strategy (the default) follows the paper's baseline, MI+MI
// naive, the others dependent; a value set in the config is kept.
TEST(Config, ThermalAssociationTiedToTheStrategyUnlessSet) {
  const auto assoc = [](std::vector<std::string> sets) {
    std::vector<Override> o;
    for (const auto& s : sets) o.push_back(parseOverride(s));
    return loadConfig("", o).map.thermal_association;
  };
  EXPECT_EQ(assoc({"planner.strategy=mi_mi"}), ThermalAssociation::kFirstOccupied);
  EXPECT_EQ(assoc({"planner.strategy=cmi_mi"}), ThermalAssociation::kDependent);
  EXPECT_EQ(assoc({"planner.strategy=mi"}), ThermalAssociation::kDependent);
  EXPECT_EQ(assoc({"planner.strategy=mi_mi", "map.thermal_association=dependent"}),
            ThermalAssociation::kDependent);
  EXPECT_EQ(assoc({"planner.strategy=cmi_mi", "map.thermal_association=first_occupied"}),
            ThermalAssociation::kFirstOccupied);
}

TEST(Config, FileThenSetOverridesLaterWins) {
  const std::string f = writeConfig("merge.yaml",
                                    "scene:\n  mesh: room.obj\nrun:\n  seed: 5\n  duration: 30\n"
                                    "sensors:\n  tof:\n    max_range: 4.0\n");
  const ExperimentConfig c =
      loadConfig(f, {parseOverride("run.seed=9"), parseOverride("sensors.tof.offset=[0.2, 0, 0.1]"),
                     parseOverride("run.seed=11")});
  EXPECT_EQ(c.run.seed, 11);                           // --set wins, the last one most
  EXPECT_DOUBLE_EQ(c.run.duration, 30.0);              // from the file
  EXPECT_DOUBLE_EQ(c.sensors.tof.max_range, 4.0);      // from the file
  EXPECT_DOUBLE_EQ(c.sensors.thermal.max_range, 2.5);  // default
  EXPECT_EQ(c.sensors.tof.offset, Vec3(0.2, 0, 0.1));
  // A path in the file is relative to the file's folder; one from --set to the cwd.
  EXPECT_EQ(fs::path(c.scene.mesh), (fs::path(f).parent_path() / "room.obj").lexically_normal());
  const ExperimentConfig d = loadConfig(f, {parseOverride("scene.mesh=other.ply")});
  EXPECT_EQ(d.scene.mesh, "other.ply");
}

TEST(Config, ResolvedYamlReadsBackToTheSameConfig) {
  const ExperimentConfig c =
      loadConfig("", {parseOverride("run.seed=3"), parseOverride("scene.transform.up_axis=y")});
  const std::string yaml = configToYaml(c);
  const std::string f = writeConfig("resolved.yaml", yaml);
  const ExperimentConfig d = loadConfig(f, {});
  EXPECT_EQ(configToYaml(d), yaml);
}

TEST(Config, UnknownKeyNamesFileLineColumnAndKnownKeys) {
  const std::string f = writeConfig("unknown.yaml", "run:\n  seed: 1\n  duraton: 5\n");
  const auto p = problemsOf(f);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find(f + ":3:3"), std::string::npos) << p[0];
  EXPECT_NE(p[0].find("run.duraton"), std::string::npos) << p[0];
  EXPECT_NE(p[0].find("duration"), std::string::npos) << p[0];  // the known keys are listed
}

TEST(Config, WrongTypesAndRangesAreAllReportedAtOnce) {
  const std::string f = writeConfig("bad.yaml",
                                    "run:\n  seed: abc\n  duration: -5\n  on_crash: explode\n"
                                    "sensors:\n  tof:\n    width: 0\n    offset: [1, 2]\n"
                                    "    noise_sigma0: [1]\n  noise: maybe\n"
                                    "  thermal:\n    min_range: 3\n    max_range: 2\n");
  const auto p = problemsOf(f);
  ASSERT_EQ(p.size(), 8u);
  const auto has = [&](const std::string& key, const std::string& what) {
    for (const auto& s : p)
      if (s.find("'" + key + "'") != std::string::npos && s.find(what) != std::string::npos)
        return true;
    ADD_FAILURE() << "no problem for " << key << " with '" << what << "'";
    return false;
  };
  has("run.seed", "expected an integer >= 0, got 'abc'");
  has("run.duration", "expected a finite number > 0, got '-5'");
  has("run.on_crash", "one of end, hover");
  has("sensors.tof.width", "expected an integer in [1, 2147483647], got '0'");
  has("sensors.tof.offset", "a list of 3 numbers");
  has("sensors.tof.noise_sigma0", "got a list");
  has("sensors.noise", "true or false");
  has("sensors.thermal.max_range", "must be greater than min_range");
  for (const auto& s : p)
    if (s.find("'run.seed'") != std::string::npos) {
      EXPECT_NE(s.find(f + ":2:9"), std::string::npos) << s;
    }
}

TEST(Config, SetErrorsNameTheOverride) {
  const auto p = problemsOf("", {"run.duration=fast", "map_typo.x=1"});
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NE(p[0].find("--set run.duration=fast"), std::string::npos) << p[0];
  EXPECT_NE(p[1].find("--set map_typo.x=1"), std::string::npos) << p[1];
  EXPECT_NE(p[1].find("unknown key"), std::string::npos) << p[1];
  EXPECT_THROW(parseOverride("novalue"), ConfigError);
}

TEST(Config, InvalidYamlAndMissingFile) {
  const std::string f = writeConfig("broken.yaml", "run:\n  seed: [1, 2\n");
  const auto p = problemsOf(f);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("not valid YAML"), std::string::npos) << p[0];
  EXPECT_THROW(loadConfig("/nonexistent/config.yaml", {}), ConfigFileError);
}

TEST(Config, HeatSourcesFromTheConfigAndFromAFile) {
  const std::string list = writeConfig("sources.yaml",
                                       "- name: radiator\n  kind: radiator\n  shape: box\n"
                                       "  position: [1, 2, 0.5]\n  temperature: 55\n");
  const std::string f = writeConfig("with_sources.yaml",
                                    "scene:\n  heat_sources_file: sources.yaml\n  heat_sources:\n"
                                    "    - name: victim\n      shape: person_lying\n"
                                    "      position: [2, 1, 0]\n      temperature: 36\n");
  const ExperimentConfig c = loadConfig(f, {});
  ASSERT_EQ(c.scene.heat_sources.size(), 2u);
  EXPECT_EQ(c.scene.heat_sources[0].name, "victim");
  EXPECT_EQ(c.scene.heat_sources[0].shape, HeatSourceConfig::Shape::kPersonLying);
  EXPECT_EQ(c.scene.heat_sources[1].name, "radiator");
  EXPECT_DOUBLE_EQ(c.scene.heat_sources[1].temperature, 55.0);
  // An index into the list with --set.
  const ExperimentConfig d = loadConfig(f, {parseOverride("scene.heat_sources.0.temperature=34")});
  EXPECT_DOUBLE_EQ(d.scene.heat_sources[0].temperature, 34.0);
  const auto p = problemsOf(f, {"scene.heat_sources.0.shape=cube"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("scene.heat_sources[0].shape"), std::string::npos) << p[0];
}

// Found by the config fuzzer: a key below a list entry that another --set made a scalar
// threw YAML::BadSubscript out of loadConfig (terminate, exit 134).
TEST(Config, KeyBelowAScalarListEntryIsAProblem) {
  const std::string f = writeConfig("scalar_entry.yaml", "run:\n  seed: 3\n");
  for (const char* key : {"scene.heat_sources.0.name=x", "scene.heat_sources.1.a.b=x"}) {
    const auto p = problemsOf(f, {"scene.heat_sources=[1, 2]", key});
    ASSERT_FALSE(p.empty()) << key;
    EXPECT_NE(p[0].find(key), std::string::npos) << p[0];
    EXPECT_NE(p[0].find("is a scalar"), std::string::npos) << p[0];
  }
}

TEST(Config, ReferenceDocumentsEveryKey) {
  const std::string doc = configReference();
  for (const char* key : {"`scene.mesh`", "`scene.transform.up_axis`", "`sensors.tof.fov_x_deg`",
                          "`run.duration`", "`scene.heat_sources[].shape`"})
    EXPECT_NE(doc.find(key), std::string::npos) << key;
}

}  // namespace
}  // namespace mmx

namespace mmx {
namespace {

TEST(Config, ConfigsReadmeHoldsTheCurrentReference) {
  std::ifstream in(std::string(MMX_SOURCE_DIR) + "/configs/README.md");
  std::stringstream s;
  s << in.rdbuf();
  EXPECT_NE(s.str().find(configReference()), std::string::npos)
      << "configs/README.md is stale: run scripts/gen_config_reference.sh";
}

TEST(Config, BundledConfigsAreValid) {
  for (const char* f :
       {"default.yaml", "mi.yaml", "mi_mi.yaml", "cmi_mi.yaml", "building.yaml", "cave.yaml"}) {
    const ExperimentConfig c = loadConfig(std::string(MMX_SOURCE_DIR) + "/configs/" + f, {});
    EXPECT_TRUE(std::filesystem::exists(c.scene.mesh)) << f;
  }
  EXPECT_EQ(loadConfig(std::string(MMX_SOURCE_DIR) + "/configs/mi.yaml", {}).planner.strategy,
            Strategy::kMi);
  EXPECT_EQ(loadConfig(std::string(MMX_SOURCE_DIR) + "/configs/mi_mi.yaml", {}).planner.strategy,
            Strategy::kMiMi);
}

}  // namespace
}  // namespace mmx
