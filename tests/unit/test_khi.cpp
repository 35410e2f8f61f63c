// Kelvin-Helmholtz instability with surface tension (issue 8): the growth-rate fit, the shear_layer
// initializer, the kelvin_helmholtz metric on a synthetic mode, and the scene at reduced size against
// the inviscid dispersion relation (unstable at Ri = 0.5, stable at Ri = 2).
#include "test_helpers.hpp"

#include "../../plugins/metrics/interface_mode.hpp"

#include <meniscus/error.hpp>
#include <meniscus/registry.hpp>
#include <meniscus/run.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>

using namespace meniscus;

namespace {

namespace sm = meniscus::single_mode;

// Noise-free samples of each linear shape give back their rate; cosh and sinh from t = 0 (the sinh fit
// leaves the a = 0 sample out), the straight line of Exp any sign; a constant amplitude is rate 0.
TEST(KelvinHelmholtz, GrowthFitRecoversTheRateOfEachShape) {
  std::vector<double> t, lc, ls, le, flat;
  for (int i = 0; i <= 60; ++i) {
    const double ti = 0.02 * i;
    t.push_back(ti);
    lc.push_back(std::log(0.03 * std::cosh(2.1 * ti)));
    ls.push_back(i == 0 ? -INFINITY : std::log(0.004 * std::sinh(1.3 * ti)));
    le.push_back(std::log(0.01) - 0.7 * ti);
    flat.push_back(std::log(0.02));
  }
  EXPECT_NEAR(sm::fit_growth_rate(t, lc, sm::Growth::Cosh), 2.1, 1e-6);
  EXPECT_NEAR(sm::fit_growth_rate(t, ls, sm::Growth::Sinh), 1.3, 1e-6);
  EXPECT_NEAR(sm::fit_growth_rate(t, le, sm::Growth::Exp), -0.7, 1e-12);
  EXPECT_NEAR(sm::fit_growth_rate(t, flat, sm::Growth::Cosh), 0.0, 1e-6);
  // a sinh read as a cosh is a different (wrong) rate: the shape matters
  EXPECT_GT(std::abs(sm::fit_growth_rate(t, ls, sm::Growth::Cosh) - 1.3), 0.1);
  EXPECT_TRUE(std::isnan(sm::fit_growth_rate({0.0, 0.1}, {0.0, 0.1}, sm::Growth::Cosh)));
}

// shear_layer: the stream U plus a potential flow on each side of y0 (divergence- and curl-free by
// central differences), normal velocity v0 sin(k (x - x0)) continuous across y0, tangential jump
// 2 v0 cos(k (x - x0)), decaying as exp(-k |y - y0|).
TEST(KelvinHelmholtz, ShearLayerInitializerIsAVortexSheetMode) {
  auto& reg = Registry::instance();
  const auto& e = reg.get(PluginKind::Initializer, "shear_layer", "", "");
  const double U = -0.5, v0 = 0.03, lambda = 0.8, y0 = 0.1, x0 = 0.05, k = 2 * kPi / lambda;
  json given = {{"U", U}, {"v0", v0}, {"wavelength", lambda}, {"y0", y0}, {"x0", x0}};
  auto init = factories<2>(e).initializer(validate_params(e.info.params, given, "", ""));
  auto vel = [&](double x, double y) { Vec<2> v; init->apply(Vec<2>(x, y), v); return v; };
  const double hd = 1e-6;
  for (double y : {-0.4, -0.1, 0.05, 0.15, 0.3})
    for (double x : {0.0, 0.17, 0.5, 0.71}) {
      const Vec<2> dvx = (vel(x + hd, y) - vel(x - hd, y)) / (2 * hd), dvy = (vel(x, y + hd) - vel(x, y - hd)) / (2 * hd);
      EXPECT_NEAR(dvx[0] + dvy[1], 0.0, 1e-6 * k * v0) << x << " " << y;  // divergence
      EXPECT_NEAR(dvx[1] - dvy[0], 0.0, 1e-6 * k * v0) << x << " " << y;  // curl
    }
  for (double x : {0.0, 0.2, 0.33, 0.6}) {
    const Vec<2> below = vel(x, y0 - 1e-12), above = vel(x, y0 + 1e-12);
    EXPECT_NEAR(below[1], v0 * std::sin(k * (x - x0)), 1e-9);
    EXPECT_NEAR(above[1], below[1], 1e-9);
    EXPECT_NEAR(below[0] - above[0], 2 * v0 * std::cos(k * (x - x0)), 1e-9);
    EXPECT_NEAR(below[0] + above[0], 2 * U, 1e-9);
    EXPECT_NEAR(vel(x, y0 - 0.5)[1], v0 * std::exp(-k * 0.5) * std::sin(k * (x - x0)), 1e-12);
  }
  auto plain = factories<2>(e).initializer(validate_params(e.info.params, json{{"U", 0.25}}, "", ""));
  Vec<2> v;
  plain->apply(Vec<2>(0.3, -0.2), v);
  EXPECT_EQ(v, Vec<2>(0.25, 0.0));  // v0 = 0: the plain stream
}

json scene_json() { return read_json_file(meniscus::testing::source_path("scenes/kelvin_helmholtz.json")); }

std::map<std::string, double> row(const Metric<2>& m) {
  std::map<std::string, double> out;
  auto names = m.names();
  auto vals = m.values();
  for (std::size_t q = 0; q < names.size() && q < vals.size(); ++q) out[names[q]] = vals[q];
  return out;
}

// The metric on the scene's particles moved by hand: the first-order area-preserving (potential)
// displacement of an interface mode eta = A(t) sin(k (x - c t)) between the flat walls at |y| = 0.5,
// A(t) = (v0/n) sinh(n t) with n = 1.7 and c = 0.3 chosen unlike the scene's: the amplitude, the fit and
// the drift come back to 1% (the volume integral is exact to first order; k A <= 0.14 here), the exact
// values are the scene's (Ri = 0.5: n = k/3, c = 1/6).
TEST(KelvinHelmholtz, MetricMeasuresASyntheticGrowingDriftingMode) {
  auto sim = meniscus::testing::build<2>(scene_json(), {"dx=0.01"});
  ASSERT_EQ(sim->metrics.size(), 1u);
  auto& m = *sim->metrics[0].metric;
  Vec<2>* x = sim->store.vector("x");
  const int* wall = sim->store.integer("wall");
  const std::vector<Vec<2>> X(x, x + sim->store.size());
  const double k = 2 * kPi, v0 = 0.01, n = 1.7, c = 0.3, d = 0.5;
  double amax = 0;
  for (int s = 0; s <= 60; ++s) {
    const double t = 0.02 * s, A = v0 / n * std::sinh(n * t);
    for (Index i = 0; i < sim->store.size(); ++i) {
      if (wall[i]) continue;
      // depth d = 0.5 to the wall on each side: cosh/sinh, so that the walls stay flat
      const double Y = X[i][1], th = k * (X[i][0] - c * t), q = k * (d - std::abs(Y)), sd = std::sinh(k * d);
      x[i] = X[i] + A * Vec<2>((Y < 0 ? 1.0 : -1.0) * std::cosh(q) / sd * std::cos(th), std::sinh(q) / sd * std::sin(th));
    }
    sim->t = t;
    m.sample(sim->metric_context());
    amax = std::max(amax, A);
  }
  auto r = row(m);
  EXPECT_NEAR(r["growth_rate_exact"], k / 3, 1e-12);
  EXPECT_NEAR(r["n2_exact"], k * k / 9, 1e-12);
  EXPECT_NEAR(r["richardson"], 0.5, 1e-12);
  EXPECT_NEAR(r["phase_speed_exact"], 1.0 / 6, 1e-12);
  EXPECT_NEAR(r["growth_rate"], n, 0.01 * n);
  EXPECT_NEAR(r["phase_speed"], c, 0.01 * c);
  EXPECT_NEAR(r["a"], amax, 0.01 * amax);
  EXPECT_NEAR(r["a_over_a0"], amax / (v0 / (k / 3)), 0.01 * amax / (v0 / (k / 3)));  // a0 = v0/n_exact
  EXPECT_NEAR(r["a_exact_over_a0"], std::sinh(k / 3 * 1.2), 1e-9);                  // the scene's linear theory at t = 1.2
  EXPECT_NEAR(r["growth_rate_rel_err"], std::abs(r["growth_rate"] - k / 3) / (k / 3), 1e-12);

  // start = velocity needs v0 (or a0) for its amplitude scale
  json bad = scene_json();
  bad["metrics"][0].erase("v0");
  EXPECT_THROW(meniscus::testing::build<2>(bad), InputError);
}

json run(const std::string& tag, std::vector<std::string> sets) {
  return meniscus::testing::run_scene_file("kelvin_helmholtz", "khi_" + tag, std::move(sets));
}

double metric(const json& s, const char* k) { return meniscus::testing::summary_metric(s, k); }

// The scene at dx = 0.02 (50 particles per wavelength, 3000 fluid particles) to tf = 1.3 (the fit ends
// at a = 0.03 lambda near t = 1.2): the fitted rate within 10% of the inviscid n = k/3 = 2.094 at
// Ri = 0.5. Measured +5.0% (+2.8% at the scene's dx = 0.0125, +2.1% at 0.01: the discretisation error,
// mostly a surface tension ~6% weak); 10% is twice the measured error. Without the surface-tension
// force the rate is 2.95 (+41%, the next test), with nu = 1e-4 1.80 (-14%), with twice sigma the mode
// is neutral. The drift speed within 6% of c = 1/6 (measured -3.6%; equal densities would give 0), and
// the amplitude grows as sinh(n t): a/a0 > 5 at t = 1.3 (measured 8.0; sinh(n 1.3) = 7.5).
TEST(KelvinHelmholtz, ReducedGrowsAtTheLinearRate) {
  json s = run("unstable", {"dx=0.02", "time.tf=1.3"});
  EXPECT_EQ(s["status"], "completed");
  EXPECT_NEAR(metric(s, "growth_rate_exact"), 2 * kPi / 3, 1e-9);
  EXPECT_NEAR(metric(s, "richardson"), 0.5, 1e-9);
  EXPECT_LT(metric(s, "growth_rate_rel_err"), 0.10);
  EXPECT_NEAR(metric(s, "phase_speed"), 1.0 / 6, 0.06 / 6);
  EXPECT_GT(metric(s, "a_over_a0"), 5.0);
}

// The same with the CSF force replaced by a second (zero) body force: the surface tension is gone from
// the dynamics but not from the metric's reference, so the run must miss n = 2.094 by far and grow at
// the rate without surface tension, k sqrt(rho_l rho_h) dU/(rho_l + rho_h) = 2.962 (measured 2.950):
// the reduced test above can fail when the surface tension is wrong.
TEST(KelvinHelmholtz, ReducedWithoutTheSurfaceForceGrowsAtTheBareRate) {
  json s = run("no_surface_force", {"dx=0.02", "time.tf=1.3", "scheme.stages.4.equations.0.type=body_force"});
  EXPECT_EQ(s["status"], "completed");
  EXPECT_GT(metric(s, "growth_rate_rel_err"), 0.3);
  EXPECT_NEAR(metric(s, "growth_rate"), 2 * kPi * std::sqrt(2.0) / 3, 0.05 * 2.962);
}

// Ri = 2 (sigma = 2/(3 pi)), above the critical Ri = 1: n^2 = -8.77, the interface oscillates at omega =
// 2.96 with a/a0 = |sin(omega t)| <= 1 (a0 = v0/omega) and must not grow: a_max_over_a0 below 1.3 to
// tf = 1.5 (measured 1.125; 1.066 at dx = 0.0125), where the unstable case passes 8 by t = 1.3; and the
// kinetic energy check (health.ke_growth = 1.05) must not have stopped it.
TEST(KelvinHelmholtz, ReducedAboveTheCriticalRichardsonNumberStaysStable) {
  json s = run("stable", {"dx=0.02", "surface_tension.0.sigma=0.2122065907891938"});
  EXPECT_EQ(s["status"], "completed");
  EXPECT_NEAR(metric(s, "richardson"), 2.0, 1e-9);
  EXPECT_LT(metric(s, "n2_exact"), 0.0);
  EXPECT_EQ(metric(s, "growth_rate_exact"), 0.0);
  EXPECT_LT(metric(s, "a_max_over_a0"), 1.3);
  EXPECT_GT(metric(s, "a_max_over_a0"), 0.7);  // it did oscillate (the first half-period peaks at t = 0.53)
}

}  // namespace
