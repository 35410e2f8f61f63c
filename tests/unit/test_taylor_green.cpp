// Validation: the Taylor-Green vortex (Re = 100, 50 x 50) through the whole runner.
#include "test_helpers.hpp"

#include <meniscus/run.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace meniscus;

namespace {
json run_tg(const std::string& tag, std::vector<std::string> sets) {
  RunOptions o;
  o.scene = meniscus::testing::source_path("scenes/taylor_green.json");
  o.out = meniscus::testing::temp_dir() + "/tg_validation_" + tag;
  o.sets = std::move(sets);
  o.force = true;
  o.progress = false;
  o.verdict = false;
  EXPECT_EQ(run_scene(o), 0);
  std::ifstream in(o.out + "/summary.json");
  return json::parse(in);
}
}  // namespace

TEST(Validation, TaylorGreenDecayRate) {
  json s = run_tg("pec", {});
  const double err = s["metrics"]["decay_rate_rel_err"].get<double>();
  RecordProperty("decay_rate_rel_err", std::to_string(err));
  // The tolerance: the fitted decay rate of max|v| over t in [0, 1] within 10% of 8 pi^2 / Re.
  // Measured 2026-12-13: 1.8% with the transport-velocity scheme on a lattice jittered by 0.1 dx
  // (28% on the perfect lattice, whose symmetry keeps the background pressure from acting).
  EXPECT_LT(err, 0.10);
  EXPECT_EQ(s["status"], "completed");
}

// Kick-drift-kick drifts with dx_dt = v^{n+1/2} + dv (dx_dt is kicked with v); with the stale v of the
// last evaluation the same scene gained kinetic energy ninefold by t = 1.
TEST(Validation, TaylorGreenDecayRateKickDriftKick) {
  json s = run_tg("kdk", {"scheme.integrator=kick_drift_kick"});
  EXPECT_LT(s["metrics"]["decay_rate_rel_err"].get<double>(), 0.10);  // measured 2.7%
  EXPECT_EQ(s["status"], "completed");
}
