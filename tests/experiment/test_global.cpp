// Beyond one room (issue 10): two rooms joined by a 4 m corridor (scene/building.hpp). From
// the middle of room 1 the local lattice alone does not get the vehicle into room 2 within
// 90 s (it wanders on the residual gains of room 1 and the corridor; measured at 9ef7c3c: it
// gets there after 111-178 s, by strategy); global moves to frontiers must take it there
// within that time (measured: 44-51 s), through both doors, safely, and (by 240 s, CMI+MI)
// find the person standing in room 2 out of sight of room 1.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "common/run_summary.hpp"
#include "common/temp_dir.hpp"
#include "mmx/experiment/config.hpp"
#include "mmx/experiment/io.hpp"
#include "mmx/experiment/runner.hpp"
#include "mmx/experiment/scene_files.hpp"
#include "mmx/scene/building.hpp"

namespace mmx {
namespace {

namespace fs = std::filesystem;

// The generated scene, written once per process: mesh and its labels.
const fs::path& twoRooms() {
  static const fs::path dir = [] {
    const fs::path d = test::tempDir("global");
    const OfficeScene scene = makeTwoRooms();
    writeMeshPly((d / "two_rooms.ply").string(), scene.mesh);
    writeHeatSources((d / "two_rooms.sources.yaml").string(), scene.sources);
    return d;
  }();
  return dir;
}

struct TwoRoomsRun {
  nlohmann::json summary;
  double max_x = 0.0;          // farthest the vehicle got along the rooms (m)
  double room2_t = -1.0;       // first time inside room 2 (x > 8.4), -1 never
  int global_rows = 0;         // plans.csv rows in mode global
  double safety_margin = 0.0;  // the run's feasibility.safety_margin (m)
};

TwoRoomsRun fly(const std::string& strategy, bool global, double duration) {
  const fs::path& d = twoRooms();
  const std::vector<Override> sets = {
      {"scene.mesh", (d / "two_rooms.ply").string(), ""},
      {"scene.heat_sources_file", (d / "two_rooms.sources.yaml").string(), ""},
      {"run.start_position", "[2.1, 2.1, 1.2]", ""},
      {"feasibility.z_max", "2.0", ""},  // the ceiling is at 2.6 m
      {"planner.strategy", strategy, ""},
      {"global.enabled", global ? "true" : "false", ""},
      {"run.duration", std::to_string(duration), ""},
  };
  const ExperimentConfig config =
      loadConfig(std::string(MMX_SOURCE_DIR) + "/configs/default.yaml", sets);
  const std::string dir = (d / (strategy + (global ? "_global" : "_local"))).string();
  TwoRoomsRun out;
  out.summary = test::runForSummary(config, dir);  // complete, no crash
  out.safety_margin = config.feasibility.safety_margin;
  std::ifstream traj(dir + "/trajectory.csv");
  std::string line;
  std::getline(traj, line);  // header: t,x,...
  while (std::getline(traj, line)) {
    std::istringstream row(line);
    std::string t, x;
    std::getline(row, t, ',');
    std::getline(row, x, ',');
    out.max_x = std::max(out.max_x, std::stod(x));
    if (out.room2_t < 0 && std::stod(x) > 8.4) out.room2_t = std::stod(t);
  }
  std::ifstream plans(dir + "/plans.csv");
  while (std::getline(plans, line)) out.global_rows += line.find(",global,") != std::string::npos;
  return out;
}

constexpr double kHorizon = 90.0;  // s: room 2 must be reached before

class ClosedLoopGlobal : public ::testing::TestWithParam<std::string> {};

TEST_P(ClosedLoopGlobal, ReachesTheSecondRoomSafely) {
  const TwoRoomsRun r = fly(GetParam(), true, 240.0);
  const nlohmann::json& j = r.summary;
  EXPECT_GE(j["min_clearance"].get<double>(), r.safety_margin);  // the true vehicle kept it
  EXPECT_EQ(j["emergency_stops"].get<int>(), 0);                 // no brake without a feasible stop
  EXPECT_GT(r.room2_t, 0.0) << "never entered room 2; got to x = " << r.max_x;
  EXPECT_LT(r.room2_t, kHorizon) << "entered room 2 only at t = " << r.room2_t;
  EXPECT_GE(j["global_moves"].get<int>(), 1);
  EXPECT_GT(r.global_rows, 0);
  EXPECT_GT(j["mode_seconds"]["global"].get<double>(), 0.0);
  EXPECT_GT(j["path_length"].get<double>(), 8.0);  // at least the way from room 1 to room 2
  EXPECT_GT(j["final"]["surface_coverage"].get<double>(), 0.7);
  if (GetParam() == "cmi_mi") {
    // CMI+MI finds the person (hidden from room 1) once in room 2: within 240 s from 5 of 5
    // seeded take-offs (60-184 s). MI+MI, whose naive association puts the person's heat on
    // whatever cell was occupied first, found it from 1 or 2 of 5: not a property to test.
    EXPECT_FALSE(j["all_found_t"].is_null());
    EXPECT_FALSE(j["sources"][0]["first_found_t"].is_null());
  }
}

INSTANTIATE_TEST_SUITE_P(Strategies, ClosedLoopGlobal, ::testing::Values("mi", "mi_mi", "cmi_mi"));

// The same flight with global moves off stays out of room 2: the test above is one the
// local planner alone fails.
TEST(ClosedLoopGlobalBaseline, TheLocalPlannerAloneStaysOutOfRoom2) {
  const TwoRoomsRun r = fly("cmi_mi", false, kHorizon);
  EXPECT_LT(r.room2_t, 0.0) << "the local planner reached room 2 at t = " << r.room2_t;
  EXPECT_EQ(r.summary["global_moves"].get<int>(), 0);
  EXPECT_EQ(r.global_rows, 0);
}

// Person inspection (global.inspect_sectors): on the bundled building with its thermal camera
// tilted 15 deg down, the same seeded flight (CMI+MI, seed 5, 600 s) with and without it.
// Without, the planner looks at each person from wherever its path passes and finds none of
// the five (measured at the commit of this test: 0); with it, every glimpsed person is flown
// round and at least two are found (measured: 3), safely. GCC-built flights: the sanitized
// clang build flies others (scripts/test_sanitized.sh leaves this to the main step).
nlohmann::json flyBuilding(bool inspect) {
  const std::vector<Override> sets = {
      {"run.seed", "5", ""},
      {"run.start_jitter", "[0.3, 0.3, 0.1]", ""},
      {"run.start_yaw_jitter_deg", "180", ""},
      {"sensors.thermal.rpy", "[-1.83, 0.0, -1.57]", ""},
      {"global.inspect_sectors", inspect ? "6" : "0", ""},
      // The inspection alone, whatever the building's config tunes: with warm_weight 4 (README,
      // "nearer viewpoints", measured, not enabled) the flight without it finds two by itself.
      {"global.warm_weight", "1", ""},
      {"global.inspect_distance", "[1.2, 2.4]", ""},
  };
  const ExperimentConfig config =
      loadConfig(std::string(MMX_SOURCE_DIR) + "/configs/building.yaml", sets);
  return test::runForSummary(config,
                             (test::tempDir("inspect") / (inspect ? "on" : "off")).string());
}

int peopleFound(const nlohmann::json& j) {
  int n = 0;
  for (const auto& s : j["sources"]) n += s["kind"] == "person" && !s["first_found_t"].is_null();
  return n;
}

TEST(ClosedLoopInspection, GlimpsedPeopleAreFlownRoundAndFound) {
  const nlohmann::json on = flyBuilding(true), off = flyBuilding(false);
  EXPECT_EQ(off["inspections"].get<int>(), 0);
  EXPECT_GE(on["inspections"].get<int>(), 3);
  EXPECT_GE(peopleFound(on), 2);
  EXPECT_GE(peopleFound(on), peopleFound(off) + 2);
  for (const nlohmann::json* j : {&on, &off}) {
    EXPECT_EQ((*j)["emergency_stops"].get<int>(), 0);
    EXPECT_GE((*j)["min_clearance"].get<double>(), 0.05);  // feasibility.safety_margin
    EXPECT_GE((*j)["final"]["surface_coverage"].get<double>(), 0.85);
  }
}

}  // namespace
}  // namespace mmx
