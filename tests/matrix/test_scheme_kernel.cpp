// Every surface-tension scheme x every kernel on two small, short scenes: the inviscid flat-interface
// scene (nu = 0 must not turn inter-phase averages into 0/0) and a coarse static droplet. Stable
// cells meet their scene's tolerances; the momentum-conserving scheme conserves momentum to round-off.
#include "test_helpers.hpp"

#include <meniscus/run.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <tuple>

namespace fs = std::filesystem;
using namespace meniscus;

namespace {

// The seed schemes (schemes/ tagged "seed").
const std::vector<std::string> kSchemes = meniscus::testing::tagged_schemes("seed");
const std::vector<std::string> kKernels = {"cubic_spline", "quintic_spline", "wendland_c2", "wendland_c4", "gaussian"};

json run(const std::string& scene, const std::string& tag, std::vector<std::string> sets) {
  return meniscus::testing::run_scene_summary(scene, "sk_" + tag, std::move(sets));
}

double metric(const json& s, const std::string& k) { return meniscus::testing::metric_or_nan(s, k); }

class SchemeKernel : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {};

std::string name(const ::testing::TestParamInfo<std::tuple<std::string, std::string>>& i) {
  return std::get<0>(i.param) + "_" + std::get<1>(i.param);
}

}  // namespace

// Flat interfaces translating uniformly at dx = 0.02 to t = 0.1: the exact kinetic energy is constant
// and nothing mixes. Measured 2026-12-13: |KE/KE0 - 1| <= 1.1e-4 over all 25 cells (most 1e-14).
TEST_P(SchemeKernel, InviscidInterfaceKeepsItsKineticEnergy) {
  const auto& [scheme, kernel] = GetParam();
  json s = run("interface_stability", "is_" + scheme + "_" + kernel,
               {"scheme=" + scheme, "kernel=" + kernel, "dx=0.02", "time.tf=0.1", "output.vtk=false", "output.every=0.02"});
  ASSERT_EQ(s["exit_code"], 0) << s["unstable_reason"];
  EXPECT_EQ(s["status"], "completed");
  EXPECT_LT(metric(s, "ke_rel_change_max"), 1e-3);
  EXPECT_EQ(metric(s, "mixing_fraction"), 0.0);
  if (scheme == "momentum_conserving") {
    EXPECT_LT(s["momentum_drift_rel"].get<double>(), 1e-12);
  }
}

// Static droplet at R/dx = 6.25 to t = 0.3, dp averaged over t in [0.15, 0.3]: the Laplace jump
// sigma/R within 25% at this resolution. Measured 2026-12-13: 0.7% to 19% (the largest: shadloo_yildiz_2011
// with Wendland C4; csf 1.7% to 10%).
TEST_P(SchemeKernel, CoarseStaticDropletHoldsTheLaplaceJump) {
  const auto& [scheme, kernel] = GetParam();
  json s = run("static_droplet", "sd_" + scheme + "_" + kernel,
               {"scheme=" + scheme, "kernel=" + kernel, "dx=0.04", "time.tf=0.3", "output.vtk=false", "metrics.0.t_average=0.15"});
  ASSERT_EQ(s["exit_code"], 0) << s["unstable_reason"];
  EXPECT_EQ(s["status"], "completed");
  EXPECT_LT(metric(s, "dp_rel_err"), 0.25);
  if (scheme == "momentum_conserving") {
    EXPECT_LT(s["momentum_drift_rel"].get<double>(), 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(All, SchemeKernel, ::testing::Combine(::testing::ValuesIn(kSchemes), ::testing::ValuesIn(kKernels)), name);
