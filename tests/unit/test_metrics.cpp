// Metric plugins (laplace_pressure, droplet_shape, oscillation_period, kinetic_energy), the
// oscillating_drop initializer and the benchmark scenes, on synthetic particle sets with known answers.
#include "test_helpers.hpp"

#include <meniscus/error.hpp>
#include <meniscus/registry.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

namespace fs = std::filesystem;

namespace meniscus::testing {
namespace {

// Two fluids ("outer" 0, "inner" 1) with sigma = 1, a circular drop, the wcsph scheme (allocates p).
json drop_scene(const json& metrics, double dx = 0.02, double R = 0.25, std::vector<double> centre = {0.5, 0.5}) {
  json s = json::parse(R"({
    "name": "metric_test", "dim": 2,
    "domain": {"min": [0, 0], "max": [1, 1], "periodic": [true, true]},
    "h_over_dx": 1.5, "kernel": "quintic_spline",
    "fluids": [{"name": "outer", "rho0": 1.0, "nu": 0.05}, {"name": "inner", "rho0": 1.0, "nu": 0.05}],
    "surface_tension": [{"between": ["outer", "inner"], "sigma": 1.0}],
    "constants": {"c0": 20.0, "p_b": 0.0},
    "scheme": "wcsph",
    "time": {"tf": 0.01}
  })");
  s["dx"] = dx;
  s["regions"] = json::array({{{"shape", "all"}, {"fluid", "outer"}},
                              {{"shape", "circle"}, {"fluid", "inner"}, {"center", centre}, {"radius", R}}});
  s["metrics"] = metrics;
  return s;
}

std::map<std::string, double> row(const Metric<2>& m, bool final_values = false) {
  std::map<std::string, double> out;
  auto names = m.names();
  auto vals = final_values ? m.final_values() : m.values();
  EXPECT_EQ(names.size(), vals.size());
  for (std::size_t k = 0; k < names.size() && k < vals.size(); ++k) out[names[k]] = vals[k];
  return out;
}

Index count_phase(const Simulation<2>& sim, int phase) {
  Index n = 0;
  for (Index i = 0; i < sim.store.size(); ++i) n += sim.store.integer("phase")[i] == phase;
  return n;
}

void set_pressure_by_phase(Simulation<2>& sim, double p_in, double p_out) {
  double* p = sim.store.scalar("p");
  const int* ph = sim.store.integer("phase");
  for (Index i = 0; i < sim.store.size(); ++i) p[i] = ph[i] == 1 ? p_in : p_out;
}

TEST(Metrics, LaplacePressureOfAPiecewiseConstantField) {
  auto sim = build<2>(drop_scene(json::array({{{"type", "laplace_pressure"}}})));
  ASSERT_EQ(sim->metrics.size(), 1u);
  set_pressure_by_phase(*sim, 4.0, 0.0);
  sim->store.vector("v")[7] = Vec<2>(3.0, 4.0);
  sim->refresh_neighbours();
  auto& m = *sim->metrics[0].metric;
  m.sample(sim->metric_context());
  auto r = row(m);
  double area = 0;  // the current area sum m/rho of the drop
  for (Index i = 0; i < sim->store.size(); ++i)
    if (sim->store.integer("phase")[i] == 1) area += sim->store.scalar("m")[i] / sim->store.scalar("rho")[i];
  const double R_eq = std::sqrt(area / kPi);
  EXPECT_NEAR(area, count_phase(*sim, 1) * 0.02 * 0.02, 1e-3 * area);  // uncompressed at the start
  EXPECT_DOUBLE_EQ(r["dp"], 4.0);
  EXPECT_NEAR(r["dp_exact"], 1.0 / R_eq, 1e-12);
  EXPECT_NEAR(r["dp_exact"], 4.0, 0.04);  // the lattice circle's area is within 2 % of pi R^2
  EXPECT_NEAR(r["dp_rel_err"], std::abs(4.0 - 1.0 / R_eq) * R_eq, 1e-12);
  EXPECT_DOUBLE_EQ(r["max_speed"], 5.0);
  EXPECT_DOUBLE_EQ(r["spurious_ca"], 1.0 * 0.05 * 5.0 / 1.0);  // mu = rho0_outer nu_outer

  // Particles in the margin band do not count: a wrong pressure there changes nothing.
  {
    const Vec<2>* x = sim->store.vector("x");
    double* p = sim->store.scalar("p");
    for (Index i = 0; i < sim->store.size(); ++i)
      if (std::abs((x[i] - Vec<2>(0.5, 0.5)).norm() - R_eq) < 2 * sim->h - 1e-9) p[i] = 100.0;
    m.sample(sim->metric_context());
    EXPECT_DOUBLE_EQ(row(m)["dp"], 4.0);
  }
}

// A static drop's spurious currents fluctuate: one instant can be a lucky low. spurious_ca_max_late
// is the largest of the samples in the second half of the run so far (t >= t_last / 2).
TEST(Metrics, LaplacePressureLateMaximumOfTheSpuriousCurrents) {
  auto sim = build<2>(drop_scene(json::array({{{"type", "laplace_pressure"}}})));
  set_pressure_by_phase(*sim, 4.0, 0.0);
  sim->refresh_neighbours();
  auto& m = *sim->metrics[0].metric;
  const double speeds[] = {10.0, 1.0, 3.0, 2.0, 1.0};  // at t = 0, 1, 2, 3, 4
  for (int k = 0; k < 5; ++k) {
    sim->t = k;
    sim->store.vector("v")[7] = Vec<2>(speeds[k], 0.0);
    m.sample(sim->metric_context());
    if (k == 1) {
      EXPECT_DOUBLE_EQ(row(m)["spurious_ca_max_late"], 0.05 * 1.0);  // t >= 0.5: the start (10) is out
    }
  }
  auto r = row(m);
  EXPECT_DOUBLE_EQ(r["spurious_ca"], 0.05 * 1.0);           // the last sample
  EXPECT_DOUBLE_EQ(r["spurious_ca_max_late"], 0.05 * 3.0);  // max over t = 2, 3, 4; the start (10) is out
  EXPECT_DOUBLE_EQ(row(m, true)["spurious_ca_max_late"], 0.05 * 3.0);
}

TEST(Metrics, LaplacePressureOfADropAcrossThePeriodicCorner) {
  // Drop centred on the corner (0, 0): it is cut in four by the periodic boundaries.
  auto sim = build<2>(drop_scene(json::array({{{"type", "laplace_pressure"}, {"margin", 0.04}}}), 0.02, 0.25, {0.0, 0.0}));
  set_pressure_by_phase(*sim, 2.5, -1.5);
  sim->refresh_neighbours();
  auto& m = *sim->metrics[0].metric;
  m.sample(sim->metric_context());
  EXPECT_DOUBLE_EQ(row(m)["dp"], 4.0);
}

TEST(Metrics, LaplacePressureAveragesOverLateSamples) {
  auto sim = build<2>(drop_scene(json::array({{{"type", "laplace_pressure"}, {"t_average", 0.5}, {"window", 0.0}}})));
  auto& m = *sim->metrics[0].metric;
  sim->refresh_neighbours();
  const double samples[][2] = {{0.0, 10.0}, {0.5, 3.0}, {1.0, 5.0}};
  for (auto& s : samples) {
    sim->t = s[0];
    set_pressure_by_phase(*sim, s[1], 0.0);
    m.sample(sim->metric_context());
  }
  EXPECT_DOUBLE_EQ(row(m)["dp"], 5.0);            // the current sample
  EXPECT_DOUBLE_EQ(row(m, true)["dp"], 4.0);      // mean over t >= 0.5
}

// A WCSPH drop rings at the box's acoustic period L/c0 (here 1/20 = 0.05 s, the default window). The
// summary averages whole windows, so a ringing of any phase leaves the mean untouched, where a plain
// mean over 2.3 periods is off by the ringing's unfinished part; the spread of the window means is the
// uncertainty. dp_exact follows the drop's current area.
TEST(Metrics, LaplacePressureAveragesWholeAcousticPeriods) {
  const double T = 1.0 / 20.0, dp0 = 4.0, amp = 2.0;
  auto final_dp = [&](double phase, double window_end, json extra) {
    json m = {{"type", "laplace_pressure"}, {"t_average", 0.2}};
    m.update(extra);
    auto sim = build<2>(drop_scene(json::array({m})));
    sim->evaluate();  // publishes c_sound = c0, from which the default window L/c0 comes
    auto& metric = *sim->metrics[0].metric;
    for (int k = 0; k * T / 20 <= window_end + 1e-12; ++k) {  // 20 samples a period
      sim->t = k * T / 20;
      set_pressure_by_phase(*sim, dp0 + amp * std::sin(2 * kPi * sim->t / T + phase), 0.0);
      metric.sample(sim->metric_context());
    }
    return row(metric, true);
  };
  for (double phase : {0.0, 1.0, 2.5}) {
    auto r = final_dp(phase, 0.2 + 2.3 * T, json::object());  // 2 complete windows and a part
    EXPECT_NEAR(r["dp"], dp0, 1e-12) << "phase " << phase;
    EXPECT_NEAR(r["dp_rel_err_sd"], 0.0, 1e-12);  // every window the same
    auto plain = final_dp(phase, 0.2 + 2.3 * T, {{"window", 0.0}});
    EXPECT_GT(std::abs(plain["dp"] - dp0), 0.05) << "phase " << phase;  // the plain mean aliases
    EXPECT_TRUE(std::isnan(plain["dp_rel_err_sd"]));
  }
  // A drift between windows shows in the spread: window means 3 and 5 (sd sqrt(2)) over dp_exact.
  {
    auto sim = build<2>(drop_scene(json::array({{{"type", "laplace_pressure"}, {"t_average", 0.0}, {"window", 1.0}}})));
    auto& metric = *sim->metrics[0].metric;
    for (double t : {0.0, 0.5, 1.0, 1.5, 2.0}) {
      sim->t = t;
      set_pressure_by_phase(*sim, t < 1.0 ? 3.0 : 5.0, 0.0);
      metric.sample(sim->metric_context());
    }
    auto r = row(metric, true);
    EXPECT_DOUBLE_EQ(r["dp"], 4.0);
    EXPECT_NEAR(r["dp_rel_err_sd"], std::sqrt(2.0) / r["dp_exact"], 1e-12);
  }
  // R_eq from the current area: the drop's particles at twice the density hold half the area.
  {
    auto sim = build<2>(drop_scene(json::array({{{"type", "laplace_pressure"}}})));
    auto& metric = *sim->metrics[0].metric;
    metric.sample(sim->metric_context());
    const double before = row(metric)["dp_exact"];
    double* rho = sim->store.scalar("rho");
    for (Index i = 0; i < sim->store.size(); ++i)
      if (sim->store.integer("phase")[i] == 1) rho[i] *= 2;
    metric.sample(sim->metric_context());
    EXPECT_NEAR(row(metric)["dp_exact"], before * std::sqrt(2.0), 1e-12 * before);
  }
}

// The largest empty circle: dx/sqrt(2) on a square lattice, dx where one particle is missing (the
// circle through its 4 neighbours).
TEST(Metrics, LargestVoidOfALatticeAndOfHoles) {
  auto sample = [](Simulation<2>& sim) {
    auto& m = *sim.metrics[0].metric;
    m.sample(sim.metric_context());
    return row(m)["largest_void"];
  };
  // One particle moved onto its neighbour's site leaves a hole of radius dx (its 4 neighbours at dx;
  // the doubled site counts once).
  auto open_hole = [](Simulation<2>& sim) {
    Vec<2>* x = sim.store.vector("x");
    Index a = 0;
    for (Index i = 0; i < sim.store.size(); ++i)
      if ((x[i] - Vec<2>(0.325, 0.325)).norm() < 1e-9) a = i;
    ASSERT_NEAR((x[a] - Vec<2>(0.325, 0.325)).norm(), 0.0, 1e-9);
    x[a] += Vec<2>(0.05, 0.0);
  };
  auto sim = build<2>(drop_scene(json::array({{{"type", "largest_void"}, {"every", 0.0}}}), 0.05));
  EXPECT_NEAR(sample(*sim), 1 / std::sqrt(2.0), 1e-3);
  open_hole(*sim);
  EXPECT_NEAR(sample(*sim), 1.0, 2e-3);
  // Evaluated only every `every` seconds and at the last sample (t = tf).
  auto lazy = build<2>(drop_scene(json::array({{{"type", "largest_void"}, {"every", 1.0}}}), 0.05));
  EXPECT_NEAR(sample(*lazy), 1 / std::sqrt(2.0), 1e-3);
  open_hole(*lazy);
  lazy->t = 0.005;
  EXPECT_NEAR(sample(*lazy), 1 / std::sqrt(2.0), 1e-3);  // not due: the last value
  lazy->t = lazy->tf;
  EXPECT_NEAR(sample(*lazy), 1.0, 2e-3);  // the run's last sample
}

TEST(Metrics, LaplacePressureNeedsASchemeThatComputesPressure) {
  json s = drop_scene(json::array({{{"type", "laplace_pressure"}}}));
  s["scheme"] = json::parse(R"({"stages": [{"equations": [{"type": "summation_density"}]}]})");
  try {
    build<2>(s);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'p'"), std::string::npos) << e.what();
  }
}

TEST(Metrics, DropletShapeOfACircleAndAnEllipse) {
  auto sim = build<2>(drop_scene(json::array({{{"type", "droplet_shape"}}}), 0.01));
  sim->refresh_neighbours();
  auto& m = *sim->metrics[0].metric;
  m.sample(sim->metric_context());
  auto r = row(m);
  EXPECT_LT(r["circularity"], 0.03);
  EXPECT_GE(r["circularity"], 0.0);
  EXPECT_DOUBLE_EQ(r["area_drift"], 0.0);
  EXPECT_TRUE(std::isnan(r["ke_final_over_peak"]));  // no motion yet

  // Ellipse with axes a = 0.3 (x) and b = 0.15 (y), repainted: circularity ~ a/b - 1 = 1.
  const Vec<2>* x = sim->store.vector("x");
  int* ph = sim->store.integer("phase");
  const double a = 0.3, b = 0.15;
  for (Index i = 0; i < sim->store.size(); ++i) {
    const Vec<2> d = x[i] - Vec<2>(0.5, 0.5);
    ph[i] = (d[0] / a) * (d[0] / a) + (d[1] / b) * (d[1] / b) < 1 ? 1 : 0;
  }
  auto sim2 = build<2>(drop_scene(json::array({{{"type", "droplet_shape"}}}), 0.01));
  std::copy_n(ph, sim->store.size(), sim2->store.integer("phase"));
  sim2->refresh_neighbours();
  auto& m2 = *sim2->metrics[0].metric;
  m2.sample(sim2->metric_context());
  EXPECT_NEAR(row(m2)["circularity"], a / b - 1, 0.1);
}

TEST(Metrics, DropletShapeAreaAndKineticEnergy) {
  auto sim = build<2>(drop_scene(json::array({{{"type", "droplet_shape"}}})));
  auto& m = *sim->metrics[0].metric;
  Vec<2>* v = sim->store.vector("v");
  double* rho = sim->store.scalar("rho");
  const int* ph = sim->store.integer("phase");
  const Index n = sim->store.size();
  sim->refresh_neighbours();
  for (Index i = 0; i < n; ++i) v[i] = Vec<2>(1.0, 0.0);
  m.sample(sim->metric_context());
  EXPECT_DOUBLE_EQ(row(m)["ke_final_over_peak"], 1.0);
  for (Index i = 0; i < n; ++i) v[i] = Vec<2>(0.0, 0.5);
  for (Index i = 0; i < n; ++i)
    if (ph[i] == 1) rho[i] *= 0.5;  // A = sum m/rho doubles
  m.sample(sim->metric_context());
  auto r = row(m);
  EXPECT_NEAR(r["area_drift"], 1.0, 1e-12);
  EXPECT_NEAR(r["ke_final_over_peak"], 0.25, 1e-12);
}

TEST(Metrics, DropletShapeOfASquare) {
  json s = drop_scene(json::array({{{"type", "droplet_shape"}}}));
  s["regions"][1] = {{"shape", "box"}, {"fluid", "inner"}, {"min", {0.25, 0.25}}, {"max", {0.75, 0.75}}};
  auto sim = build<2>(s);
  sim->refresh_neighbours();
  auto& m = *sim->metrics[0].metric;
  m.sample(sim->metric_context());
  const double c = row(m)["circularity"];
  EXPECT_GT(c, 0.3);             // R_max/R_min = sqrt(2) less the bin averaging
  EXPECT_LT(c, std::sqrt(2.0) - 1 + 1e-9);
}

// Deforms the drop (centre 0.5, 0.5) area-preservingly from its positions x0, x' = c + (1 + e)(x - c),
// y' = c + (y - c)/(1 + e), so that Ixx - Iyy follows e (to first order).
void deform_drop(Simulation<2>& sim, const std::vector<Vec<2>>& x0, double e) {
  Vec<2>* x = sim.store.vector("x");
  for (std::size_t i = 0; i < x0.size(); ++i) {
    const Vec<2> d = x0[i] - Vec<2>(0.5, 0.5);
    x[i] = Vec<2>(0.5 + (1 + e) * d[0], 0.5 + d[1] / (1 + e));
  }
}

// A drop of R = 0.2 (dx = 0.02) with the given metrics, deformed by deform_drop at each sample.
struct SyntheticOscillation {
  std::unique_ptr<Simulation<2>> sim;
  std::vector<Vec<2>> x0;
  explicit SyntheticOscillation(const json& metrics) : sim(build<2>(drop_scene(metrics, 0.02, 0.2))) {
    const Vec<2>* x = sim->store.vector("x");
    x0.assign(x, x + sim->store.size());
  }
  // Every metric samples the drop at time t deformed by e.
  void sample(double t, double e) {
    deform_drop(*sim, x0, e);
    sim->t = t;
    for (auto& m : sim->metrics) m.metric->sample(sim->metric_context());
  }
  Metric<2>& metric(std::size_t k) { return *sim->metrics[k].metric; }
};

TEST(Metrics, OscillationPeriodOfASyntheticSeries) {
  SyntheticOscillation o(json::array({{{"type", "oscillation_period"}, {"R", 0.2}},
                                      {{"type", "oscillation_period"}, {"subtract_mean", false}}}));
  const double T = 0.3245, gamma = 2.0, eps = 0.02;
  for (int k = 0; k <= 160; ++k) {
    const double t = 0.005 * k;
    o.sample(t, eps * std::cos(2 * kPi * t / T) * std::exp(-gamma * t));
  }
  auto& m = o.metric(0);
  auto& m0 = o.metric(1);
  auto r = row(m);
  const double T_lamb = 2 * kPi / std::sqrt(6 * 1.0 / (2.0 * 0.2 * 0.2 * 0.2));
  EXPECT_NEAR(r["period_exact"], T_lamb, 1e-12);
  EXPECT_NEAR(T_lamb, 0.3245, 1e-4);
  EXPECT_NEAR(r["period"], T, 0.01 * T);
  EXPECT_NEAR(r["period_rel_err"], std::abs(r["period"] - T_lamb) / T_lamb, 1e-12);
  EXPECT_NEAR(r["amplitude_decay"], gamma, 0.05 * gamma);
  EXPECT_TRUE(std::isfinite(r["moment_diff"]));
  // The mean of a damped series is not its equilibrium (0 here): without the subtraction the
  // crossings are unbiased.
  auto r0 = row(m0);
  EXPECT_NEAR(r0["period"], T, 0.002 * T);
  EXPECT_NEAR(r0["amplitude_decay"], gamma, 0.05 * gamma);
}

// An offset of s (0.2 of the amplitude here) makes the half cycles alternate long and short: over an
// odd number of them (3 complete ones, crossings of s itself) the crossing period is 4.3% short,
// while period_extrema (from the extremum times) stays within 0.5%.
TEST(Metrics, OscillationPeriodFromExtremaIgnoresAnOffset) {
  SyntheticOscillation o(json::array({{{"type", "oscillation_period"}, {"subtract_mean", false}}}));
  const double T = 0.3, eps = 0.02;
  for (int k = 0; k <= 120; ++k) {  // t in [0, 0.6]: two periods
    const double t = 0.005 * k;
    o.sample(t, eps * (std::sin(2 * kPi * t / T + 0.3) + 0.2));
  }
  auto r = row(o.metric(0));
  EXPECT_GT(std::abs(r["period"] / T - 1), 0.03);
  EXPECT_NEAR(r["period_extrema"], T, 0.005 * T);
}

// Output times follow the steps, so the cadence is only nearly uniform (jittered by up to 4% of it
// here), and a run may end between a peak and the next crossing: the extrema are refined by the
// parabola through unevenly spaced samples, and the last, incomplete half cycle keeps its peak. Over
// t in [0, 0.55] with T = 0.283 there are 3 complete half cycles and a 4th peak at 0.49: period_extrema
// within 0.3% of T from all 4 peaks (measured 5e-6; the sample times of the first 3 alone give -1.1%).
TEST(Metrics, OscillationPeriodFromExtremaOnAnUnevenCadenceKeepsTheLastPeak) {
  SyntheticOscillation o(json::array({{{"type", "oscillation_period"}, {"subtract_mean", false}}}));
  const double T = 0.283, eps = 0.02;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.0002, 0.0002);
  for (int k = 0; k <= 110; ++k) {
    const double t = k == 0 ? 0.0 : 0.005 * k + jitter(rng);
    o.sample(t, eps * std::sin(2 * kPi * t / T) * std::exp(-t));
  }
  auto r = row(o.metric(0));
  EXPECT_NEAR(r["period_extrema"], T, 0.003 * T);
  EXPECT_NEAR(r["period_extrema_rel_err"], std::abs(r["period_extrema"] - r["period_exact"]) / r["period_exact"], 1e-12);
  EXPECT_NEAR(r["period_extrema_viscous_rel_err"], std::abs(r["period_extrema"] - r["period_viscous"]) / r["period_viscous"], 1e-12);
  EXPECT_NEAR(r["amplitude_decay"], 1.0, 0.1);
}

TEST(Metrics, OscillationPeriodNeedsTwoCrossings) {
  auto sim = build<2>(drop_scene(json::array({{{"type", "oscillation_period"}}}), 0.02, 0.2));
  auto& m = *sim->metrics[0].metric;
  for (int k = 0; k < 5; ++k) {
    sim->t = 0.01 * k;
    m.sample(sim->metric_context());
  }
  auto r = row(m);
  EXPECT_TRUE(std::isnan(r["period"]));
  EXPECT_TRUE(std::isnan(r["amplitude_decay"]));
  // R defaults to the equivalent radius of the inner area N dx^2.
  const double R = std::sqrt(count_phase(*sim, 1) * 0.02 * 0.02 / kPi);
  EXPECT_NEAR(r["period_exact"], 2 * kPi / std::sqrt(6.0 / (2.0 * R * R * R)), 1e-12);
}

json band_scene() {
  json s = json::parse(R"({
    "name": "band_test", "dim": 2,
    "domain": {"min": [0, 0], "max": [0.5, 1.0], "periodic": [true, true]},
    "dx": 0.01, "h_over_dx": 1.5, "kernel": "cubic_spline",
    "fluids": [{"name": "outer", "rho0": 1.0, "nu": 0.0}, {"name": "inner", "rho0": 1.0, "nu": 0.0}],
    "surface_tension": [{"between": ["outer", "inner"], "sigma": 1.0}],
    "constants": {"c0": 20.0, "p_b": 0.0},
    "regions": [{"shape": "all", "fluid": "outer", "velocity": [0.05304, 0.05304]},
                {"shape": "box", "fluid": "inner", "min": [0.0, 0.25], "max": [0.5, 0.75], "velocity": [0.05304, 0.05304]}],
    "scheme": "wcsph",
    "time": {"tf": 0.01},
    "metrics": [{"type": "kinetic_energy", "interfaces_y": [0.25, 0.75]}]
  })");
  return s;
}

TEST(Metrics, KineticEnergyOfAUniformTranslation) {
  auto sim = build<2>(band_scene());
  auto& m = *sim->metrics[0].metric;
  sim->refresh_neighbours();
  m.sample(sim->metric_context());
  auto r = row(m);
  EXPECT_EQ(sim->store.size(), 5000);
  EXPECT_NEAR(r["ke_log10_mean"], -6.55, 0.005);  // the reference's value
  EXPECT_DOUBLE_EQ(r["ke_rel_change_max"], 0.0);
  EXPECT_DOUBLE_EQ(r["mixing_fraction"], 0.0);

  // Translate everything by 0.05 in y (5 dx, beyond the 2h band): still no mixing, KE unchanged.
  Vec<2>* x = sim->store.vector("x");
  for (Index i = 0; i < sim->store.size(); ++i) x[i][1] += 0.05;
  sim->refresh_neighbours();
  m.sample(sim->metric_context());
  r = row(m);
  EXPECT_DOUBLE_EQ(r["mixing_fraction"], 0.0);
  EXPECT_NEAR(r["ke_rel_change_max"], 0.0, 1e-12);

  // KE x 1.21, then back: the maximum change is remembered.
  Vec<2>* v = sim->store.vector("v");
  for (Index i = 0; i < sim->store.size(); ++i) v[i] *= 1.1;
  m.sample(sim->metric_context());
  for (Index i = 0; i < sim->store.size(); ++i) v[i] /= 1.1;
  m.sample(sim->metric_context());
  EXPECT_NEAR(row(m)["ke_rel_change_max"], 0.21, 1e-9);
}

TEST(Metrics, KineticEnergyMixingFraction) {
  auto sim = build<2>(band_scene());
  auto& m = *sim->metrics[0].metric;
  sim->refresh_neighbours();
  m.sample(sim->metric_context());
  // Scatter isolated outer particles deep inside the inner band: each is mixed, the rest are not.
  const Vec<2>* x = sim->store.vector("x");
  const int* id = sim->store.integer("id");
  int* ph = sim->store.integer("phase");
  long k = 0;
  for (Index i = 0; i < sim->store.size(); ++i)
    if (std::abs(x[i][1] - 0.5) < 0.1 && id[i] % 7 == 0) { ph[i] = 0; ++k; }
  ASSERT_GT(k, 0);
  m.sample(sim->metric_context());
  EXPECT_DOUBLE_EQ(row(m)["mixing_fraction"], static_cast<double>(k) / sim->store.size());
}

// drop_mode is Lamb's potential flow of the mode: divergence-free and irrotational on each side
// (central differences, to 1e-6 of U/R), radial velocity U cos(n theta) (2D) or U P2(cos theta)
// (3D) at the surface from both sides, so the normal velocity is continuous there.
template <int D>
void check_drop_mode(int n) {
  auto& reg = Registry::instance();
  const auto& e = reg.get(PluginKind::Initializer, "drop_mode", "", "");
  const double U = 0.7, R = 0.2;
  json given = {{"n", n}, {"U", U}, {"R", R}, {"center", D == 2 ? json{0.5, 0.5} : json{0.5, 0.5, 0.5}}};
  auto init = factories<D>(e).initializer(validate_params(e.info.params, given, "", ""));
  Vec<D> c = Vec<D>::Constant(0.5);
  auto vel = [&](const Vec<D>& x) { Vec<D> v; init->apply(x, v); return v; };
  const double hd = 1e-5;
  for (double r : {0.05, 0.15, 0.25, 0.4})
    for (double th : {0.3, 1.1, 2.0}) {
      Vec<D> d = Vec<D>::Zero();
      d[0] = r * std::sin(th) * (D == 3 ? std::cos(0.7) : 1.0);
      d[1] = r * (D == 3 ? std::sin(th) * std::sin(0.7) : std::cos(th));
      if constexpr (D == 3) d[2] = r * std::cos(th);
      double div = 0;
      Eigen::Matrix<double, D, D> J;
      for (int k = 0; k < D; ++k) {
        Vec<D> dk = Vec<D>::Zero();
        dk[k] = hd;
        J.col(k) = (vel(c + d + dk) - vel(c + d - dk)) / (2 * hd);
        div += J(k, k);
      }
      EXPECT_NEAR(div, 0.0, 1e-6 * U / R) << "r " << r << " theta " << th;
      EXPECT_NEAR((J - J.transpose()).norm(), 0.0, 1e-6 * U / R) << "curl, r " << r << " theta " << th;
    }
  for (double th : {0.0, 0.4, 1.3, 2.9}) {
    Vec<D> nrm = Vec<D>::Zero();
    double expect;
    if constexpr (D == 2) {
      nrm << std::cos(th), std::sin(th);
      expect = U * std::cos(n * th);
    } else {
      nrm << std::sin(th), 0.0, std::cos(th);
      const double mu = std::cos(th);
      expect = U * 0.5 * (3 * mu * mu - 1);
    }
    EXPECT_NEAR(vel(c + (R - 1e-9) * nrm).dot(nrm), expect, 1e-6 * U);
    EXPECT_NEAR(vel(c + (R + 1e-9) * nrm).dot(nrm), expect, 1e-6 * U);
  }
}
TEST(Metrics, DropModeInitializerIsLambsPotentialFlow2D) {
  check_drop_mode<2>(2);
  check_drop_mode<2>(3);
}
TEST(Metrics, DropModeInitializerIsLambsPotentialFlow3D) { check_drop_mode<3>(2); }

TEST(Metrics, OscillatingDropInitializerReproducesTheFormula) {
  auto& reg = Registry::instance();
  const auto& e = reg.get(PluginKind::Initializer, "oscillating_drop", "", "");
  json given = {{"V0", 10.0}, {"r0", 0.05}, {"center", {0.5, 0.5}}, {"epsilon", 1.5e-4}};
  auto init = factories<2>(e).initializer(validate_params(e.info.params, given, "", ""));
  const double V0 = 10, r0 = 0.05, eps = 1.5e-4;
  for (auto pt : {Vec<2>(0.55, 0.5), Vec<2>(0.5, 0.6), Vec<2>(0.53, 0.47), Vec<2>(0.3, 0.8), Vec<2>(0.5, 0.5)}) {
    const double X = pt[0] - 0.5, Y = pt[1] - 0.5;
    const double Rs = std::sqrt(X * X + Y * Y + eps * eps);
    const double f = std::exp(-Rs / r0) / r0;
    Vec<2> v;
    init->apply(pt, v);
    EXPECT_NEAR(v[0], V0 * X * (1 - Y * Y / (r0 * Rs)) * f, 1e-12);
    EXPECT_NEAR(v[1], -V0 * Y * (1 - X * X / (r0 * Rs)) * f, 1e-12);
  }
  // On the x axis (y = 0): u = V0 x exp(-x/r0)/r0 (to epsilon), v = 0.
  Vec<2> v;
  init->apply(Vec<2>(0.55, 0.5), v);
  EXPECT_NEAR(v[0], 10 * 0.05 * std::exp(-1.0) / 0.05, 1e-4);
  EXPECT_DOUBLE_EQ(v[1], 0.0);

  // Through a scene region, on every particle.
  json s = drop_scene(json::array(), 0.02, 0.2);
  for (auto& r : s["regions"]) r["velocity"] = {{"type", "oscillating_drop"}, {"V0", 10.0}, {"r0", 0.05}, {"center", {0.5, 0.5}}, {"epsilon", 1.5e-4}};
  auto sim = build<2>(s);
  const Vec<2>* x = sim->store.vector("x");
  const Vec<2>* vel = sim->store.vector("v");
  double vmax = 0;
  for (Index i = 0; i < sim->store.size(); ++i) {
    Vec<2> w;
    init->apply(x[i], w);
    EXPECT_NEAR((vel[i] - w).norm(), 0.0, 1e-9);
    vmax = std::max(vmax, vel[i].norm());
  }
  EXPECT_GT(vmax, 3.0);
  EXPECT_LT(vmax, 10.0 * std::exp(-1.0) + 1e-9);
}

TEST(Metrics, BenchmarkScenesLoad) {
  const std::map<std::string, std::vector<std::string>> expect = {
      {"interface_stability", {"ke_rel_change_max", "mixing_fraction", "ke_log10_mean"}},
      {"static_droplet", {"dp", "dp_exact", "dp_rel_err", "max_speed", "spurious_ca"}},
      {"square_droplet", {"dp", "circularity", "area_drift", "ke_final_over_peak"}},
      {"oscillating_droplet", {"period", "period_exact", "period_rel_err", "amplitude_decay"}},
      {"density_ratio_droplet", {"dp", "dp_exact"}},
  };
  for (auto& [name, names] : expect) {
    SCOPED_TRACE(name);
    const std::string file = source_path("scenes/" + name + ".json");
    ASSERT_TRUE(fs::exists(file));
    json scene = read_json_file(file);
    ASSERT_TRUE(scene.contains("description") && scene.contains("reference"));
    const std::string scheme = scene["scheme"].get<std::string>();
    if (!fs::exists(source_path("schemes/" + scheme + ".json"))) {
      ADD_FAILURE() << "scheme " << scheme << " missing";
      continue;
    }
    auto sim = build_simulation<2>(load_scene(file, {}));
    std::vector<std::string> got;
    for (auto& m : sim->metrics)
      for (auto& nm : m.metric->names()) got.push_back(nm);
    for (auto& nm : names) EXPECT_NE(std::find(got.begin(), got.end(), nm), got.end()) << nm;
    EXPECT_EQ(sim->phases.names, (std::vector<std::string>{"outer", "inner"}));
    EXPECT_EQ(sim->phases.sigma_of(0, 1), 1.0);
    EXPECT_GT(count_phase(*sim, 1), 0);
  }
  // The square droplet is the default scene of `meniscus run`.
  EXPECT_EQ(fs::path(default_scene_path()).filename().string(), "square_droplet.json");
}

}  // namespace
}  // namespace meniscus::testing

namespace meniscus::testing {

// A run that ends before laplace_pressure's t_average, or fills no whole averaging window after it, still reports dp
// (the last sample's, or the plain mean) and says so in summary.json "warnings", with these exact words.
TEST(Metrics, LaplacePressureShortRunsWarnInTheSummary) {
  const json early = run_scene_summary("static_droplet", "lp_short", {"dx=0.05", "time.tf=0.1", "output.vtk=false"});
  ASSERT_EQ(early["exit_code"], 0);
  ASSERT_EQ(early["warnings"].size(), 1u);
  EXPECT_EQ(early["warnings"][0].get<std::string>(),
            "metric laplace_pressure: t_average = 0.5 is past the run's end (t = 0.1): dp is the last sample's, not an "
            "average; lower the metric's t_average or run longer");
  ASSERT_TRUE(early["metrics"]["dp"].is_number());
  std::ifstream csv(early["output_dir"].get<std::string>() + "/metrics.csv");
  std::string line, last;
  while (std::getline(csv, line)) if (!line.empty()) last = line;
  const double dp_last = std::stod(last.substr(last.find(',', last.find(',') + 1) + 1));  // step,t,dp,...
  EXPECT_NEAR(early["metrics"]["dp"].get<double>(), dp_last, 1e-9 * std::abs(dp_last));

  const json partial = run_scene_summary("static_droplet", "lp_partial", {"dx=0.05", "time.tf=0.52", "output.vtk=false"});
  ASSERT_EQ(partial["warnings"].size(), 1u);
  EXPECT_EQ(partial["warnings"][0].get<std::string>(),
            "metric laplace_pressure: the samples since t_average = 0.5 (to t = 0.52) fill no whole window of 0.05: dp is "
            "their plain mean, which may alias the acoustic ringing, and dp_rel_err_sd is not known");
  EXPECT_TRUE(partial["metrics"]["dp_rel_err_sd"].is_null());

  const json full = run_scene_summary("static_droplet", "lp_full", {"dx=0.05", "time.tf=0.65", "output.vtk=false"});
  EXPECT_TRUE(full["warnings"].empty());
}
}  // namespace meniscus::testing
