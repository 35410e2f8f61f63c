// The core's contracts: field allocation, dataflow checks, errors, conservation, periodic wrap.
#include "test_helpers.hpp"

#include <meniscus/error.hpp>
#include <meniscus/output.hpp>
#include <meniscus/registry.hpp>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

using namespace meniscus;
using meniscus::testing::build;
using meniscus::testing::basic_scene;

namespace {

bool has_field(const std::vector<std::string>& names, const std::string& f) {
  return std::find(names.begin(), names.end(), f) != names.end();
}

TEST(Core, SchemeWithoutSurfaceTensionAllocatesNoInterfaceFields) {
  auto sim = build<2>(basic_scene());
  const auto& names = sim->store.names();
  for (const char* f : {"x", "v", "m", "rho", "p", "acc", "phase"}) EXPECT_TRUE(has_field(names, f)) << f;
  for (const char* f : {"c", "c_smooth", "n", "n_hat", "N", "kappa", "delta_s", "V", "drho", "dx_dt", "u"})
    EXPECT_FALSE(has_field(names, f)) << f << " allocated by a scheme that never uses it";
}

// An equation with "enabled": false stays in the resolved scheme but costs nothing: its fields are
// not allocated and it runs in no pass.
TEST(Core, DisabledEquationAllocatesNothingAndDoesNotRun) {
  auto sim = build<2>(basic_scene(), {"scheme=wcsph_tvf"});
  EXPECT_TRUE(has_field(sim->store.names(), "dx_dt"));
  auto off = build<2>(basic_scene(), {"scheme=wcsph_tvf", "scheme.stages.forces.equations.transport_velocity.enabled=false",
                                      "scheme.stages.tvf_stress.equations.0.enabled=false"});
  EXPECT_FALSE(has_field(off->store.names(), "dx_dt"));
  for (const auto& e : off->equations) EXPECT_NE(e.id.find("transport_velocity"), 0u) << e.label;
  EXPECT_EQ(off->resolved["scheme"]["stages"][2]["equations"][3]["enabled"], false);
  EXPECT_EQ(off->resolved["scheme"]["stages"][2]["equations"][3]["type"], "transport_velocity");
  EXPECT_THROW(build<2>(basic_scene(), {"scheme=wcsph_tvf", "scheme.stages.forces.equations.transport_velocity.enabled=0"}),
               InputError);
}

TEST(Core, ReadingAFieldNobodyWritesNamesStageEquationAndField) {
  json s = basic_scene();
  s["scheme"] = json::parse(R"({"stages": [
      {"name": "eos", "equations": [{"type": "eos_isothermal", "c0": 10}]},
      {"name": "forces", "equations": [{"type": "xsph"}, {"type": "pressure_gradient"}]}]})");
  // pressure_gradient reads p, written by an earlier stage: fine. Now read p before it is written.
  s["scheme"]["stages"][0]["equations"].insert(s["scheme"]["stages"][0]["equations"].begin(),
                                               json{{"type", "pressure_gradient"}});
  try {
    build<2>(s);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("'p'"), std::string::npos) << w;
    EXPECT_NE(w.find("stage 'eos'"), std::string::npos) << w;
    EXPECT_NE(w.find("pressure_gradient"), std::string::npos) << w;
    EXPECT_EQ(e.pointer, "/scheme/stages/0/equations/0") << w;
  }
}

TEST(Core, UnknownPluginSuggestsNearestNames) {
  try {
    build<2>(basic_scene(), {"kernel=quintic_splin"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer, "/kernel");
    ASSERT_FALSE(e.suggestions.empty());
    EXPECT_EQ(e.suggestions[0], "quintic_spline");
  }
}

// --set addresses array elements by name as well as by index: a stage by its "name", an equation by
// its "type", so that inserting a stage leaves documented overrides working.
TEST(Core, SetAddressesStagesAndEquationsByName) {
  json doc = json::parse(R"({"stages": [{"name": "density", "equations": [{"type": "summation_density"}]},
                                        {"name": "forces", "equations": [{"type": "csf_force"}, {"type": "pressure_gradient"}]}]})");
  apply_set(doc, "stages.forces.equations.pressure_gradient.form=symmetric", "f.json");
  EXPECT_EQ(doc["stages"][1]["equations"][1]["form"], "symmetric");
  apply_set(doc, "stages.1.equations.0.h_factor=1.5", "f.json");  // the positional form still works
  EXPECT_EQ(doc["stages"][1]["equations"][0]["h_factor"], 1.5);
  // Two elements of one type: ambiguous, an error naming the count.
  doc["stages"][1]["equations"][0]["type"] = "pressure_gradient";
  try {
    apply_set(doc, "stages.forces.equations.pressure_gradient.form=x", "f.json");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("2 elements have it"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("/stages/1/equations/pressure_gradient"), std::string::npos) << e.what();
  }
}

// The viscous step 0.125 h^2/nu is the quintic spline's; a stiffer kernel at the same h gets it scaled by
// the ratio of the second-derivative weights integral(-(dW/dr)/r dV) = 2 pi W(0) in 2D: Wendland C4
// (W(0) = 9/(4 pi h^2)) 0.4296, the cubic spline (10/(7 pi h^2)) 0.6766. With nu = 10 the viscous limit
// is the smallest of the step's limits.
TEST(Viscosity, TimeStepLimitScalesWithTheKernelsStiffness) {
  auto dt_with = [](const char* kernel) {
    auto sim = build<2>(basic_scene(), {std::string("kernel=") + kernel, "fluids.0.nu=10", "fluids.1.nu=10"});
    sim->evaluate();
    return sim->stable_dt();
  };
  const double h = 1.3 * 0.05, quintic = dt_with("quintic_spline");
  EXPECT_NEAR(quintic, 0.125 * h * h / 10, 1e-15);
  EXPECT_NEAR(dt_with("wendland_c4") / quintic, (924.0 / 478.0) / 4.5, 1e-6);
  EXPECT_NEAR(dt_with("cubic_spline") / quintic, (924.0 / 478.0) / (20.0 / 7.0), 1e-6);
}

TEST(Core, UnknownKeyAndOutOfRangeParameterAreErrors) {
  EXPECT_THROW(build<2>(basic_scene(), {"time.tff=1"}), InputError);
  try {
    build<2>(basic_scene(), {"dx=-0.1"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer, "/dx");
  }
  try {
    build<2>(basic_scene(), {"scheme.stages.1.equations.0.c0=-1"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer, "/stages/1/equations/0/c0") << e.what();
    EXPECT_NE(e.file.find("wcsph.json"), std::string::npos) << "errors inside a scheme name the scheme file";
  }
}

TEST(Core, MassesAndDensitiesFollowTheFluids) {
  auto sim = build<2>(basic_scene());
  const Index n = sim->store.size();
  EXPECT_EQ(n, 400);
  const int* ph = sim->store.integer("phase");
  const double* m = sim->store.scalar("m");
  for (Index i = 0; i < n; ++i) EXPECT_DOUBLE_EQ(m[i], (ph[i] == 0 ? 1.0 : 2.0) * 0.05 * 0.05);
}

// Exact invariants on disordered particles: mass is constant, and the antisymmetric pressure and
// viscous forces conserve linear momentum to round-off through many steps.
template <int D>
void check_conservation(const std::string& form, const std::string& integrator) {
  json s = basic_scene();
  if (D == 3) {
    s["dim"] = 3;
    s["domain"] = json::parse(R"({"min": [0, 0, 0], "max": [1, 1, 1], "periodic": [true, true, true]})");
    s["dx"] = 0.1;
    s["regions"][1] = json::parse(R"({"shape": "sphere", "center": [0.5, 0.5, 0.5], "radius": 0.3, "fluid": "b"})");
    s["h_over_dx"] = 1.0;
  }
  s["scheme"] = json::parse(R"({"integrator": "", "stages": [
      {"name": "density", "equations": [{"type": "summation_density"}]},
      {"name": "eos", "equations": [{"type": "eos_isothermal", "c0": 10}]},
      {"name": "forces", "equations": [{"type": "pressure_gradient"}, {"type": "morris_viscosity"},
                                       {"type": "monaghan_viscosity", "alpha": 0.5, "c0": 10}]}]})");
  s["scheme"]["integrator"] = integrator;
  s["scheme"]["stages"][2]["equations"][0]["form"] = form;
  auto sim = build<D>(s);
  std::mt19937 rng(42);
  std::normal_distribution<double> g(0, 1);
  const Index n = sim->store.size();
  auto* x = sim->store.vector("x");
  auto* v = sim->store.vector("v");
  for (Index i = 0; i < n; ++i)
    for (int k = 0; k < D; ++k) {
      x[i][k] += 0.2 * sim->dx * g(rng);
      v[i][k] = 0.5 * g(rng);
    }
  auto momentum = [&]() {  // pointers fetched anew: reordering moves the columns
    const Vec<D>* v = sim->store.vector("v");
    const double* m = sim->store.scalar("m");
    Vec<D> p = Vec<D>::Zero();
    double scale = 0, mass = 0;
    for (Index i = 0; i < n; ++i) { p += m[i] * v[i]; scale += m[i] * v[i].norm(); mass += m[i]; }
    return std::make_tuple(p, scale, mass);
  };
  auto [p0, scale0, mass0] = momentum();
  sim->evaluate();
  sim->init_integrator();
  for (int step = 0; step < (D == 2 ? 100 : 30); ++step) {
    if (step % 10 == 0) sim->reorder();
    sim->dt = 0.2 * sim->stable_dt();
    sim->advance(sim->dt);
  }
  auto [p1, scale1, mass1] = momentum();
  EXPECT_LT((p1 - p0).norm() / scale0, 1e-12) << form << " " << integrator;
  EXPECT_NEAR(mass1, mass0, 1e-13 * mass0);  // masses are untouched; only the summation order changes
  EXPECT_GT(scale1, 0.1 * scale0) << "the particles still move";
}

TEST(CoreConservation, MomentumPredictorCorrectorSumOverProduct2D) { check_conservation<2>("sum_over_product", "predictor_corrector"); }
TEST(CoreConservation, MomentumKickDriftKickSymmetricSquared2D) { check_conservation<2>("symmetric_squared", "kick_drift_kick"); }
TEST(CoreConservation, MomentumPredictorCorrector3D) { check_conservation<3>("sum_over_product", "predictor_corrector"); }

TEST(Core, ReorderKeepsParticlesTogetherWithTheirFields) {
  auto sim = build<2>(basic_scene());
  const Index n = sim->store.size();
  std::vector<std::pair<int, double>> before;
  for (Index i = 0; i < n; ++i) before.emplace_back(sim->store.integer("id")[i], sim->store.vector("x")[i][0]);
  sim->reorder();
  for (Index i = 0; i < n; ++i) {
    const int id = sim->store.integer("id")[i];
    EXPECT_EQ(sim->store.vector("x")[i][0], before[id].second);
  }
}

// The runner's reordering is skipped while the particles are still in Morton order, and then the
// order (and the Verlet list) stay as they are; a shuffled order, or reorder_tolerance = 0, reorders.
TEST(Core, ReorderIfDisorderedSkipsOnlyWhileTheParticlesAreInOrder) {
  auto sim = build<2>(basic_scene());
  const Index n = sim->store.size();
  auto ids = [&]() { return std::vector<int>(sim->store.integer("id"), sim->store.integer("id") + n); };
  std::vector<Index> shuffle(n);
  std::iota(shuffle.begin(), shuffle.end(), 0);
  std::shuffle(shuffle.begin(), shuffle.end(), std::mt19937(3));
  sim->store.permute(shuffle);
  EXPECT_GT(sim->neighbours.ordering().extra_cell_runs(sim->store.vector("x"), n), n / 10);
  EXPECT_TRUE(sim->reorder_if_disordered());
  EXPECT_EQ(sim->neighbours.ordering().extra_cell_runs(sim->store.vector("x"), n), 0);
  sim->evaluate();
  const auto order = ids();
  const long rebuilds = sim->neighbours.counts().rebuilds;
  EXPECT_FALSE(sim->reorder_if_disordered());
  EXPECT_EQ(ids(), order);
  sim->evaluate();
  EXPECT_EQ(sim->neighbours.counts().rebuilds, rebuilds) << "a skipped reordering keeps the Verlet list";
  EXPECT_EQ(sim->neighbours.counts().reorders, 1);
  EXPECT_EQ(sim->neighbours.counts().reorders_skipped, 1);
  sim->neighbours.settings().reorder_tolerance = 0;
  EXPECT_TRUE(sim->reorder_if_disordered());
  EXPECT_EQ(ids(), order) << "a reordering of particles already in order keeps it";
}

// The skin tune minimises (select + build / lifetime) but at most halves the skin per build: a flow
// that starts from rest accelerates, and a skin cut straight to the minimum was rebuilt again within
// a few steps (22 Verlet builds in 400 steps of the 1e5 static droplet, 13 with the cap).
TEST(Core, SkinTuneAtMostHalvesTheSkinPerBuild) {
  auto sim = build<2>(basic_scene());
  sim->evaluate();
  ASSERT_TRUE(sim->neighbours.settings().adapt_skin);
  const double start = sim->neighbours.skin();
  ASSERT_GT(start, 0.08);
  // Particles at rest: the cheapest skin is the thinnest, reached by halving.
  meniscus::NeighbourCache<2>::Measured m;
  m.build_s = 1e-3;
  m.select_s = 1e-4;
  m.evals_since_build = 10;
  m.moved_max = 0;
  double prev = start;
  for (int k = 0; k < 6; ++k) {
    sim->neighbours.tune_skin(m);
    EXPECT_GE(sim->neighbours.skin(), 0.5 * prev - 0.005 - 1e-12) << "tune " << k;
    EXPECT_LE(sim->neighbours.skin(), prev + 1e-12) << "tune " << k;
    EXPECT_DOUBLE_EQ(sim->neighbours.search().radius(), sim->neighbours.support_radius() * (1 + sim->neighbours.skin()));
    prev = sim->neighbours.skin();
  }
  // Down to where the next step is not 5% cheaper: 0.15 -> 0.08 -> 0.04 (0.02 would save 3.8%).
  EXPECT_LT(sim->neighbours.skin(), 0.5 * start);
  EXPECT_LE(sim->neighbours.skin(), 2 * sim->neighbours.settings().skin_min + 1e-12);
}

// The lifetime the tune allows a list is bounded by the reorders that force a rebuild, and a due
// reorder skipped because the particles were still in order forces none: once the running interval
// outlasts the last one (here the run's opening 3 evaluations), it is the bound.
TEST(Core, SkinTuneCountsSkippedReordersInTheListLifetime) {
  auto tuned = [](long since_reorder) {
    auto sim = build<2>(basic_scene());
    sim->evaluate();
    sim->neighbours.set_skin(sim->neighbours.settings().skin_min);
    // A build costs 100 selects; at this speed a list of the thinnest skin lasts 10 evaluations.
    meniscus::NeighbourCache<2>::Measured m;
    m.build_s = 1e-2;
    m.select_s = 1e-4;
    m.evals_since_build = 10;
    m.moved_max = 0.5 * sim->neighbours.skin() * sim->neighbours.support_radius();
    m.evals_per_reorder = 3;
    m.evals_since_reorder = since_reorder;
    sim->neighbours.tune_skin(m);
    return std::make_pair(sim->neighbours.skin(), sim->neighbours.settings().skin_min);
  };
  // Lists capped at 3 evaluations: a thicker skin cannot make a build last longer.
  const auto [capped, lo] = tuned(3);
  EXPECT_DOUBLE_EQ(capped, lo);
  // 500 evaluations since the last reorder: the build is worth spreading over a longer life.
  // cost(s) ~ (1 + s)^2 (1 + 100 / life(s)) with life(s) = 10 s / 0.02, least near s = 0.2.
  const auto [uncapped, lo2] = tuned(500);
  EXPECT_GT(uncapped, 5 * lo2);
}

TEST(Core, HFactorAddsAKernelClassServedByTheSameList) {
  json s = basic_scene();
  s["scheme"] = json::parse(R"({"stages": [
      {"name": "density", "equations": [{"type": "summation_density"}]},
      {"name": "wide", "equations": [{"type": "summation_density", "h_factor": 1.5}]}]})");
  // Both write rho; the second (wider kernel) must see more neighbours but the same list.
  auto sim = build<2>(s);
  sim->evaluate();
  ASSERT_EQ(sim->neighbours.pairs().classes.size(), 2u);
  EXPECT_DOUBLE_EQ(sim->neighbours.pairs().classes[1].h, 1.5 * sim->h);
  EXPECT_DOUBLE_EQ(sim->neighbours.support_radius(), 3.0 * 1.5 * sim->h);
  EXPECT_DOUBLE_EQ(sim->neighbours.search().radius(), sim->neighbours.support_radius() * (1 + sim->neighbours.skin()));
  // Each row holds the narrow class's pairs first (self, then by index), then the rest (by index):
  // the narrow class walks its own band only, and its w is positive throughout that band.
  const auto& nl = sim->neighbours.pairs();
  const double s0 = nl.classes[0].support;
  std::size_t narrow = 0, all = 0;
  for (Index i = 0; i < nl.particles(); ++i) {
    const Index b = nl.begin(i), m = nl.end(i, 0), e = nl.end(i);
    ASSERT_EQ(nl.end(i, 1), e);
    ASSERT_EQ(nl.j[b], i);
    ASSERT_LE(m, e);
    for (Index k = b; k < m; ++k) {
      ASSERT_LT(nl.r[k], s0);
      ASSERT_GT(nl.classes[0].w[k], 0.0);
      if (k > b + 1) {
        ASSERT_LT(nl.j[k - 1], nl.j[k]);
      }
    }
    for (Index k = m; k < e; ++k) {
      ASSERT_GE(nl.r[k], s0);
      if (k > m) {
        ASSERT_LT(nl.j[k - 1], nl.j[k]);
      }
    }
    narrow += m - b;
    all += e - b;
  }
  EXPECT_EQ(all, nl.active_pairs());
  EXPECT_LT(narrow, all);
}

// A wider class in the scheme leaves the narrow kernel's sums bit-identical (its band keeps the order
// it had) and gives the wide kernel every pair of its support (against a scheme of that h alone).
TEST(Core, KernelClassBandsKeepEachClassSumsExact) {
  auto jittered = [](json s, double h_over_dx) {
    s["h_over_dx"] = h_over_dx;
    auto sim = build<2>(s);
    std::mt19937 gen(7);
    std::uniform_real_distribution<double> u(-0.2, 0.2);
    Vec<2>* x = sim->store.vector("x");
    for (Index i = 0; i < sim->store.size(); ++i) x[i] += sim->dx * Vec<2>(u(gen), u(gen));
    sim->evaluate();
    const double* rho = sim->store.scalar("rho");
    return std::vector<double>(rho, rho + sim->store.size());
  };
  json one = basic_scene();
  one["scheme"] = json::parse(R"({"stages": [{"name": "density", "equations": [{"type": "summation_density"}]}]})");
  json narrow_last = basic_scene();
  narrow_last["scheme"] = json::parse(R"({"stages": [
      {"name": "wide", "equations": [{"type": "summation_density", "h_factor": 1.5}]},
      {"name": "density", "equations": [{"type": "summation_density"}]}]})");
  json wide_last = basic_scene();
  wide_last["scheme"] = json::parse(R"({"stages": [
      {"name": "density", "equations": [{"type": "summation_density"}]},
      {"name": "wide", "equations": [{"type": "summation_density", "h_factor": 1.5}]}]})");
  const auto ref = jittered(one, 1.3), narrow = jittered(narrow_last, 1.3);
  ASSERT_EQ(ref.size(), narrow.size());
  for (std::size_t i = 0; i < ref.size(); ++i) ASSERT_EQ(ref[i], narrow[i]) << i;
  // The wide class's band order differs from a list of its own: equal to round-off (1e-13 relative).
  const auto ref_wide = jittered(one, 1.3 * 1.5), wide = jittered(wide_last, 1.3);
  ASSERT_EQ(ref_wide.size(), wide.size());
  for (std::size_t i = 0; i < ref_wide.size(); ++i) ASSERT_NEAR(wide[i], ref_wide[i], 1e-13 * ref_wide[i]) << i;
}

// "h" gives an equation's smoothing length in length units: it is the class's h at every dx (the
// scene's h shrinks with dx, an h_factor with it). Given as the number 1.5 x the scene's h, it is the
// same class as h_factor 1.5, to the bit.
TEST(Core, EquationHInLengthUnitsStaysFixedWhenDxIsRefined) {
  auto scheme = [](const std::string& wide) {
    return json::parse(R"({"stages": [
        {"name": "density", "equations": [{"type": "summation_density"}]},
        {"name": "wide", "equations": [{"type": "summation_density", )" + wide + "}]}]}");
  };
  json by_factor = basic_scene();
  by_factor["scheme"] = scheme(R"("h_factor": 1.5)");
  auto ref = build<2>(by_factor);
  const double h_wide = ref->neighbours.pairs().classes[1].h;
  ASSERT_EQ(h_wide, 1.5 * ref->h);
  json by_length = basic_scene();
  by_length["scheme"] = scheme(fmt::format(R"("h": {:.17g})", h_wide));
  auto sim = build<2>(by_length);
  ASSERT_EQ(sim->neighbours.pairs().classes.size(), 2u);
  EXPECT_EQ(sim->neighbours.pairs().classes[1].h, h_wide);
  EXPECT_EQ(sim->equations[1].h, h_wide);
  EXPECT_EQ(sim->neighbours.support_radius(), ref->neighbours.support_radius());
  EXPECT_EQ(sim->resolved["scheme"]["stages"][1]["equations"][0]["h"].get<double>(), h_wide);
  EXPECT_FALSE(sim->resolved["scheme"]["stages"][1]["equations"][0].contains("h_factor"));
  ref->evaluate();
  sim->evaluate();
  for (Index i = 0; i < sim->store.size(); ++i) ASSERT_EQ(sim->store.scalar("rho")[i], ref->store.scalar("rho")[i]) << i;
  // Halving dx halves the scene's h; the class keeps h_wide, and its summation density of the uniform
  // lattice (phase a, rho0 = 1, far from the drop b) is rho0 within 1e-3: the quintic spline's
  // partition of unity on a lattice of spacing <= h/2 (the finer one, h/dx = 3.9, within 1e-6).
  for (const char* dx : {"dx=0.05", "dx=0.025"}) {
    auto f = build<2>(by_length, {dx});
    ASSERT_EQ(f->neighbours.pairs().classes[1].h, h_wide) << dx;
    EXPECT_EQ(f->neighbours.support_radius(), 3.0 * h_wide) << dx;
    f->evaluate();
    const Vec<2>* x = f->store.vector("x");
    const double* rho = f->store.scalar("rho");
    const double tol = f->dx < 0.03 ? 1e-6 : 1e-3;
    Index far = 0;
    for (Index i = 0; i < f->store.size(); ++i)
      if ((x[i] - Vec<2>(0.5, 0.5)).norm() > 0.25 + 3.0 * h_wide + f->dx) {
        ASSERT_NEAR(rho[i], 1.0, tol) << dx << " particle " << i;
        ++far;
      }
    EXPECT_GT(far, 0) << dx;
  }
}

TEST(Core, SupportRadiusAboveHalfPeriodicBoxIsAnInputError) {
  try {
    build<2>(basic_scene(), {"dx=0.25", "h_over_dx=1.0"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer, "/h_over_dx") << e.what();
  }
}

TEST(Core, ZeroParticlesIsAnInputError) {
  json s = basic_scene();
  s["regions"] = json::parse(R"([{"shape": "circle", "center": [0.5, 0.5], "radius": 0.001, "fluid": "a"}])");
  EXPECT_THROW(build<2>(s), InputError);
}

}  // namespace

// Jittered lattice: every point moves by at most jitter dx / 2 per axis, not all by the same, and the
// displacements are a fixed sequence (two builds agree exactly).
TEST(Core, RegionJitterDisplacesWithinBoundsReproducibly) {
  json s = basic_scene();
  s["regions"] = json::parse(R"([{"shape": "all", "fluid": "a", "jitter": 0.2}])");
  auto a = build<2>(s);
  auto b = build<2>(s);
  auto plain = build<2>(basic_scene());
  ASSERT_EQ(a->store.size(), plain->store.size());
  const Vec<2>* xa = a->store.vector("x");
  const Vec<2>* xb = b->store.vector("x");
  const Vec<2>* x0 = plain->store.vector("x");
  double max_off = 0, min_off = 1;
  for (Index i = 0; i < a->store.size(); ++i) {
    EXPECT_EQ(xa[i], xb[i]);
    const Vec<2> d = a->domain.separation(xa[i], x0[i]);
    max_off = std::max(max_off, d.cwiseAbs().maxCoeff());
    min_off = std::min(min_off, d.cwiseAbs().maxCoeff());
  }
  EXPECT_LE(max_off, 0.1 * 0.05 + 1e-15);
  EXPECT_GT(max_off, 0.05 * 0.05);  // 400 draws: the largest is close to the bound
  EXPECT_LT(min_off, max_off);
}

// The output meter's arithmetic on step times with known answers: each overlapped step counts its
// excess over the median of the quiet steps before it.
TEST(Core, OverlapMeterCountsExcessOverTheRecentQuietMedian) {
  OverlapMeter m;
  for (int k = 0; k < 10; ++k) m.add(1.0, false);
  m.add(10.0, false);  // a spike (a rebuild, the machine): the median ignores it
  for (int k = 0; k < 3; ++k) m.add(1.5, true);
  EXPECT_EQ(m.steps(), 3);
  EXPECT_DOUBLE_EQ(m.excess_s(), 1.5);
  // The baseline follows the machine: after a window of slower quiet steps the same overlapped
  // step costs less.
  for (int k = 0; k < OverlapMeter::kQuiet; ++k) m.add(1.25, false);
  m.add(1.5, true);
  EXPECT_DOUBLE_EQ(m.excess_s(), 1.75);
  // A step faster than its baseline gives back (noise cancels rather than accumulates).
  m.add(1.0, true);
  EXPECT_DOUBLE_EQ(m.excess_s(), 1.5);
  EXPECT_EQ(m.steps(), 5);
}

TEST(Core, OverlapMeterSettlesStepsBeforeTheFirstQuietOnes) {
  OverlapMeter m;
  m.add(3.0, true);  // the writes of t = 0, before any quiet step
  m.add(2.0, true);
  EXPECT_EQ(m.excess_s(), 0.0);  // no baseline yet
  m.add(1.0, false);
  m.add(1.0, false);
  EXPECT_DOUBLE_EQ(m.excess_s(), 3.0);  // against the quiet steps seen so far
  for (int k = 0; k < 3; ++k) m.add(1.0, false);
  for (int k = 0; k < 20; ++k) m.add(0.5, false);  // later quiet steps no longer move the early ones
  EXPECT_DOUBLE_EQ(m.excess_s(), 3.0);
  EXPECT_EQ(m.steps(), 2);
}
