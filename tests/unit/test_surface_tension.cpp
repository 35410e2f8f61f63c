// Surface-tension plugins and schemes on scenes loaded from tests/data/st_*.json: interface
// geometry of a circle and a sphere (normals, curvature, surface delta), a flat interface, the
// per-equation smoothing length of the curvature, momentum conservation of the tensor form, the
// Laplace pressure of a static drop, and a smoke run of every scheme with every kernel.
//
// Sign convention under test: n = grad c points from colour 0 into colour 1, kappa = -div n_hat is
// positive for a drop of colour 1, and every scheme gives a higher pressure inside the drop.
#include "test_helpers.hpp"

#include <meniscus/error.hpp>
#include <meniscus/registry.hpp>
#include <meniscus/scene.hpp>
#include <meniscus/simulation.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace {

using meniscus::Index;
using meniscus::json;
constexpr double kPi = 3.14159265358979323846;

// The seed schemes (schemes/ tagged "seed").
const std::vector<std::string> kSchemes = meniscus::testing::tagged_schemes("seed");
const std::vector<std::string> kKernels = {"cubic_spline", "quintic_spline", "wendland_c2", "wendland_c4", "gaussian"};

std::string data_file(const std::string& name) { return std::string(MENISCUS_SOURCE_DIR) + "/tests/data/" + name; }
std::string scheme_file(const std::string& name) { return std::string(MENISCUS_SOURCE_DIR) + "/schemes/" + name + ".json"; }

template <int D>
std::unique_ptr<meniscus::Simulation<D>> load(const std::string& scene, const std::vector<std::string>& sets = {}) {
  return meniscus::build_simulation<D>(meniscus::load_scene(data_file(scene), sets));
}

// A scene with an inline, edited scheme.
template <int D>
std::unique_ptr<meniscus::Simulation<D>> load_with_scheme(const std::string& scene, const json& scheme,
                                                          const std::vector<std::string>& sets = {}) {
  json s = meniscus::read_json_file(data_file(scene));
  s["scheme"] = scheme;
  return meniscus::build_simulation<D>(meniscus::load_scene_json(s, data_file(scene), sets));
}

// The variants under test: every scheme as shipped, the tensor form with the shift, and adami_2010
// with the Hu & Adams stress instead of the CSF force. `scheme` is the edited scheme JSON.
struct Variant {
  std::string name;
  json scheme;
};

std::vector<Variant> variants() {
  std::vector<Variant> v;
  for (const auto& s : kSchemes) v.push_back({s, meniscus::read_json_file(scheme_file(s))});
  json shifted = meniscus::read_json_file(scheme_file("momentum_conserving"));
  for (auto& st : shifted["stages"])
    for (auto& e : st["equations"])
      if (e["type"] == "tensor_surface_force") e["shift_by_max_delta"] = true;
  v.push_back({"momentum_conserving+shift", shifted});
  json stress = meniscus::read_json_file(scheme_file("adami_2010"));
  for (auto& st : stress["stages"])
    for (auto& e : st["equations"])
      if (e["type"] == "csf_force") e = {{"type", "hu_adams_surface_stress"}};
  v.push_back({"adami_2010+hu_adams_stress", stress});
  return v;
}

// The scheme without its flow equations (pressure, viscosity, body force): only surface tension
// accelerates the particles.
json surface_tension_only(json s) {
  for (auto& st : s["stages"]) {
    json kept = json::array();
    for (auto& e : st["equations"]) {
      const std::string t = e["type"];
      if (t != "pressure_gradient" && t != "morris_viscosity" && t != "adami_pressure_gradient" && t != "adami_viscosity" &&
          t != "body_force")
        kept.push_back(e);
    }
    st["equations"] = kept;
  }
  return s;
}
json surface_tension_only(const char* scheme) { return surface_tension_only(meniscus::read_json_file(scheme_file(scheme))); }

// Distance from the drop centre (periodic) and the radial unit vector.
template <int D>
meniscus::Vec<D> from_centre(const meniscus::Simulation<D>& sim, const meniscus::Vec<D>& x, const meniscus::Vec<D>& c) {
  return sim.domain.separation(x, c);
}

struct InterfaceStats {
  double mean_kappa = 0, mean_angle_deg = 0, max_angle_deg = 0, delta_integral = 0;
  int count = 0;
};

// Mean curvature and the mean and worst angle between n_hat and the exact inward normal over
// reliable particles within one h of the sphere
// |x - centre| = R; the integral sum_a V_a delta_s,a over every particle.
template <int D>
InterfaceStats interface_stats(const meniscus::Simulation<D>& sim, double R, const meniscus::Vec<D>& centre) {
  const auto& st = sim.store;
  const auto* x = st.vector("x");
  const auto* nh = st.vector("n_hat");
  const double* N = st.scalar("N");
  const double* kappa = st.scalar("kappa");
  const double* delta = st.scalar("delta_s");
  const double* m = st.scalar("m");
  const double* rho = st.scalar("rho");
  InterfaceStats s;
  double sum = 0;
  for (Index i = 0; i < st.size(); ++i) {
    s.delta_integral += m[i] / rho[i] * delta[i];
    const auto d = from_centre(sim, x[i], centre);
    const double r = d.norm();
    if (N[i] != 1.0 || std::abs(r - R) > sim.h) continue;
    sum += kappa[i];
    ++s.count;
    const double cosang = std::clamp(nh[i].dot(-d / r), -1.0, 1.0);  // inward = from colour 0 into colour 1
    const double angle = std::acos(cosang) * 180.0 / kPi;
    s.mean_angle_deg += angle;
    s.max_angle_deg = std::max(s.max_angle_deg, angle);
  }
  s.mean_kappa = s.count ? sum / s.count : NAN;
  s.mean_angle_deg = s.count ? s.mean_angle_deg / s.count : NAN;
  return s;
}

// Runs `steps` steps the way the runner does (without output); false if a value became non-finite.
template <int D>
bool advance(meniscus::Simulation<D>& sim, int steps) {
  sim.evaluate();
  sim.init_integrator();
  for (int k = 0; k < steps; ++k) {
    if (sim.neighbours.settings().reorder_every > 0 && sim.step % sim.neighbours.settings().reorder_every == 0) sim.reorder();
    sim.dt = sim.next_dt();
    if (!(sim.dt > 0)) return false;
    sim.advance(sim.dt);
    sim.t += sim.dt;
    ++sim.step;
  }
  return true;
}

template <int D>
bool all_finite(const meniscus::Simulation<D>& sim) {
  const auto& st = sim.store;
  const auto* x = st.vector("x");
  const auto* v = st.vector("v");
  const auto* acc = st.vector("acc");
  const double* rho = st.scalar("rho");
  const double* p = st.scalar("p");
  for (Index i = 0; i < st.size(); ++i)
    if (!x[i].allFinite() || !v[i].allFinite() || !acc[i].allFinite() || !std::isfinite(rho[i]) || !std::isfinite(p[i]))
      return false;
  return true;
}

// ---- registry ------------------------------------------------------------------------------------

TEST(SurfaceTensionRegistry, PluginsRegisteredAndDocumented) {
  for (const char* id : {"colour", "smoothed_colour", "interface_normal", "unit_normal", "interface_curvature", "csf_force",
                         "max_delta_s", "tensor_surface_force", "singularity_pressure", "singularity_force",
                         "number_density_volume", "adami_colour_gradient", "adami_curvature", "adami_pressure_gradient",
                         "adami_viscosity", "hu_adams_surface_stress", "sy11_colour_gradient", "sy11_dirac_delta",
                         "sy11_curvature", "sy11_surface_force"}) {
    const auto* e = meniscus::Registry::instance().find(meniscus::PluginKind::Equation, id);
    ASSERT_NE(e, nullptr) << id;
    EXPECT_FALSE(e->info.doc.empty()) << id;
    EXPECT_FALSE(e->info.reference.empty()) << id;
    EXPECT_TRUE(e->f2.equation && e->f3.equation) << id;
    for (const auto& p : e->info.params) EXPECT_FALSE(p.doc.empty()) << id << "." << p.name;
  }
}

TEST(SurfaceTensionRegistry, NumberDensityReadDeclaredOnlyWhenChosen) {
  auto& e = meniscus::Registry::instance().get(meniscus::PluginKind::Equation, "interface_curvature", "", "");
  auto reads_V = [&](const char* weights) {
    auto eq = meniscus::factories<2>(e).equation(
        meniscus::validate_params(e.info.params, {{"volume_weights", weights}}, "", ""));
    for (auto& f : eq->fields().reads)
      if (f.name == "V") return true;
    return false;
  };
  EXPECT_FALSE(reads_V("mass_density"));
  EXPECT_TRUE(reads_V("number_density"));
  // A scheme that asks for number-density weights without computing V is refused at load.
  EXPECT_THROW(load<2>("st_small_droplet.json", {"scheme.stages.4.equations.0.volume_weights=number_density"}),
               meniscus::InputError);
}

// ---- geometry of a circle and a sphere -------------------------------------------------------------

TEST(SurfaceTensionGeometry, CircleCurvatureNormalsAndDeltaConverge) {
  const double R = 0.25;
  const meniscus::Vec<2> centre(0.5, 0.5);
  double err[2];
  int k = 0;
  for (double dx : {R / 20, R / 40}) {
    auto sim = load<2>("st_circle.json", {"dx=" + std::to_string(dx)});
    sim->evaluate();
    const auto s = interface_stats(*sim, R, centre);
    err[k] = std::abs(s.mean_kappa * R - 1.0);
    std::printf("[ circle R/dx = %2.0f ] %d reliable particles within h: mean kappa R = %.4f, normal angle mean %.2f max %.2f "
                "deg, sum V delta_s / (2 pi R) = %.4f\n",
                R / dx, s.count, s.mean_kappa * R, s.mean_angle_deg, s.max_angle_deg, s.delta_integral / (2 * kPi * R));
    ASSERT_GT(s.count, 20);
    EXPECT_LT(err[k], 0.05) << "R/dx = " << R / dx;
    // The lattice staircase of the sharp colour tilts single normals; on average they are within 5 degrees.
    EXPECT_LT(s.mean_angle_deg, 5.0) << "R/dx = " << R / dx;
    EXPECT_LT(s.max_angle_deg, 10.0) << "R/dx = " << R / dx;
    EXPECT_NEAR(s.delta_integral / (2 * kPi * R), 1.0, 0.03) << "R/dx = " << R / dx;
    ++k;
  }
  EXPECT_LT(err[1], err[0]) << "the curvature error should shrink with resolution";
}

// The sharp colour of a Cartesian lattice is a staircase: with the smoothed colour over h, single
// normals follow its facets (worst 5.9 / 7.4 degrees at R/dx = 20 / 40, not shrinking with dx at
// fixed h/dx). Smoothing the colour over 1.5 h (the reference's varied smoothing length) puts every
// reliable normal within one h of the interface within 5 degrees; measured 3.2 / 4.0 degrees.
TEST(SurfaceTensionGeometry, CircleNormalsWithTheColourSmoothedOverALargerH) {
  const double R = 0.25;
  const meniscus::Vec<2> centre(0.5, 0.5);
  for (double dx : {R / 20, R / 40}) {
    auto sim = load<2>("st_circle.json", {"dx=" + std::to_string(dx), "scheme.stages.1.equations.1.h_factor=1.5"});
    sim->evaluate();
    const auto s = interface_stats(*sim, R, centre);
    std::printf("[ circle R/dx = %2.0f, colour smoothed over 1.5 h ] %d particles: mean kappa R = %.4f, normal angle mean %.2f "
                "max %.2f deg, sum V delta_s / (2 pi R) = %.4f\n",
                R / dx, s.count, s.mean_kappa * R, s.mean_angle_deg, s.max_angle_deg, s.delta_integral / (2 * kPi * R));
    ASSERT_GT(s.count, 20);
    EXPECT_LT(s.max_angle_deg, 5.0) << "R/dx = " << R / dx;
    EXPECT_NEAR(s.mean_kappa * R, 1.0, 0.05) << "R/dx = " << R / dx;
    EXPECT_NEAR(s.delta_integral / (2 * kPi * R), 1.0, 0.03) << "R/dx = " << R / dx;
  }
}

// The static drop's curvature, R/dx = 12.5 and 25, on its lattice with every particle moved by up to
// 0.05 dx (a fixed seed): csf_smooth_curvature smooths kappa over 1.5 h, a width that halves with dx;
// csf_fixed_width_curvature over h = 0.045, which is 1.5 h at R/dx = 12.5 and stays. The scatter of
// kappa (RMS of kappa R - 1 over the reliable particles within h of the interface), which drives the
// spurious currents, falls with dx only at the fixed width: measured 0.343 -> 0.050 against 0.343 ->
// 0.309 at 1.5 h. Both are exactly the same scheme at R/dx = 12.5. (With 0.2 dx of disorder the fixed
// width at R/dx = 25 has a bias instead, mean kappa R - 1 = 0.51: it is not asserted here.)
TEST(SurfaceTensionGeometry, CurvatureNoiseFallsWithResolutionAtAFixedCurvatureWidth) {
  const double R = 0.25;
  const meniscus::Vec<2> centre(0.5, 0.5);
  auto rms = [&](const char* scheme, const char* dx) {
    auto sim = meniscus::build_simulation<2>(meniscus::load_scene(
        std::string(MENISCUS_SOURCE_DIR) + "/scenes/static_droplet.json", {std::string("scheme=") + scheme, dx}));
    std::mt19937 gen(11);
    std::uniform_real_distribution<double> u(-0.05, 0.05);
    auto* x = sim->store.vector("x");
    for (Index i = 0; i < sim->store.size(); ++i) x[i] += sim->dx * meniscus::Vec<2>(u(gen), u(gen));
    sim->evaluate();
    const double* N = sim->store.scalar("N");
    const double* kappa = sim->store.scalar("kappa");
    double s2 = 0;
    int n = 0;
    for (Index i = 0; i < sim->store.size(); ++i) {
      if (N[i] != 1.0 || std::abs(sim->domain.separation(x[i], centre).norm() - R) > sim->h) continue;
      s2 += (kappa[i] * R - 1) * (kappa[i] * R - 1);
      ++n;
    }
    EXPECT_GT(n, 200) << scheme << " " << dx;
    return std::sqrt(s2 / n);
  };
  const double tied_12 = rms("csf_smooth_curvature", "dx=0.02"), tied_25 = rms("csf_smooth_curvature", "dx=0.01");
  const double fixed_12 = rms("csf_fixed_width_curvature", "dx=0.02"), fixed_25 = rms("csf_fixed_width_curvature", "dx=0.01");
  std::printf("[ RMS of kappa R - 1 ] 1.5 h: %.3f (R/dx 12.5), %.3f (25); h = 0.045: %.3f, %.3f\n", tied_12, tied_25, fixed_12,
              fixed_25);
  EXPECT_EQ(tied_12, fixed_12);
  EXPECT_LT(fixed_25, 0.3 * fixed_12);
  EXPECT_GT(tied_25, 0.7 * tied_12);
}

TEST(SurfaceTensionGeometry, CircleWithNumberDensityVolumes) {
  // csf.json with V_b = 1/sum W instead of m_b/rho_b in the smoothed colour, the normal and the curvature.
  json scheme = meniscus::read_json_file(scheme_file("csf"));
  scheme["stages"][0]["equations"].push_back({{"type", "number_density_volume"}});
  for (auto& st : scheme["stages"])
    for (auto& e : st["equations"]) {
      const std::string t = e["type"];
      if (t == "smoothed_colour" || t == "interface_normal" || t == "interface_curvature") e["volume_weights"] = "number_density";
    }
  auto sim = load_with_scheme<2>("st_circle.json", scheme);
  sim->evaluate();
  const auto s = interface_stats(*sim, 0.25, meniscus::Vec<2>(0.5, 0.5));
  std::printf("[ circle R/dx = 20, number density ] mean kappa R = %.4f, normal angle mean %.2f deg, sum V delta_s / (2 pi R) = "
              "%.4f\n",
              s.mean_kappa * 0.25, s.mean_angle_deg, s.delta_integral / (2 * kPi * 0.25));
  EXPECT_NEAR(s.mean_kappa * 0.25, 1.0, 0.05);
  EXPECT_LT(s.mean_angle_deg, 5.0);
}

TEST(SurfaceTensionGeometry, CircleOfColourZeroHasNegativeCurvature) {
  // Swapping the colours flips n and kappa together; the force sigma kappa n keeps pointing into the drop.
  auto sim = load<2>("st_circle.json", {"fluids.0.colour=1", "fluids.1.colour=0"});
  sim->evaluate();
  const meniscus::Vec<2> centre(0.5, 0.5);
  const auto s = interface_stats(*sim, 0.25, centre);
  EXPECT_NEAR(s.mean_kappa * 0.25, -1.0, 0.05);
  EXPECT_GT(s.mean_angle_deg, 175.0);  // n_hat now points outward
}

TEST(SurfaceTensionGeometry, SphereCurvature) {
  const double R = 0.25;
  auto sim = load<3>("st_sphere.json");
  sim->evaluate();
  const auto s = interface_stats(*sim, R, meniscus::Vec<3>(0.35, 0.35, 0.35));
  std::printf("[ sphere R/dx = 10 ] %d reliable particles within h: mean kappa R/2 = %.4f, normal angle mean %.2f max %.2f deg, "
              "sum V delta_s / (4 pi R^2) = %.4f\n",
              s.count, s.mean_kappa * R / 2, s.mean_angle_deg, s.max_angle_deg, s.delta_integral / (4 * kPi * R * R));
  ASSERT_GT(s.count, 100);
  EXPECT_NEAR(s.mean_kappa * R / 2, 1.0, 0.10);
}

// ---- flat interface ------------------------------------------------------------------------------

TEST(SurfaceTensionFlat, ZeroCurvatureAndNoNetForce) {
  for (const auto& v : variants()) {
    const std::string& scheme = v.name;
    auto sim = load_with_scheme<2>("st_flat.json", surface_tension_only(v.scheme));
    sim->evaluate();
    const auto& st = sim->store;
    const double* m = st.scalar("m");
    const auto* acc = st.vector("acc");
    const double* N = st.scalar("N");
    meniscus::Vec<2> total = meniscus::Vec<2>::Zero();
    int reliable = 0;
    for (Index i = 0; i < st.size(); ++i) {
      total += m[i] * acc[i];
      reliable += N[i] == 1.0;
    }
    EXPECT_GT(reliable, 50) << scheme;
    if (st.has("kappa")) {
      const double* kappa = st.scalar("kappa");
      double kmax = 0;
      for (Index i = 0; i < st.size(); ++i)
        if (N[i] == 1.0) kmax = std::max(kmax, std::abs(kappa[i]));
      EXPECT_LT(kmax * sim->h, 1e-8) << scheme;
    }
    // Scale: sigma times the interface length (two interfaces of length 0.5).
    EXPECT_LT(total.norm(), 1e-10) << scheme;
  }
}

// ---- per-equation smoothing length -----------------------------------------------------------------

TEST(SurfaceTensionSmoothingLength, CurvatureHFactorChangesOnlyKappa) {
  // Stage 4 of csf.json is the curvature. A larger h_factor widens the neighbour list; upstream sums stay bitwise
  // identical only if the pair order does too, i.e. for the same cell grid of the neighbour search (extra pairs beyond
  // an equation's support add exact zeros). Pick the smallest change of h_factor that keeps the grid.
  auto a = load<2>("st_circle.json", {"scheme.stages.4.equations.0.h_factor=1.0"});
  std::unique_ptr<meniscus::Simulation<2>> b;
  for (const char* hf : {"1.1", "1.05", "1.03", "1.02", "1.01", "1.005"}) {
    b = load<2>("st_circle.json", {std::string("scheme.stages.4.equations.0.h_factor=") + hf});
    if (b->neighbours.search().cells() == a->neighbours.search().cells()) break;
    b.reset();
  }
  ASSERT_TRUE(b) << "no curvature h_factor near 1 keeps the cell grid of the neighbour search";
  a->evaluate();
  b->evaluate();
  const Index n = a->store.size();
  auto same_scalar = [&](const char* f) {
    return std::memcmp(a->store.scalar(f), b->store.scalar(f), sizeof(double) * n) == 0;
  };
  auto same_vector = [&](const char* f) {
    return std::memcmp(a->store.vector(f), b->store.vector(f), sizeof(meniscus::Vec<2>) * n) == 0;
  };
  EXPECT_TRUE(same_scalar("c"));
  EXPECT_TRUE(same_scalar("rho"));
  EXPECT_TRUE(same_vector("n"));
  EXPECT_TRUE(same_scalar("N"));
  EXPECT_TRUE(same_vector("n_hat"));
  EXPECT_TRUE(same_scalar("delta_s"));
  EXPECT_FALSE(same_scalar("kappa"));
  double dmax = 0;
  for (Index i = 0; i < n; ++i) dmax = std::max(dmax, std::abs(a->store.scalar("kappa")[i] - b->store.scalar("kappa")[i]));
  EXPECT_GT(dmax * 0.25, 1e-4);
}

// ---- momentum conservation of the tensor form ------------------------------------------------------

TEST(SurfaceTensionConservation, StressFormsConserveMomentumOnDisorderedDroplet) {
  for (const auto& v : variants()) {
    if (v.name != "momentum_conserving" && v.name != "momentum_conserving+shift" && v.name != "adami_2010+hu_adams_stress")
      continue;
    const char* name = v.name.c_str();
    auto sim = load_with_scheme<2>("st_small_droplet.json", v.scheme);
    auto& st = sim->store;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    auto* vel = st.vector("v");
    auto* x = st.vector("x");
    for (Index i = 0; i < st.size(); ++i) {
      vel[i] = 0.05 * meniscus::Vec<2>(u(rng), u(rng));
      x[i] += 0.05 * sim->dx * meniscus::Vec<2>(u(rng), u(rng));
    }
    auto momentum = [&](double* scale) {
      const double* m = st.scalar("m");
      const auto* vv = st.vector("v");
      meniscus::Vec<2> P = meniscus::Vec<2>::Zero();
      double s = 0;
      for (Index i = 0; i < st.size(); ++i) {
        P += m[i] * vv[i];
        s += m[i] * vv[i].norm();
      }
      *scale = s;
      return P;
    };
    double scale0;
    const meniscus::Vec<2> P0 = momentum(&scale0);
    ASSERT_TRUE(advance(*sim, 200)) << name;
    ASSERT_TRUE(all_finite(*sim)) << name;
    double scale1;
    const meniscus::Vec<2> P1 = momentum(&scale1);
    const double rel = (P1 - P0).norm() / std::max(scale0, scale1);
    std::printf("[ %-26s ] 200 steps of a disordered droplet, t = %.4g: |P - P0| / sum|m v| = %.3g\n", name, sim->t, rel);
    EXPECT_LT(rel, 1e-12) << name;
    // The surface force itself is active (a drop at rest would be trivial).
    const double* delta = sim->store.scalar("delta_s");
    EXPECT_GT(*std::max_element(delta, delta + sim->store.size()), 1.0) << name;
  }
}

// ---- Laplace pressure of a static drop -------------------------------------------------------------

// Mean pressure of the particles without a reliable normal, inside minus outside the drop.
double laplace_jump(const meniscus::Simulation<2>& sim) {
  const auto& st = sim.store;
  const double* p = st.scalar("p");
  const double* N = st.scalar("N");
  const int* phase = st.integer("phase");
  double pin = 0, pout = 0;
  int nin = 0, nout = 0;
  for (Index i = 0; i < st.size(); ++i) {
    if (N[i] == 1.0) continue;
    if (phase[i] == 1) {
      pin += p[i];
      ++nin;
    } else {
      pout += p[i];
      ++nout;
    }
  }
  return pin / nin - pout / nout;
}

TEST(SurfaceTensionLaplace, InitialSurfaceForceBalancesLaplaceJump) {
  // In equilibrium grad p = rho a_s, so p_in - p_out = integral of rho a_s . (-r_hat) dr, i.e. the sum over particles of
  // m a_s . (-r_hat) / (2 pi r). st_static_droplet.json: sigma/R = 4. Surface-tension equations only, at t = 0.
  for (const auto& v : variants()) {
    auto sim = load_with_scheme<2>("st_static_droplet.json", surface_tension_only(v.scheme));
    sim->evaluate();
    const auto& st = sim->store;
    const auto* x = st.vector("x");
    const auto* acc = st.vector("acc");
    const double* m = st.scalar("m");
    double dp = 0;
    for (Index i = 0; i < st.size(); ++i) {
      const auto d = sim->domain.separation(x[i], meniscus::Vec<2>(0.5, 0.5));
      const double r = d.norm();
      if (r > 1e-12) dp += m[i] * acc[i].dot(-d / r) / (2 * kPi * r);
    }
    std::printf("[ static droplet %-26s ] t = 0: integral of rho a_s . (-r_hat) dr = %.4f (sigma/R = 4)\n", v.name.c_str(), dp);
    EXPECT_NEAR(dp / 4.0, 1.0, 0.05) << v.name;
  }
}

// The jump that the initial surface force implies, sum m a_s . (-r_hat)/(2 pi r), over sigma/R_eq (R_eq from the drop's
// area sum m/rho), for a scheme as edited by `edit` and the scene at `dx`.
double implied_jump_over_laplace(const json& scheme, double dx) {
  auto sim = load_with_scheme<2>("st_static_droplet.json", surface_tension_only(scheme), {"dx=" + std::to_string(dx)});
  sim->evaluate();
  const auto& st = sim->store;
  const auto* x = st.vector("x");
  const auto* acc = st.vector("acc");
  const double* m = st.scalar("m");
  const double* rho = st.scalar("rho");
  const int* phase = st.integer("phase");
  double dp = 0, area = 0;
  for (Index i = 0; i < st.size(); ++i) {
    const auto d = sim->domain.separation(x[i], meniscus::Vec<2>(0.5, 0.5));
    const double r = d.norm();
    if (r > 1e-12) dp += m[i] * acc[i].dot(-d / r) / (2 * kPi * r);
    if (phase[i] == 1) area += m[i] / rho[i];
  }
  return dp * std::sqrt(area / kPi);
}

json with_param(json scheme, const std::string& type, const std::string& key, const json& value) {
  for (auto& st : scheme["stages"])
    for (auto& e : st["equations"])
      if (e["type"] == type) e[key] = value;
  return scheme;
}

TEST(SurfaceTensionLaplace, InitialForceJumpConvergesWithTheBandsTails) {
  // At R/dx = 50 (h = 1.5 dx, quintic) the force of a drop on the lattice must imply sigma/R_eq to 0.3%: the schemes as
  // shipped give the tails of the band (|n| <= 0.01/h, about 0.5% of grad c) a curvature or a stress. Morris' filter
  // alone (csf with extend false, the tensor over reliable normals only) leaves that share out and lands about 0.5% low.
  // adami_2010 (no filter, epsilon_h = 0) needs the matrix-corrected divergence for its curvature instead.
  const double dx = 0.005;
  for (const std::string& name : kSchemes) {
    const json scheme = meniscus::read_json_file(scheme_file(name));
    const double j = implied_jump_over_laplace(scheme, dx);
    std::printf("[ static droplet %-26s ] R/dx = 50, t = 0: implied jump / (sigma/R_eq) = %.5f\n", name.c_str(), j);
    EXPECT_NEAR(j, 1.0, 0.003) << name;
  }
  const json csf = with_param(meniscus::read_json_file(scheme_file("csf")), "interface_curvature", "extend", false);
  const double j_filtered = implied_jump_over_laplace(csf, dx);
  json mc = with_param(meniscus::read_json_file(scheme_file("momentum_conserving")), "tensor_surface_force", "reliable_only", true);
  const double j_mc_filtered = implied_jump_over_laplace(mc, dx);
  // adami_2010's curvature with Adami's scalar normalisation (an isotropic neighbourhood assumed) instead of the shipped
  // matrix correction: about 0.8% high at any resolution on this lattice.
  const json adami = with_param(meniscus::read_json_file(scheme_file("adami_2010")), "adami_curvature", "correction", "scalar");
  const double j_adami_scalar = implied_jump_over_laplace(adami, dx);
  std::printf("[ static droplet filtered tails / scalar   ] csf %.5f, momentum_conserving %.5f, adami_2010 %.5f\n", j_filtered,
              j_mc_filtered, j_adami_scalar);
  EXPECT_LT(j_filtered, 0.997);
  EXPECT_LT(j_mc_filtered, 0.997);
  EXPECT_GT(j_adami_scalar, 1.005);
}

TEST(SurfaceTensionLaplace, InitialForceJumpErrorFallsWithResolution) {
  // The force-implied jump on the lattice carries the smoothed band's (h/R)^2 bias: for every seed scheme
  // its error at R/dx = 25 must be below that at R/dx = 12.5 (the reference setup's resolution, where
  // csf is about 1.7% high and PySPH's CSF on the same lattice 1.3%).
  for (const std::string& name : kSchemes) {
    const json scheme = meniscus::read_json_file(scheme_file(name));
    const double coarse = implied_jump_over_laplace(scheme, 0.02), fine = implied_jump_over_laplace(scheme, 0.01);
    std::printf("[ static droplet %-26s ] t = 0: implied jump / (sigma/R_eq) = %.5f at R/dx = 12.5, %.5f at 25\n", name.c_str(),
                coarse, fine);
    EXPECT_LT(std::abs(fine - 1), std::abs(coarse - 1)) << name;
  }
}

TEST(SurfaceTensionLaplace, StaticDropletPressureJump) {
  // st_static_droplet.json (R = 0.25, sigma = 1, c0 = 20, tf = 0.3): the pressure jump oscillates with the drop's acoustic
  // modes, so it is averaged over 0.1 <= t <= 0.3 (every 10th step). The plain tensor form is left out to save time (its
  // force balance is checked above, its conservation below; its known weakness is the tensile instability of long runs).
  for (const auto& v : variants()) {
    if (v.name == "momentum_conserving") continue;
    auto sim = load_with_scheme<2>("st_static_droplet.json", v.scheme);
    sim->evaluate();
    sim->init_integrator();
    double sum = 0;
    int samples = 0;
    while (sim->t < sim->tf - 1e-12) {
      if (sim->step % 10 == 0) sim->reorder();
      sim->dt = sim->next_dt();
      sim->advance(sim->dt);
      sim->t += sim->dt;
      ++sim->step;
      if (sim->step % 10 == 0 && sim->t >= 0.1) {
        sim->evaluate();  // p, N at the current positions
        sum += laplace_jump(*sim);
        ++samples;
      }
    }
    ASSERT_TRUE(all_finite(*sim)) << v.name;
    const double dp = sum / samples;
    std::printf("[ static droplet %-26s ] %ld steps to t = %.2f: mean p_in - p_out over t in [0.1, 0.3] = %.3f (sigma/R = 4)\n",
                v.name.c_str(), sim->step, sim->t, dp);
    EXPECT_GT(dp, 0.0) << v.name;
    EXPECT_NEAR(dp / 4.0, 1.0, 0.15) << v.name;
  }
}

// ---- phases, viscosity and time step ----------------------------------------------------------------

// sum over particles of m a . (-r_hat) / (2 pi r) around `centre`, for particles with |x - centre| < rmax.
double force_integral(const meniscus::Simulation<2>& sim, const meniscus::Vec<2>& centre, double rmax) {
  const auto& st = sim.store;
  const auto* x = st.vector("x");
  const auto* acc = st.vector("acc");
  const double* m = st.scalar("m");
  double dp = 0;
  for (Index i = 0; i < st.size(); ++i) {
    const auto d = sim.domain.separation(x[i], centre);
    const double r = d.norm();
    if (r > 1e-12 && r < rmax) dp += m[i] * acc[i].dot(-d / r) / (2 * kPi * r);
  }
  return dp;
}

TEST(SurfaceTensionPhases, MoreThanTwoPhasesUseThePairCoefficient) {
  for (const char* scheme : {"csf", "momentum_conserving"}) {
    auto sim = load_with_scheme<2>("st_three_phase.json", surface_tension_only(scheme));
    sim->evaluate();
    const double dpa = force_integral(*sim, meniscus::Vec<2>(0.5, 0.5), 0.45);
    const double dpb = force_integral(*sim, meniscus::Vec<2>(1.5, 0.5), 0.45);
    std::printf("[ three phases %-20s ] force integrals: drop a %.3f (sigma/R = 4), drop b %.3f (sigma/R = 8)\n", scheme, dpa,
                dpb);
    EXPECT_NEAR(dpa / 4.0, 1.0, 0.05) << scheme;
    EXPECT_NEAR(dpb / 8.0, 1.0, 0.05) << scheme;
  }
}

TEST(SurfaceTensionAdami, HarmonicViscosityIsZeroForInviscidAndConserving) {
  // Only number_density_volume and adami_viscosity, on a jittered two-phase set with random velocities.
  const json scheme = {{"name", "visc"},
                       {"stages", {{{"name", "volume"}, {"equations", {{{"type", "number_density_volume"}}}}},
                                   {{"name", "forces"}, {"equations", {{{"type", "adami_viscosity"}}}}}}}};
  for (const char* nu : {"0", "0.05"}) {
    auto sim = load_with_scheme<2>("st_small_droplet.json", scheme, {std::string("fluids.0.nu=") + nu, "fluids.1.nu=0"});
    auto& st = sim->store;
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    auto* v = st.vector("v");
    auto* x = st.vector("x");
    for (Index i = 0; i < st.size(); ++i) {
      v[i] = meniscus::Vec<2>(u(rng), u(rng));
      x[i] += 0.1 * sim->dx * meniscus::Vec<2>(u(rng), u(rng));
    }
    sim->evaluate();
    const double* m = st.scalar("m");
    const auto* acc = st.vector("acc");
    meniscus::Vec<2> total = meniscus::Vec<2>::Zero();
    double scale = 0, amax = 0;
    for (Index i = 0; i < st.size(); ++i) {
      ASSERT_TRUE(acc[i].allFinite());
      total += m[i] * acc[i];
      scale += m[i] * acc[i].norm();
      amax = std::max(amax, acc[i].norm());
    }
    // One inviscid phase makes every pair involving it inviscid: nu = 0 everywhere gives exactly 0.
    if (std::string(nu) == "0") {
      EXPECT_EQ(amax, 0.0);
    } else {
      EXPECT_GT(amax, 0.0);
      EXPECT_LT(total.norm() / scale, 1e-13);
    }
  }
}

TEST(SurfaceTensionTimeStep, CapillaryLimitOfTheForceEquations) {
  // st_static_droplet.json: h = 0.03, rho = 1, sigma = 1 -> 0.25 sqrt(rho h^3 / (2 pi sigma)).
  const double expected = 0.25 * std::sqrt(0.03 * 0.03 * 0.03 / (2 * kPi));
  for (const auto& scheme : kSchemes) {
    auto sim = load<2>("st_static_droplet.json", {"scheme=" + scheme});
    sim->evaluate();
    int forces = 0;
    for (auto& e : sim->equations) {
      const double lim = e.eq->dt_limit(sim->context(e));
      if (e.id == "csf_force" || e.id == "tensor_surface_force" || e.id == "singularity_force" || e.id == "sy11_surface_force") {
        EXPECT_NEAR(lim, expected, 1e-12) << scheme << " " << e.id;
        ++forces;
      }
    }
    EXPECT_EQ(forces, 1) << scheme;
  }
  // The light phase sets the limit: rho0 = 0.001 outside.
  auto sim = load<2>("st_static_droplet.json", {"fluids.0.rho0=0.001"});
  int checked = 0;
  for (auto& e : sim->equations) {
    if (e.id == "csf_force") {
      EXPECT_NEAR(e.eq->dt_limit(sim->context(e)), expected * std::sqrt(0.001), 1e-12);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 1);
}

TEST(SurfaceTensionSchemes, DocumentedOverridePaths) {
  // momentum_conserving shifts its tensor by default; README documents
  // --set scheme.stages.forces.equations.tensor_surface_force.shift_by_max_delta=false for the plain one.
  auto shifted = [](const auto& sim) {
    int found = 0;
    bool reads = false;
    for (auto& e : sim->equations)
      if (e.id == "tensor_surface_force") {
        ++found;
        reads = e.use.global_reads == std::vector<std::string>{"max_delta_s"};
      }
    EXPECT_EQ(found, 1);
    return reads;
  };
  EXPECT_TRUE(shifted(load<2>("st_small_droplet.json", {"scheme=momentum_conserving"})));
  EXPECT_FALSE(shifted(load<2>("st_small_droplet.json", {"scheme=momentum_conserving",
                                                         "scheme.stages.forces.equations.tensor_surface_force.shift_by_max_delta=false"})));
  // schemes/csf.json documents --set scheme.stages.4.equations.0.h_factor=1.5 (the curvature).
  auto csf = load<2>("st_small_droplet.json", {"scheme.stages.4.equations.0.h_factor=1.5"});
  int checked = 0;
  for (auto& e : csf->equations) {
    if (e.id == "interface_curvature") {
      EXPECT_DOUBLE_EQ(e.h, 1.5 * csf->h);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 1);
}

TEST(SurfaceTensionSchemes, EverySchemeRunsIn3D) {
  for (const auto& scheme : kSchemes) {
    SCOPED_TRACE(scheme);
    std::unique_ptr<meniscus::Simulation<3>> sim;
    ASSERT_NO_THROW(sim = load<3>("st_sphere.json", {"scheme=" + scheme, "dx=0.07", "kernel=cubic_spline"}));
    ASSERT_TRUE(advance(*sim, 10));
    const auto& st = sim->store;
    const auto* v = st.vector("v");
    for (Index i = 0; i < st.size(); ++i) ASSERT_TRUE(v[i].allFinite());
  }
}

// ---- every scheme with every kernel ----------------------------------------------------------------

TEST(SurfaceTensionSchemes, EverySchemeWithEveryKernelRuns50Steps) {
  for (const auto& scheme : kSchemes)
    for (const auto& kernel : kKernels) {
      SCOPED_TRACE(scheme + " / " + kernel);
      std::unique_ptr<meniscus::Simulation<2>> sim;
      ASSERT_NO_THROW(sim = load<2>("st_small_droplet.json", {"scheme=" + scheme, "kernel=" + kernel}));
      ASSERT_TRUE(advance(*sim, 50));
      EXPECT_TRUE(all_finite(*sim));
      EXPECT_EQ(sim->step, 50);
    }
}

}  // namespace

