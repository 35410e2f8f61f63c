// Three-phase interaction (issue 8): the phase-wise CSF (multiphase_csf_force, schemes/multiphase_csf.json)
// and the triple_junction metric. The split of pairwise tensions into phase tensions; with two fluids
// the phase-wise force is the two-phase CSF; the metric on synthetic lenses of known angles; and the
// lens scene at reduced size against Neumann's triangle.
#include "test_helpers.hpp"

#include "../../plugins/surface_tension/multiphase_csf.hpp"

#include <meniscus/error.hpp>
#include <meniscus/registry.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

using namespace meniscus;
using meniscus::testing::source_path;

namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

PhaseTable table(int n, const std::vector<std::tuple<int, int, double>>& pairs) {
  PhaseTable ph;
  for (int i = 0; i < n; ++i) {
    ph.names.push_back("f" + std::to_string(i));
    ph.rho0.push_back(1.0);
    ph.nu.push_back(0.0);
    ph.colour.push_back(i == 0 ? 0.0 : 1.0);
  }
  ph.sigma.assign(static_cast<std::size_t>(n * n), 0.0);
  for (auto [a, b, s] : pairs) ph.sigma[a * n + b] = ph.sigma[b * n + a] = s;
  return ph;
}

// ---- sigma_i decomposition ------------------------------------------------------------------------

TEST(MultiphaseCsf, PhaseSigmaDecomposition) {
  // one fluid: no tension; two: split equally
  EXPECT_EQ(st::phase_sigmas(table(1, {})), std::vector<double>({0.0}));
  EXPECT_EQ(st::phase_sigmas(table(2, {{0, 1, 0.7}})), std::vector<double>({0.35, 0.35}));
  // the lens scene: sigma(upper, lower) = 1, sigma(lens, .) = 0.8 -> 0.5, 0.5, 0.3
  const auto lens = st::phase_sigmas(table(3, {{0, 1, 1.0}, {2, 0, 0.8}, {2, 1, 0.8}}));
  ASSERT_EQ(lens.size(), 3u);
  EXPECT_NEAR(lens[0], 0.5, 1e-15);
  EXPECT_NEAR(lens[1], 0.5, 1e-15);
  EXPECT_NEAR(lens[2], 0.3, 1e-15);
  // an asymmetric triple: sigma_i = (sigma_ij + sigma_ik - sigma_jk)/2 reproduces every pair
  const PhaseTable t3 = table(3, {{0, 1, 1.0}, {0, 2, 0.7}, {1, 2, 0.5}});
  const auto s3 = st::phase_sigmas(t3);
  EXPECT_NEAR(s3[0], 0.6, 1e-15);
  EXPECT_NEAR(s3[1], 0.4, 1e-15);
  EXPECT_NEAR(s3[2], 0.1, 1e-15);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (i != j) {
        EXPECT_NEAR(s3[i] + s3[j], t3.sigma_of(i, j), 1e-14);
      }
  // four fluids built from phase tensions: recovered exactly
  const std::vector<double> want = {0.2, 0.3, 0.4, 0.5};
  std::vector<std::tuple<int, int, double>> pairs;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) pairs.emplace_back(i, j, want[i] + want[j]);
  const auto s4 = st::phase_sigmas(table(4, pairs));
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(s4[i], want[i], 1e-12);
  // ... but not from inconsistent pairs (6 equations, 4 unknowns)
  std::get<2>(pairs[0]) += 0.1;
  EXPECT_THROW(st::phase_sigmas(table(4, pairs)), InputError);
  // Neumann's triangle does not close (1 > 0.3 + 0.3): sigma_2 = -0.2 is refused, with the fluid named
  try {
    st::phase_sigmas(table(3, {{0, 1, 1.0}, {0, 2, 0.3}, {1, 2, 0.3}}));
    ADD_FAILURE() << "no error for a negative phase tension";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'f2'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("spread"), std::string::npos) << e.what();
  }
  // equality (a film on the verge of spreading) is allowed: sigma_2 = 0
  EXPECT_NEAR(st::phase_sigmas(table(3, {{0, 1, 1.0}, {0, 2, 0.5}, {1, 2, 0.5}}))[2], 0.0, 1e-15);
}

TEST(MultiphaseCsf, SceneWithoutNeumannTriangleIsRefused) {
  EXPECT_THROW(meniscus::testing::build<2>(read_json_file(source_path("scenes/three_phase_lens.json")),
                                 {"scheme=multiphase_csf", "surface_tension.1.sigma=0.4", "surface_tension.2.sigma=0.4"}),
               InputError);
}

// ---- two phases: the phase-wise force is the two-phase CSF -----------------------------------------

// The scheme without pressure, viscosity and body force: only surface tension accelerates.
json surface_tension_only(json s) {
  for (auto& st : s["stages"]) {
    json kept = json::array();
    for (auto& e : st["equations"]) {
      const std::string t = e["type"];
      if (t != "pressure_gradient" && t != "morris_viscosity" && t != "body_force") kept.push_back(e);
    }
    st["equations"] = kept;
  }
  return s;
}

// The lattice is jittered (0.2 dx): on the perfect periodic lattice every particle has the same density and the
// Shepard sum is 1 exactly, which would hide the difference between the smoothed indicators.
std::vector<Vec<2>> surface_acc(json scheme, std::vector<std::string> sets = {}) {
  sets.push_back("regions.0.jitter=0.2");
  sets.push_back("regions.1.jitter=0.2");
  const std::string file = source_path("tests/data/st_static_droplet.json");
  json s = read_json_file(file);
  s["scheme"] = surface_tension_only(std::move(scheme));
  s["constants"]["p_b"] = 0.0;
  auto sim = build_simulation<2>(load_scene_json(s, file, sets));
  sim->evaluate();
  const Vec<2>* a = sim->store.vector("acc");
  return std::vector<Vec<2>>(a, a + sim->store.size());
}

// sum_a m_a a_a . (-r_hat) / (2 pi r) about the drop centre (0.5, 0.5): the Laplace jump the force holds, sigma/R = 4.
double laplace_integral(const std::vector<Vec<2>>& acc) {
  const std::string file = source_path("tests/data/st_static_droplet.json");
  auto sim = build_simulation<2>(load_scene_json(read_json_file(file), file, {"regions.0.jitter=0.2", "regions.1.jitter=0.2"}));
  const Vec<2>* x = sim->store.vector("x");
  const double* m = sim->store.scalar("m");
  double dp = 0;
  for (Index i = 0; i < sim->store.size(); ++i) {
    const Vec<2> d = sim->domain.separation(x[i], Vec<2>(0.5, 0.5));
    const double r = d.norm();
    if (r > 1e-12) dp += m[i] * acc[i].dot(-d / r) / (2 * 3.14159265358979323846 * r);
  }
  return dp;
}

struct Diff {
  double max_ref = 0, max_diff = 0, rms_rel = 0;
};
Diff compare(const std::vector<Vec<2>>& ref, const std::vector<Vec<2>>& got) {
  Diff d;
  double s2 = 0, r2 = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    d.max_ref = std::max(d.max_ref, ref[i].norm());
    d.max_diff = std::max(d.max_diff, (ref[i] - got[i]).norm());
    s2 += (ref[i] - got[i]).squaredNorm();
    r2 += ref[i].squaredNorm();
  }
  d.rms_rel = std::sqrt(s2 / r2);
  return d;
}

TEST(MultiphaseCsf, TwoPhasesGiveTheCsfAcceleration) {
  // st_static_droplet.json: a drop of R = 0.25, sigma = 1 (sigma_i = 0.5 each). The sharp indicator against csf with
  // the difference-form normal on the sharp colour: n_outer = -n_drop, kappa_outer = -kappa_drop exactly, so
  // 0.5 kappa n + 0.5 (-kappa)(-n) = sigma kappa n to round-off. multiphase_csf keeps Morris' filter (no curvature in the
  // band's tails), so csf is compared without its extension.
  json csf = read_json_file(source_path("schemes/csf.json"));
  for (auto& st : csf["stages"])
    for (auto& e : st["equations"]) {
      if (e["type"] == "interface_normal") e["form"] = "difference";
      if (e["type"] == "interface_curvature") e["extend"] = false;
    }
  json mp = read_json_file(source_path("schemes/multiphase_csf.json"));
  const auto ref = surface_acc(csf);
  const auto sharp = surface_acc(mp, {"scheme.stages.2.equations.0.indicator=sharp"});
  ASSERT_EQ(ref.size(), sharp.size());
  const Diff d = compare(ref, sharp);
  std::printf("[ two phases, sharp indicator ] max |a_csf| = %.4g, max |a_csf - a_multiphase| = %.3g\n", d.max_ref, d.max_diff);
  EXPECT_GT(d.max_ref, 1.0);
  EXPECT_LE(d.max_diff, 1e-12 * d.max_ref);
  // The smoothed indicators: csf smooths the colour 0/1 (c_s = sum w c W) and takes n = grad c_s, so its outer phase
  // has the indicator 1 - c_s; multiphase_csf smooths each phase's indicator itself (smoothed: c_s,outer = S - c_s with
  // S = sum w W; shepard: both divided by S). S = 1 exactly only on the perfect lattice, so on the jittered one they
  // agree particle by particle to within 10% rms, and in the Laplace jump the force holds to 3%.
  const auto csf_acc = surface_acc(read_json_file(source_path("schemes/csf.json")));
  for (const char* ind : {"shepard", "smoothed"}) {
    const auto got = surface_acc(mp, {std::string("scheme.stages.2.equations.0.indicator=") + ind});
    const auto shipped = compare(csf_acc, got);
    std::printf("[ two phases, csf vs %-8s ] max |a_csf| = %.4g, max diff = %.3g, rms relative diff = %.3g; force integral %.4f vs csf %.4f (sigma/R = 4)\n",
                ind, shipped.max_ref, shipped.max_diff, shipped.rms_rel, laplace_integral(got), laplace_integral(csf_acc));
    // measured (0.2 dx jitter): rms 8.1% (shepard) / 7.2% (smoothed), integrals 4.064 / 4.048 against csf's 4.127 (with
    // the curvature extended to the band's tails; 4.118 without)
    EXPECT_LE(shipped.rms_rel, 0.1) << ind;
    EXPECT_NEAR(laplace_integral(got) / laplace_integral(csf_acc), 1.0, 0.03) << ind;
    EXPECT_NEAR(laplace_integral(got) / 4.0, 1.0, 0.05) << ind;
  }
}

// ---- the triple_junction metric on synthetic lenses ---------------------------------------------------

struct Lens {
  double a;        // half-width of the lens (half the chord on the flat interface)
  double alpha_u;  // angle (rad) between the upper cap and the chord at the junction, inside the lens
  double alpha_l;  // the same for the lower cap
};

// The lens scene's particles, repainted: `lower` below y = 0.5 (and above y = 0, the periodic twin), `upper` above,
// and the lens as two circular caps on the chord |x - 0.5| < a, y = 0.5. Cap of angle alpha: radius a / sin(alpha),
// centre on the axis at distance R cos(alpha) on the far side of the chord. Exact angles: inside the lens
// alpha_u + alpha_l, in upper pi - alpha_u, in lower pi - alpha_l.
std::map<std::string, double> metric_on(const Lens& L, double dx) {
  auto sim = meniscus::testing::build<2>(read_json_file(source_path("scenes/three_phase_lens.json")),
                               {"dx=" + std::to_string(dx), "output.vtk=false"});
  const double Ru = L.a / std::sin(L.alpha_u), Rl = L.a / std::sin(L.alpha_l);
  const Vec<2> cu(0.5, 0.5 - Ru * std::cos(L.alpha_u)), cl(0.5, 0.5 + Rl * std::cos(L.alpha_l));
  const Vec<2>* x = sim->store.vector("x");
  int* phase = sim->store.integer("phase");
  for (Index i = 0; i < sim->store.size(); ++i) {
    const double y = x[i][1];
    phase[i] = y < 0.5 ? 1 : 0;
    if (y >= 0.5 && (x[i] - cu).norm() < Ru) phase[i] = 2;
    if (y < 0.5 && (x[i] - cl).norm() < Rl) phase[i] = 2;
  }
  sim->neighbours.invalidate();
  sim->refresh_neighbours();
  auto& m = *sim->metrics.at(0).metric;
  m.sample(sim->metric_context());
  std::map<std::string, double> out;
  const auto names = m.names();
  const auto vals = m.values();
  for (std::size_t k = 0; k < names.size(); ++k) out[names[k]] = vals[k];
  return out;
}

TEST(TripleJunctionMetric, SyntheticLensesGiveTheirCapAngles) {
  const double deg = 1.0 / kDeg;
  // Neumann's lens of the scene, equal tensions (120 everywhere) and an asymmetric one; dx = 0.01 and 0.005.
  const std::vector<Lens> lenses = {{0.2, 51.3 * deg, 51.3 * deg}, {0.2, 60 * deg, 60 * deg}, {0.18, 40 * deg, 70 * deg}};
  for (const double dx : {0.01, 0.005})
    for (const auto& L : lenses) {
      auto m = metric_on(L, dx);
      const double lens = (L.alpha_u + L.alpha_l) * kDeg, up = 180 - L.alpha_u * kDeg, lo = 180 - L.alpha_l * kDeg;
      std::printf("[ triple_junction dx = %.3f ] exact %.1f / %.1f / %.1f, measured %.2f / %.2f / %.2f (lens / upper / lower)\n",
                  dx, lens, up, lo, m["angle_lens"], m["angle_upper"], m["angle_lower"]);
      // the staircase of a lattice costs the circle fits up to 1.6 deg at a/dx = 18-20 and 0.8 deg at a/dx = 40
      const double tol = dx > 0.0075 ? 2.0 : 1.0;
      EXPECT_NEAR(m["angle_lens"], lens, tol) << dx;
      EXPECT_NEAR(m["angle_upper"], up, tol) << dx;
      EXPECT_NEAR(m["angle_lower"], lo, tol) << dx;
      EXPECT_NEAR(m["angle_lens"] + m["angle_upper"] + m["angle_lower"], 360.0, 1e-9);
    }
  // the Neumann angles the metric compares against, from the scene's tensions
  auto m = metric_on(lenses[0], 0.01);
  EXPECT_NEAR(m["angle_lens_exact"], std::acos((1.0 - 2 * 0.64) / (2 * 0.64)) * kDeg, 1e-9);  // 102.6
  EXPECT_NEAR(m["angle_upper_exact"], std::acos(-1.0 / (2 * 0.8)) * kDeg, 1e-9);               // 128.7
  EXPECT_NEAR(m["angle_lower_exact"], m["angle_upper_exact"], 1e-9);
}

// ---- the lens scene, reduced ----------------------------------------------------------------------

// Column `name` of series.csv over the rows with t >= t0 (NaN rows included as NaN).
std::vector<double> series_column(const std::string& file, const std::string& name, double t0) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  for (std::stringstream ss(line); std::getline(ss, line, ',');) head.push_back(line);
  const auto col = std::find(head.begin(), head.end(), name) - head.begin();
  const auto tcol = std::find(head.begin(), head.end(), "t") - head.begin();
  std::vector<double> out;
  while (std::getline(in, line)) {
    std::vector<double> row;
    for (std::stringstream ss(line); std::getline(ss, line, ',');) row.push_back(std::strtod(line.c_str(), nullptr));
    if (static_cast<std::size_t>(col) < row.size() && row[tcol] >= t0) out.push_back(row[col]);
  }
  return out;
}

// scenes/three_phase_lens.json (multiphase_csf) at dx = 0.02 (2500 particles, lens radius 7.5 dx) to t = 1.5: the mean
// lens angle over the 20 outputs of t in [0.5, 1.5] (the angle has settled by t = 0.5 and rings by +-8 deg around its
// mean at this resolution). Measured 109.1 deg against Neumann's 102.6; the same run with equal tensions (Neumann 120)
// gives 126.0, i.e. the resolution adds about +6.5 deg to both. The bound of 10 deg holds the first and would fail a
// force that ignored the pairwise tensions (126 - 102.6 = 23 deg), as it fails the hu_adams_2006 scheme (134 deg at t = 2).
TEST(ThreePhaseLens, ReducedLensAngleNearNeumann) {
  const std::string tag = "three_phase_lens_reduced";
  const json s = meniscus::testing::run_scene_file("three_phase_lens", tag, {"dx=0.02", "time.tf=1.5"});
  ASSERT_EQ(s["status"], "completed");
  EXPECT_EQ(s["scheme"], "multiphase_csf");
  const double exact = meniscus::testing::summary_metric(s, "angle_lens_exact");
  EXPECT_NEAR(exact, 102.6356, 1e-3);
  const auto lens = series_column(meniscus::testing::temp_dir() + "/" + tag + "/series.csv", "angle_lens", 0.5 - 1e-9);
  double sum = 0;
  int finite = 0;
  for (double a : lens)
    if (std::isfinite(a)) {
      sum += a;
      ++finite;
    }
  ASSERT_GE(finite, 15) << "the metric failed on most outputs";
  const double mean = sum / finite;
  std::printf("[ three_phase_lens dx = 0.02 ] mean lens angle over t in [0.5, 1.5] = %.2f deg (%d outputs), Neumann %.2f\n", mean,
              finite, exact);
  EXPECT_NEAR(mean, exact, 10.0);
}

}  // namespace
