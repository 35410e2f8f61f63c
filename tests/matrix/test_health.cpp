// Health criteria of a run: each one trips on a state built to trip it, stops the run with exit code
// 3, names itself in summary.json, dumps the offending particles and keeps the last healthy state.
#include "test_helpers.hpp"

#include <meniscus/checkpoint.hpp>
#include <meniscus/run.hpp>
#include <meniscus/scene.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using namespace meniscus;

namespace {

// Two fluids in the left and right halves of a periodic box, moving through each other with no
// force at all: the particles pass ballistically, so the fluids interpenetrate and rows collide.
json ballistic_scene() {
  return json::parse(R"({
    "name": "ballistic", "dim": 2,
    "domain": {"min": [0, 0], "max": [1, 1], "periodic": [true, true]},
    "dx": 0.05, "h_over_dx": 1.3, "kernel": "wendland_c2",
    "fluids": [{"name": "a", "rho0": 1.0, "nu": 0.0}, {"name": "b", "rho0": 1.0, "nu": 0.0}],
    "regions": [{"shape": "all", "fluid": "a", "velocity": [1, 0]},
                {"shape": "box", "min": [0.5, 0], "max": [1, 1], "fluid": "b", "velocity": [-1, 0]}],
    "scheme": {"integrator": "kick_drift_kick", "stages": [{"name": "forces", "equations": [{"type": "body_force"}]}]},
    "time": {"tf": 0.2, "dt": 0.002},
    "output": {"every": 0.01, "vtk": false},
    "health": {"max_speed_over_c": 0}
  })");
}

json run_json(const json& scene, const std::string& tag, int expect_rc) {
  const std::string dir = meniscus::testing::temp_dir() + "/health_" + tag;
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir + "/scene.json") << scene.dump(2);
  RunOptions o;
  o.scene = dir + "/scene.json";
  o.out = dir + "/out";
  o.progress = false;
  o.verdict = false;
  EXPECT_EQ(run_scene(o), expect_rc) << tag;
  std::ifstream in(o.out + "/summary.json");
  return json::parse(in);
}

}  // namespace

// A time step far above the surface-tension limit breaks the droplet's interface up; with the speed
// check off, the mixing criterion is the one that stops the run.
TEST(Health, MixingTripsWhenTheInterfaceBreaksUp) {
  json sc = read_json_file(meniscus::testing::source_path("scenes/static_droplet.json"));
  sc["time"]["dt"] = 0.004;
  sc["time"]["allow_unstable_dt"] = true;
  sc["output"] = {{"every", 0.01}, {"vtk", false}};
  sc["health"] = {{"max_speed_over_c", 0}, {"mixing_fraction", 0.01}};
  json s = run_json(sc, "mixing", 3);
  EXPECT_EQ(s["status"], "unstable");
  EXPECT_EQ(s["unstable_criterion"], "mixing");
  EXPECT_NE(s["unstable_reason"].get<std::string>().find("inside another fluid"), std::string::npos);
  EXPECT_GT(s["unstable_time"].get<double>(), 0.0);
  ASSERT_TRUE(s["unstable_particles"].is_string());
  EXPECT_TRUE(fs::exists(s["unstable_particles"].get<std::string>()));
}

// The same scene with a stable time step: the interface holds and the criterion stays quiet.
TEST(Health, MixingStaysQuietOnAStableDroplet) {
  json sc = read_json_file(meniscus::testing::source_path("scenes/static_droplet.json"));
  sc["dx"] = 0.04;
  sc["time"]["tf"] = 0.3;
  sc["output"] = {{"every", 0.05}, {"vtk", false}};
  sc["health"] = {{"mixing_fraction", 0.01}};
  json s = run_json(sc, "mixing_quiet", 0);
  EXPECT_EQ(s["status"], "completed");
}

TEST(Health, MixingIsOffByDefault) {
  json s = run_json(ballistic_scene(), "mixing_off", 0);
  EXPECT_EQ(s["status"], "completed");
}

TEST(Health, ClumpingTripsOnParticlesRunningIntoEachOther) {
  json sc = ballistic_scene();
  sc["health"]["min_distance_over_dx"] = 0.3;
  json s = run_json(sc, "clumping", 3);
  EXPECT_EQ(s["unstable_criterion"], "clumping");
  // Head-on rows close a gap of one dx at relative speed 2: below 0.3 dx after t = 0.35 dx.
  EXPECT_NEAR(s["unstable_time"].get<double>(), 0.35 * 0.05, 0.003);
}

TEST(Health, KineticEnergyGrowthTripsAgainstItsReference) {
  json sc = ballistic_scene();
  sc["regions"][1]["velocity"] = json::array({1, 0});
  sc["health"]["ke_reference"] = 0.1;  // KE is 0.5, constant
  sc["health"]["ke_growth"] = 2;
  json s = run_json(sc, "ke", 3);
  EXPECT_EQ(s["unstable_criterion"], "ke_growth");
  EXPECT_EQ(s["unstable_step"], 0);
}

// A time step far above the surface-tension limit (opted into) blows the static droplet up: the run
// stops with the right criterion and keeps a restartable healthy state from before the blow-up.
TEST(Health, TimeStepAboveTheSurfaceTensionLimitIsDetectedAsUnstable) {
  json sc = read_json_file(meniscus::testing::source_path("scenes/static_droplet.json"));
  sc["time"]["dt"] = 0.004;
  sc["time"]["allow_unstable_dt"] = true;
  sc["time"]["tf"] = 1.0;
  sc["output"] = {{"every", 0.01}, {"vtk", false}};
  json s = run_json(sc, "dt", 3);
  EXPECT_EQ(s["unstable_criterion"], "speed_above_sound");
  ASSERT_TRUE(s["checkpoint_t"].is_number());
  EXPECT_LT(s["checkpoint_t"].get<double>(), s["unstable_time"].get<double>());
  // The dump holds the offenders (offender = 1) and their neighbours.
  std::ifstream vtu(s["unstable_particles"].get<std::string>());
  std::string text((std::istreambuf_iterator<char>(vtu)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("Name=\"offender\""), std::string::npos);
  // The checkpoint is the state at checkpoint_t: it restores into the same scene.
  json ck = checkpoint_scene(s["checkpoint"].get<std::string>());
  EXPECT_EQ(ck["name"], "static_droplet");
  // No NaN reached the series.
  std::ifstream series(s["output_dir"].get<std::string>() + "/series.csv");
  std::string line;
  std::getline(series, line);
  int rows = 0;
  while (std::getline(series, line)) {
    ++rows;
    std::stringstream ss(line);
    std::string field;
    for (int k = 0; k < 5 && std::getline(ss, field, ','); ++k) EXPECT_EQ(field.find("nan"), std::string::npos) << line;  // step..max_speed
  }
  EXPECT_GT(rows, 0);
}
