// The mmexplore executable end to end: exit codes, messages, determinism, interruption.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/read_bytes.hpp"
#include "common/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;

const std::string kBin = std::string(MMX_BINARY_DIR) + "/apps/mmexplore";

struct Result {
  int code;
  std::string err;
  std::string out;
};

// Runs the command line through the shell; stdout and stderr to files.
Result run(const std::string& args, const std::string& env = "") {
  const fs::path dir = mmx::test::tempDir("cli");
  const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const std::string out = (dir / (name + ".stdout")).string();
  const std::string err = (dir / (name + ".stderr")).string();
  const std::string cmd = env + " " + kBin + " " + args + " >" + out + " 2>" + err;
  const int status = std::system(cmd.c_str());
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err), o(out);
  std::stringstream se, so;
  se << e.rdbuf();
  so << o.rdbuf();
  r.err = se.str();
  r.out = so.str();
  return r;
}

using mmx::test::readBytes;

fs::path fresh(const std::string& name) {
  const fs::path d = mmx::test::tempDir("cli") / name;
  fs::remove_all(d);
  return d;
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// A short run of the default experiment (5 s simulated).
const std::string kShort = "run --quiet --duration 5 --set run.seed=3";

TEST(Cli, VersionNamesTheRevision) {
  const Result r = run("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("mmexplore 0."), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("("), std::string::npos);
}

TEST(Cli, ValidatePrintsTheResolvedConfigOrEveryProblem) {
  const Result ok = run("validate --set run.duration=30");
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_NE(ok.out.find("duration: 30"), std::string::npos);
  EXPECT_NE(ok.out.find("strategy: cmi_mi"), std::string::npos);
  const Result bad = run("validate --set run.duration=-1 --set map.resolutoin=0.1");
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(lines(bad.err), 2) << bad.err;
  EXPECT_NE(bad.err.find("run.duration"), std::string::npos);
  EXPECT_NE(bad.err.find("map.resolutoin"), std::string::npos);
  EXPECT_EQ(run("validate --config /nonexistent.yaml").code, 3);
  EXPECT_EQ(run("validate --bogus-flag").code, 2);
}

TEST(Cli, UnreadableMeshExitsThreeWithOneLine) {
  const Result r = run("render --pose 1,1,1,0 --out " + fresh("render_missing").string() +
                       " --set scene.mesh=/nonexistent/room.ply");
  EXPECT_EQ(r.code, 3);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("/nonexistent/room.ply"), std::string::npos) << r.err;
  const Result run_r = run(kShort + " --out " + fresh("run_missing").string() +
                           " --set scene.mesh=/nonexistent/room.ply");
  EXPECT_EQ(run_r.code, 3) << run_r.err;
}

TEST(Cli, RenderWritesImagesAndRawValues) {
  const fs::path out = fresh("render");
  const Result r = run("render --pose 4.0,2.2,1.0,180 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f :
       {"depth.png", "thermal.png", "depth.pfm", "thermal.pfm", "depth.csv", "thermal.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_EQ(readBytes(out / "depth.png").substr(1, 3), "PNG");
  EXPECT_EQ(lines(readBytes(out / "depth.csv")), 64);
}

TEST(Cli, SameSeedSameBytesWhateverTheThreads) {
  const fs::path a = fresh("det_a"), b = fresh("det_b"), c = fresh("det_c");
  ASSERT_EQ(run(kShort + " --out " + a.string(), "OMP_NUM_THREADS=2").code, 0);
  ASSERT_EQ(run(kShort + " --out " + b.string(), "OMP_NUM_THREADS=2").code, 0);
  ASSERT_EQ(run(kShort + " --out " + c.string(), "OMP_NUM_THREADS=1").code, 0);
  const std::string ea = readBytes(a / "entropy.csv");
  EXPECT_GT(lines(ea), 20);
  EXPECT_EQ(ea, readBytes(b / "entropy.csv"));
  EXPECT_EQ(ea, readBytes(c / "entropy.csv"));
  EXPECT_EQ(readBytes(a / "trajectory.csv"), readBytes(c / "trajectory.csv"));
  const auto summary = nlohmann::json::parse(readBytes(a / "summary.json"));
  EXPECT_TRUE(summary["complete"].get<bool>());
  EXPECT_EQ(summary["strategy"], "cmi_mi");
  EXPECT_EQ(summary["seed"], 3);
  // Another seed gives other noise, hence other entropies.
  const fs::path d = fresh("det_d");
  ASSERT_EQ(run("run --quiet --duration 5 --seed 4 --out " + d.string()).code, 0);
  EXPECT_NE(ea, readBytes(d / "entropy.csv"));
}

TEST(Cli, AnExistingRunFolderIsRefusedUnlessForced) {
  const fs::path out = fresh("exists");
  ASSERT_EQ(run(kShort + " --out " + out.string()).code, 0);
  const std::string before = readBytes(out / "entropy.csv");
  const Result again = run(kShort + " --out " + out.string());
  EXPECT_EQ(again.code, 2);
  EXPECT_NE(again.err.find("--force"), std::string::npos) << again.err;
  EXPECT_EQ(readBytes(out / "entropy.csv"), before);
  EXPECT_EQ(run(kShort + " --force --out " + out.string()).code, 0);
}

TEST(Cli, SigintFinishesTheFrameAndLeavesReadableIncompleteFiles) {
  const fs::path out = fresh("sigint");
  const std::string cmd = "timeout --preserve-status -s INT 3 " + kBin +
                          " run --quiet --duration 600 --out " + out.string() + " --force";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const auto summary = nlohmann::json::parse(readBytes(out / "summary.json"));
  EXPECT_FALSE(summary["complete"].get<bool>());
  EXPECT_TRUE(summary["interrupted"].get<bool>());
  EXPECT_LT(summary["sim_seconds"].get<double>(), 600.0);
  const std::string entropy = readBytes(out / "entropy.csv");
  EXPECT_GT(lines(entropy), 1);
  EXPECT_EQ(entropy.back(), '\n');  // whole rows only
  for (const auto& f : fs::directory_iterator(out))
    EXPECT_EQ(f.path().string().find(".tmp."), std::string::npos) << f.path();
}

}  // namespace
