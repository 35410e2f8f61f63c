// Reduced runs of the benchmark scenes through the whole runner, against their analytic values.
#include "test_helpers.hpp"

#include <meniscus/run.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

using namespace meniscus;

namespace {

json run(const std::string& scene, const std::string& tag, std::vector<std::string> sets) {
  RunOptions o;
  o.scene = meniscus::testing::source_path("scenes/" + scene + ".json");
  o.out = meniscus::testing::temp_dir() + "/scene_" + tag;
  o.force = true;
  o.progress = false;
  o.verdict = false;
  sets.push_back("output.vtk=false");
  o.sets = sets;
  EXPECT_EQ(run_scene(o), 0) << scene;
  std::ifstream in(o.out + "/summary.json");
  return json::parse(in);
}

double metric(const json& s, const char* k) { return s["metrics"][k].get<double>(); }

// Square droplet at dx = 0.02 (4 s): relaxes to a circle; Laplace jump sigma/R_eq within 3%
// (measured 0.3%), circularity below 0.05 (measured 0.016, from 0.32 at t = 0).
TEST(Scenes, SquareDropletRelaxesToTheLaplaceJump) {
  json s = run("square_droplet", "square", {"dx=0.02"});
  EXPECT_LT(metric(s, "dp_rel_err"), 0.03);
  EXPECT_LT(metric(s, "circularity"), 0.05);
  EXPECT_LT(std::abs(metric(s, "area_drift")), 0.02);
}

// Static droplet with csf (4 s): dp within 5% of sigma/R (measured 1.5%).
TEST(Scenes, StaticDropletCsfLaplaceJump) {
  json s = run("static_droplet", "static", {});
  EXPECT_LT(metric(s, "dp_rel_err"), 0.05);
  EXPECT_LT(metric(s, "spurious_ca"), 0.01);
}

// The reference's interface study: with the curvature over 1.5 h the uniform translation keeps its
// kinetic energy (log10 mean KE = -6.55, the reference's value; measured -6.551).
TEST(Scenes, InterfaceStabilityWithLargerCurvatureSmoothingKeepsKineticEnergy) {
  json s = run("interface_stability", "interface", {"scheme.stages.4.equations.0.h_factor=1.5"});
  EXPECT_NEAR(metric(s, "ke_log10_mean"), -6.55, 0.02);
  EXPECT_LT(metric(s, "ke_rel_change_max"), 1e-2);
  EXPECT_LT(metric(s, "mixing_fraction"), 1e-3);
}

// Density ratio 1000 with the number-density volumes of adami_2010: stable (a short run).
TEST(Scenes, DensityRatioDropletRunsStably) {
  json s = run("density_ratio_droplet", "ratio", {"time.tf=0.05"});
  EXPECT_EQ(s["status"], "completed");
  EXPECT_LT(metric(s, "max_speed"), 1.0);
}

}  // namespace
