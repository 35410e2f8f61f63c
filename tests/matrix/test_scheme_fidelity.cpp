// Scheme fidelity at reduced size: every shipped seed surface-tension scheme (schemes/ tagged "seed")
// converges on the static droplet, and the remedy of the momentum-conserving tensor (the S* shift)
// keeps the square droplet stable where the plain tensor is not; singularity_removal on the smoothed
// colour keeps a static drop quiet where the particle colour does not.
#include "test_helpers.hpp"

#include <meniscus/run.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace meniscus;

namespace {

using meniscus::testing::tagged_schemes;

json run(const std::string& scene, const std::string& tag, std::vector<std::string> sets) {
  sets.push_back("output.vtk=false");
  return meniscus::testing::run_scene_summary(scene, "fid_" + tag, std::move(sets));
}

double metric(const json& s, const std::string& k) { return meniscus::testing::metric_or_nan(s, k); }

class SeedScheme : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST(SchemeFidelity, TheFiveSeedSchemesAreTagged) { EXPECT_EQ(tagged_schemes("seed").size(), 5u); }

// Static droplet started at its Laplace pressure, to t = 0.6, dp averaged over whole acoustic periods
// from t = 0.2 (8 windows of L/c0 = 0.05): the error at R/dx = 20 is below that at R/dx = 10, or within
// the two runs' reported uncertainty of it.
TEST_P(SeedScheme, LaplaceErrorFallsFromRdx10To20) {
  const std::string scheme = GetParam();
  auto at = [&](const char* dx) {
    return run("static_droplet", "lc_" + scheme + "_" + dx, {"scheme=" + scheme, std::string("dx=") + dx, "time.tf=0.6", "metrics.0.t_average=0.2"});
  };
  const json coarse = at("0.025"), fine = at("0.0125");
  ASSERT_EQ(coarse["exit_code"], 0) << coarse["unstable_reason"];
  ASSERT_EQ(fine["exit_code"], 0) << fine["unstable_reason"];
  const double e10 = metric(coarse, "dp_rel_err"), e20 = metric(fine, "dp_rel_err");
  const double sd = std::max(metric(coarse, "dp_rel_err_sd"), metric(fine, "dp_rel_err_sd"));
  ASSERT_TRUE(std::isfinite(e10) && std::isfinite(e20) && std::isfinite(sd));
  EXPECT_LT(e20, e10 + sd) << scheme << ": " << e10 << " at R/dx = 10, " << e20 << " at R/dx = 20, sd " << sd;
  EXPECT_LT(e20, 0.02) << scheme;  // and within 2% at R/dx = 20
}

INSTANTIATE_TEST_SUITE_P(Shipped, SeedScheme, ::testing::ValuesIn(tagged_schemes("seed")),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

// The plain capillary tensor S = delta_s (I - n n) attracts particles across the interface, more so
// as the resolution rises (measured on 2026-12-22 without regularisation: dp error 2.1% at R/dx = 10,
// 52% at R/dx = 20); the shifted S* = S - I max(delta_s) does not. Static droplet at R/dx = 20: the
// plain tensor without the transport-velocity remedy misses the jump by far more than the shipped
// default (S* and transport velocity), or goes unstable.
TEST(SchemeFidelity, ShiftedStressTensorRemediesTheTensileInstability) {
  const std::vector<std::string> common = {"scheme=momentum_conserving", "dx=0.0125", "time.tf=0.6", "metrics.0.t_average=0.2"};
  auto sets = common;
  sets.insert(sets.end(), {"scheme.stages.forces.equations.tensor_surface_force.shift_by_max_delta=false", "constants.tvf=false"});
  const json plain = run("static_droplet", "mc_plain", sets), shifted = run("static_droplet", "mc_default", common);
  ASSERT_EQ(shifted["exit_code"], 0) << shifted["unstable_reason"];
  const double e_shifted = metric(shifted, "dp_rel_err");
  EXPECT_LT(e_shifted, 0.02);
  // The plain tensor either goes unstable or misses the jump by far more.
  if (plain["exit_code"] == 0) {
    EXPECT_GT(metric(plain, "dp_rel_err"), 5 * e_shifted + 0.05);
  }
}

// singularity_removal's modified pressure p* = p - sigma kappa c on the particle colour c: a particle of the
// other fluid in the band keeps its full pressure among reduced neighbours and is driven into the drop,
// and the static drop (R/dx = 12.5) rings up after t ~ 1. On the smoothed colour (the shipped default)
// p* is continuous and the drop stays quiet. To t = 2, dp from t = 1.
TEST(SchemeFidelity, SingularityRemovalOnTheSmoothedColourStaysQuiet) {
  const std::vector<std::string> common = {"scheme=singularity_removal", "time.tf=2", "metrics.0.t_average=1"};
  auto particle = common;
  particle.insert(particle.end(), {"scheme.stages.modified_pressure.equations.0.colour=c",
                                   "scheme.stages.forces.equations.singularity_force.colour=c"});
  const json smooth = run("static_droplet", "sr_smooth", common), raw = run("static_droplet", "sr_particle", particle);
  ASSERT_EQ(smooth["exit_code"], 0) << smooth["unstable_reason"];
  const double ca = metric(smooth, "spurious_ca_max_late");
  // measured: c_smooth dp +1.0%, spurious Ca 5e-4; c: dp +4%, spurious Ca 8e-3
  EXPECT_LT(metric(smooth, "dp_rel_err"), 0.02);
  EXPECT_LT(ca, 1e-3);
  if (raw["exit_code"] == 0) {
    EXPECT_GT(metric(raw, "spurious_ca_max_late"), 3 * ca);
  }
}
