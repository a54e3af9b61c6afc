// Closed-loop safety: whole runs of every strategy from seeded take-off poses, on the bundled
// office, on a generated cluttered room (a thin partition with a narrow door, a window, a
// pillar, a hanging lamp and a table) and (where the workplace's shared/scenes holds it) on
// the Replica office_0 scan,
// asserting what a user of a flight planner must be able to rely on: no contact with the
// mesh, the true vehicle at least feasibility.safety_margin clear of it at all times, no
// emergency stop (a brake that no feasibility check covered), complete runs, and no run
// pinned in place (no stretch of more than 15 s in which no candidate could move the vehicle,
// and under 20 % of the run in all), the controller within the tracking bound the collision
// checks assume. The bundled building is flown for the whole 600 s of its benchmark, one run
// per strategy: minute 10 of a multi-room flight (global moves through doors, the long tail of
// residual frontiers) is not minute 2 of a room, and the run must have gone beyond its first
// room (surface coverage above 80 %: the reference sweep's runs reach 0.88 to 0.92); the
// procedural cave is flown for 600 s too (coverage above 30 %). The long form is
// scripts/safety_sweep.sh (600 s runs, a run pinned above 10 % of its time).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "common/run_summary.hpp"
#include "common/temp_dir.hpp"
#include "mmx/experiment/config.hpp"
#include "mmx/experiment/io.hpp"
#include "mmx/experiment/runner.hpp"
#include "mmx/scene/mesh.hpp"

namespace mmx {
namespace {

namespace fs = std::filesystem;

// A 5 x 4 x 2.6 m room: a 2 cm partition at x = 3 with a 0.9 m door (narrower than the
// inflated vehicle plus a cell on each side), a window pane set 3 cm into the east wall, a
// 6 cm pillar, a lamp hanging 0.9 m from the ceiling on a 1 cm cord, a table, a person.
std::string clutteredRoom() {
  static const std::string path = [] {
    MeshBuilder b(0.1);
    const auto at = [](double x, double y, double z) { return poseFromXyzYaw(Vec3(x, y, z), 0); };
    const TemperatureField room = constantTemperature(20.0f);
    b.box(at(2.5, 2.0, 1.3), Vec3(5.0, 4.0, 2.6), room, 0x3F, true);
    b.box(at(3.0, 0.9, 1.3), Vec3(0.02, 1.8, 2.6), room);    // partition, y in [0, 1.8]
    b.box(at(3.0, 3.35, 1.3), Vec3(0.02, 1.3, 2.6), room);   // y in [2.7, 4]: door 0.9 m
    b.box(at(3.0, 2.25, 2.35), Vec3(0.02, 0.9, 0.5), room);  // lintel above the door
    b.box(at(4.97, 2.0, 1.5), Vec3(0.01, 1.6, 1.0), constantTemperature(10.0f));  // window
    b.cylinder(at(1.5, 3.0, 0.0), 0.03, 2.6, room);                               // pillar
    b.cylinder(at(1.2, 1.2, 1.7), 0.005, 0.9, room);                              // lamp cord
    b.sphere(Vec3(1.2, 1.2, 1.6), 0.12, constantTemperature(40.0f));              // lamp
    b.box(at(2.0, 0.6, 0.72), Vec3(1.2, 0.7, 0.04), room);                        // table top
    b.person(Posture::kStanding, at(4.2, 1.0, 0.0), 36.0f, 31.0f);
    const std::string p = (test::tempDir("safety") / "cluttered.ply").string();
    writeMeshPly(p, b.take());
    return p;
  }();
  return path;
}

struct SafetyCase {
  const char* config;  // relative to the source tree; "cluttered": the generated room
  const char* strategy;
  int seed;
  double duration;
  double min_coverage = 0.3;  // surface coverage at the end
};

std::string caseName(const ::testing::TestParamInfo<SafetyCase>& info) {
  std::string c = fs::path(info.param.config).stem().string();
  for (char& ch : c)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return c + "_" + info.param.strategy + "_seed" + std::to_string(info.param.seed);
}

class ClosedLoopSafety : public ::testing::TestWithParam<SafetyCase> {};

TEST_P(ClosedLoopSafety, NoCrashNoEmergencyStopNoPinningMarginKept) {
  const SafetyCase& sc = GetParam();
  const bool cluttered = std::string(sc.config) == "cluttered";
  const std::string config_file =
      std::string(MMX_SOURCE_DIR) + "/" + (cluttered ? "configs/default.yaml" : sc.config);
  std::vector<Override> sets = {
      {"planner.strategy", sc.strategy, ""},
      {"run.seed", std::to_string(sc.seed), ""},
      {"run.duration", std::to_string(sc.duration), ""},
      {"run.start_jitter", "[0.3, 0.3, 0.1]", ""},
      {"run.start_yaw_jitter_deg", "180", ""},
  };
  if (cluttered) {
    sets.push_back({"scene.mesh", clutteredRoom(), ""});
    sets.push_back({"scene.heat_sources_file", "\"\"", ""});
    sets.push_back({"run.start_position", "[1.0, 2.2, 1.2]", ""});
  }
  ExperimentConfig config;
  try {
    config = loadConfig(config_file, sets);
  } catch (const std::exception& e) {
    FAIL() << e.what();
  }
  if (!fs::exists(config.scene.mesh)) GTEST_SKIP() << config.scene.mesh << " is not here";
  const std::string dir = (test::tempDir("safety") / caseName({sc, 0})).string();
  const nlohmann::json j = test::runForSummary(config, dir);  // complete, no crash
  // The true vehicle kept the margin the planner plans with (min_clearance: ellipsoid to mesh).
  // The rules guarantee less to blocked cells when a committed motion is flown on
  // (feasibility.keep_margin + tracking_bound); this asks for the planning margin to the mesh.
  EXPECT_GE(j["min_clearance"].get<double>(), config.feasibility.safety_margin);
  // An emergency stop is a brake that no feasibility check covered (nothing feasible, the
  // committed motion blocked): the clearance above held, but it is not a flight to accept.
  EXPECT_EQ(j["emergency_stops"].get<int>(), 0);
  // Looking around at take-off or after a stop counts as pinned too; what must not happen is
  // a long stretch without any feasible translation, or much of the run spent so.
  EXPECT_LT(j["longest_pinned_seconds"].get<double>(), 15.0);
  EXPECT_LT(j["pinned_seconds"].get<double>(), 0.2 * sc.duration);
  EXPECT_LE(j["max_tracking_error"].get<double>(), config.feasibility.tracking_bound)
      << "at t = " << j["max_tracking_error_t"];
  EXPECT_GT(j["final"]["surface_coverage"].get<double>(), sc.min_coverage);  // it explored, too
  fs::remove_all(dir);
}

// A seeded take-off of an office config (configs/<strategy>.yaml) flown for `duration` s
// with `more` overrides; its summary.json.
nlohmann::json flyOffice(const std::string& strategy, int seed, double duration,
                         const std::vector<Override>& more, const std::string& name) {
  std::vector<Override> sets = {
      {"run.seed", std::to_string(seed), ""},
      {"run.duration", std::to_string(duration), ""},
      {"run.start_jitter", "[0.3, 0.3, 0.1]", ""},
      {"run.start_yaw_jitter_deg", "180", ""},
  };
  sets.insert(sets.end(), more.begin(), more.end());
  const ExperimentConfig config =
      loadConfig(std::string(MMX_SOURCE_DIR) + "/configs/" + strategy + ".yaml", sets);
  const std::string dir = (test::tempDir("safety") / name).string();
  const nlohmann::json j = test::runForSummary(config, dir);
  fs::remove_all(dir);
  return j;
}

// A traced emergency stop: at 24.8 s of this office flight a return deep in a cell beside the
// stop the vehicle had committed to turned it blocked, in the outer shell of the planning margin
// (the stop still cleared it by 2.1 cm of safety_margin's 5), and nothing new was feasible.
// With keep_margin = safety_margin (the rule before feasibility.keep_margin) the vehicle brakes
// unchecked there; with the default it flies the committed stop on, re-checked every frame.
// Both without feasibility.hit_keep, as the traced flight was (with it this flight changes
// before 24.8 s and no longer meets that cell).
TEST(ClosedLoopKeepMargin, ATracedEmergencyStopBecomesACheckedFallback) {
  auto fly = [](const std::string& keep_margin) {
    return flyOffice(
        "cmi_mi", 7, 30.0,
        {{"feasibility.keep_margin", keep_margin, ""}, {"feasibility.hit_keep", "false", ""}},
        "keep_margin_" + keep_margin);
  };
  const nlohmann::json before = fly("0.05");
  EXPECT_EQ(before["emergency_stops"].get<int>(), 1);
  EXPECT_EQ(before["fallbacks"].get<int>(), 0);
  const nlohmann::json now = fly("0.0");
  EXPECT_EQ(now["emergency_stops"].get<int>(), 0);
  // One episode (the traced one), replanned every frame until the stop came to rest.
  EXPECT_EQ(now["fallback_episodes"].get<int>(), 1);
  EXPECT_GT(now["fallbacks"].get<int>(), 1);
  EXPECT_GE(now["min_clearance"].get<double>(), FeasibilityConfig{}.safety_margin);
  // keep_margin 0 leaves the tracking bound alone between the vehicle and a blocked cell: the
  // controller must have stayed within it.
  EXPECT_LE(now["max_tracking_error"].get<double>(), FeasibilityConfig{}.tracking_bound);
}

// The reference results' one emergency stop (office MI seed 13, seeded take-off, at 248.4 s;
// README "Safe flight"): a cell that had held a return, cleared to firmly free, was hit again
// beside a sideways motion just planned past it, which lost even the keep ellipsoid to it.
// With feasibility.hit_keep (the default) such motions keep the keep ellipsoid clear of
// once-hit cells, and the flight has no stop.
TEST(ClosedLoopHitKeep, TheTracedStopOfTheReferenceResultsIsGone) {
  auto fly = [](const std::string& hit_keep) {
    return flyOffice("mi", 13, 255.0, {{"feasibility.hit_keep", hit_keep, ""}},
                     "hit_keep_" + hit_keep);
  };
  const nlohmann::json before = fly("false");
  EXPECT_EQ(before["emergency_stops"].get<int>(), 1);
  const nlohmann::json now = fly("true");
  EXPECT_EQ(now["emergency_stops"].get<int>(), 0);
  EXPECT_GE(now["min_clearance"].get<double>(), FeasibilityConfig{}.safety_margin);
  EXPECT_LE(now["max_tracking_error"].get<double>(), FeasibilityConfig{}.tracking_bound);
}

// A stop traced in the building (MI+MI seed 5 with the person inspection, before its
// inspect_margin, and the tilted thermal camera, at 512.4 s): a global move through a door at 0.36
// m/s found a cell blocked 3 m ahead, where it would have stopped, and no lattice candidate kept
// safety_margin in the door. Braking unchecked there (an emergency stop, before) is not needed: the
// lattice's stop from the state flown is clear by keep_margin, and that stop is flown, checked.
TEST(ClosedLoopCheckedStop, ABlockFarAheadIsMetByACheckedStop) {
  const std::vector<Override> sets = {
      {"planner.strategy", "mi_mi", ""},
      {"run.seed", "5", ""},
      {"run.duration", "515", ""},
      {"run.start_jitter", "[0.3, 0.3, 0.1]", ""},
      {"run.start_yaw_jitter_deg", "180", ""},
      {"sensors.thermal.rpy", "[-1.83, 0.0, -1.57]", ""},
      {"global.inspect_sectors", "6", ""},
      {"global.inspect_attempts", "5", ""},
      {"global.inspect_dwell", "2", ""},
      {"global.inspect_margin", "0", ""},  // as the traced flight (with it, it goes elsewhere)
      {"global.inspect_distance", "[1.2, 2.4]", ""},
      {"global.warm_weight", "1", ""},
  };
  const ExperimentConfig config =
      loadConfig(std::string(MMX_SOURCE_DIR) + "/configs/building.yaml", sets);
  const std::string dir = (test::tempDir("safety") / "checked_stop").string();
  const nlohmann::json j = test::runForSummary(config, dir);
  fs::remove_all(dir);
  EXPECT_EQ(j["checked_stops"].get<int>(), 1);
  EXPECT_EQ(j["emergency_stops"].get<int>(), 0);
  EXPECT_GE(j["fallbacks"].get<int>(), 1);
  EXPECT_GE(j["min_clearance"].get<double>(), config.feasibility.safety_margin);
  EXPECT_LE(j["max_tracking_error"].get<double>(), config.feasibility.tracking_bound);
}

std::vector<SafetyCase> cases() {
  std::vector<SafetyCase> out;
  // The procedural cave (generated by the build): no straight wall, rock surfaces cutting
  // cells at every angle, tunnels that bend and arch over; ten minutes of each strategy (the
  // 30-run sweep of its seeds 1-10 reaches surface coverage 0.35-0.49). Seed 1's MI run braked
  // once without a feasible stop at 537 s before feasibility.keep_margin (one of the cave's 11
  // emergency stops in 30 runs, all of them cells turned blocked in the margin's outer shell).
  // Listed first: the suite's longest tests (~45 s each), so that ctest -j starts them early.
  for (const char* s : {"mi", "mi_mi", "cmi_mi"}) out.push_back({"configs/cave.yaml", s, 1, 600.0});
  for (const char* s : {"mi", "mi_mi", "cmi_mi"})
    for (int seed : {1, 2}) {
      out.push_back({"configs/default.yaml", s, seed, 120.0});
      out.push_back({"configs/replica_office0.yaml", s, seed, 120.0});
      out.push_back({"cluttered", s, seed, 120.0});
    }
  for (const char* s : {"mi", "mi_mi", "cmi_mi"})
    out.push_back({"configs/building.yaml", s, 1, 600.0, 0.8});
  // A traced crash: this flight touched the lab's workbench at 471.8 s while the map held the
  // cells of its 4 cm top clear (hit from above, then erased by beams grazing over it). The
  // deep-return rule (MapConfig::surface_margin0) keeps them blocked; with
  // --set map.surface_margin0=1 (the rule off) the run crashes there again (checked by hand).
  out.push_back({"configs/building.yaml", "cmi_mi", 3, 480.0, 0.8});
  return out;
}

INSTANTIATE_TEST_SUITE_P(Runs, ClosedLoopSafety, ::testing::ValuesIn(cases()), caseName);

}  // namespace
}  // namespace mmx
