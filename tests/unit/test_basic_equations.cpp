// Basic weakly-compressible equation plugins on hand-built periodic 2D particle sets (no scene
// loader): consistency on a lattice, exact conservation on disordered two-phase sets, the nu = 0
// and uniform-velocity limits, EOS values and time-step limits.
#include <meniscus/equation.hpp>
#include <meniscus/error.hpp>
#include <meniscus/neighbours.hpp>
#include <meniscus/params.hpp>
#include <meniscus/registry.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace {

using meniscus::Equation;
using meniscus::FieldRef;
using meniscus::Index;
using meniscus::json;
using Vec2 = meniscus::Vec<2>;
constexpr double kPi = 3.14159265358979323846;

// A periodic n x n lattice of spacing dx, optionally jittered, with one or two phases (lower half
// phase 0, upper half phase 1), its neighbour list for one smoothing-length class, and a context.
struct Bed {
  int nside = 0;
  double dx = 0, h = 0;
  meniscus::Domain<2> domain;
  meniscus::ParticleStore<2> store;
  meniscus::NeighbourList<2> nl;
  meniscus::PhaseTable phases;
  std::map<std::string, double> globals;
  std::unique_ptr<meniscus::Kernel> kernel;
  std::vector<double> gravity = {0.0, -9.81};

  Index n() const { return store.size(); }
  double support() const { return kernel->support_factor() * h; }

  meniscus::StageContext<2> ctx() {
    meniscus::StageContext<2> c(&store, &nl, 0, &phases, &domain, &globals);
    c.h = h;
    c.dx = dx;
    c.dt = 0;
    return c;
  }

  void rebuild_neighbours() {
    meniscus::NeighbourSearch<2> ns(domain, support());
    ns.build(store.vector("x"), n(), nl);
    nl.classes = {{h, support(), {}, {}, {}}};
    meniscus::fill_kernel_class(nl, 0, *kernel);
  }

  void zero(const std::string& f) {
    if (store.kind(f) == meniscus::FieldKind::Vector) std::fill_n(store.vector(f), n(), Vec2::Zero());
    else std::fill_n(store.scalar(f), n(), 0.0);
  }
};

struct BedSpec {
  int nside = 20;
  double hdx = 1.3;
  double jitter = 0;        // position noise, fraction of dx
  bool two_phase = false;
  double rho_noise = 0;     // relative noise on the initial density
  double v_noise = 0;       // random velocity amplitude
  std::vector<double> rho0 = {1.0, 3.0}, nu = {0.05, 0.01};
  std::string kernel = "quintic_spline";
  unsigned seed = 12345;
};

std::unique_ptr<Bed> make_bed(const BedSpec& s) {
  auto b = std::make_unique<Bed>();
  b->nside = s.nside;
  b->dx = 0.01;
  b->h = s.hdx * b->dx;
  b->domain.lo = Vec2::Zero();
  b->domain.hi = Vec2::Constant(s.nside * b->dx);
  b->domain.periodic = {true, true};
  auto& ke = meniscus::Registry::instance().get(meniscus::PluginKind::Kernel, s.kernel, "", "");
  b->kernel = ke.kernel(2, meniscus::validate_params(ke.info.params, json::object(), "", ""));
  b->phases.names = {"light", "heavy"};
  b->phases.rho0 = s.rho0;
  b->phases.nu = s.nu;
  b->phases.colour = {0.0, 1.0};
  b->phases.sigma = {0.0, 0.0, 0.0, 0.0};

  auto& st = b->store;
  st.resize(s.nside * s.nside);
  for (const auto& f : meniscus::scene_fields()) st.add(f);
  st.add(meniscus::I("id"));
  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vec2* x = st.vector("x");
  Vec2* v = st.vector("v");
  double* m = st.scalar("m");
  double* rho = st.scalar("rho");
  int* phase = st.integer("phase");
  int* id = st.integer("id");
  const double L = s.nside * b->dx;
  for (int iy = 0, k = 0; iy < s.nside; ++iy)
    for (int ix = 0; ix < s.nside; ++ix, ++k) {
      Vec2 p((ix + 0.5) * b->dx, (iy + 0.5) * b->dx);
      p += s.jitter * b->dx * Vec2(u(rng), u(rng));
      b->domain.wrap(p);
      x[k] = p;
      phase[k] = (s.two_phase && (iy + 0.5) * b->dx > 0.5 * L) ? 1 : 0;
      const double r0 = s.rho0[phase[k]];
      m[k] = r0 * b->dx * b->dx;
      rho[k] = r0 * (1.0 + s.rho_noise * u(rng));
      v[k] = s.v_noise * Vec2(u(rng), u(rng));
      id[k] = k;
    }
  b->rebuild_neighbours();
  return b;
}

// Creates an equation through the registry, runs its setup and allocates what it declares.
std::unique_ptr<Equation<2>> make_eq(Bed& b, const std::string& id, const json& given = json::object()) {
  auto& e = meniscus::Registry::instance().get(meniscus::PluginKind::Equation, id, "", "");
  auto eq = meniscus::factories<2>(e).equation(meniscus::validate_params(e.info.params, given, "", ""));
  meniscus::SetupContext s;
  s.dim = 2;
  s.dx = b.dx;
  s.h = b.h;
  s.h_base = b.h;
  s.phases = &b.phases;
  s.gravity = b.gravity;
  eq->setup(s);
  const auto use = eq->fields();
  for (const auto* list : {&use.reads, &use.writes, &use.accumulates})
    for (const FieldRef& f : *list) b.store.add(f);
  return eq;
}

// Runs an equation the way the core does: accumulated fields are zeroed first.
void evaluate(Bed& b, Equation<2>& eq) {
  for (const FieldRef& f : eq.fields().accumulates) b.zero(f.name);
  eq.run(b.ctx());
}

// Pressure from the Tait EOS on the current (noisy) densities, so p varies between particles.
void set_pressure(Bed& b, double c0 = 10.0) {
  auto eos = make_eq(b, "eos_tait", {{"c0", c0}});
  evaluate(b, *eos);
}

// |sum_a m_a acc_a| relative to sum_a |m_a acc_a|, per component (max).
double momentum_imbalance(Bed& b, double* scale_out = nullptr) {
  const double* m = b.store.scalar("m");
  const Vec2* acc = b.store.vector("acc");
  Vec2 total = Vec2::Zero();
  double scale = 0;
  for (Index i = 0; i < b.n(); ++i) {
    total += m[i] * acc[i];
    scale += m[i] * acc[i].norm();
  }
  if (scale_out) *scale_out = scale;
  return total.cwiseAbs().maxCoeff() / scale;
}

TEST(BasicEqRegistry, AllPluginsRegisteredAndDocumented) {
  for (const char* id : {"summation_density", "continuity", "eos_isothermal", "eos_tait", "pressure_gradient",
                         "monaghan_viscosity", "morris_viscosity", "xsph", "thermal_energy", "body_force"}) {
    const auto* e = meniscus::Registry::instance().find(meniscus::PluginKind::Equation, id);
    ASSERT_NE(e, nullptr) << id;
    EXPECT_FALSE(e->info.doc.empty()) << id;
    EXPECT_FALSE(e->info.reference.empty()) << id;
    EXPECT_TRUE(e->f2.equation && e->f3.equation) << id;
    for (const auto& p : e->info.params) EXPECT_FALSE(p.doc.empty()) << id << "." << p.name;
  }
}

TEST(BasicEq, SummationDensityOnLatticeIsRho0) {
  for (double hdx : {1.0, 1.3, 1.5}) {
    BedSpec s;
    s.hdx = hdx;
    s.rho0 = {1000.0, 1000.0};
    auto b = make_bed(s);
    auto eq = make_eq(*b, "summation_density");
    evaluate(*b, *eq);
    const double* rho = b->store.scalar("rho");
    for (Index i = 0; i < b->n(); ++i) ASSERT_NEAR(rho[i] / 1000.0, 1.0, 1e-3) << "hdx " << hdx << " particle " << i;
  }
}

TEST(BasicEq, MomentumConservedOnDisorderedTwoPhaseSet) {
  BedSpec s;
  s.jitter = 0.25;
  s.two_phase = true;
  s.rho_noise = 0.02;
  s.v_noise = 1.0;
  auto b = make_bed(s);
  set_pressure(*b);
  const std::vector<std::pair<std::string, json>> cases = {
      {"pressure_gradient", {{"form", "sum_over_product"}}},
      {"pressure_gradient", {{"form", "symmetric_squared"}}},
      {"monaghan_viscosity", {{"c0", 10.0}, {"alpha", 0.5}}},
      {"morris_viscosity", json::object()},
  };
  for (const auto& [id, given] : cases) {
    auto eq = make_eq(*b, id, given);
    evaluate(*b, *eq);
    double scale = 0;
    const double imbalance = momentum_imbalance(*b, &scale);
    EXPECT_GT(scale, 0) << id << " " << given.dump();
    EXPECT_TRUE(std::isfinite(imbalance)) << id;
    EXPECT_LT(imbalance, 1e-12) << id << " " << given.dump();
  }
}

TEST(BasicEq, PressureFormsAgreeAtUniformDensity) {
  // With one density both forms are the same sum, so they must agree to round-off.
  BedSpec s;
  s.jitter = 0.25;
  s.v_noise = 1.0;
  auto b = make_bed(s);
  auto a = make_eq(*b, "pressure_gradient", {{"form", "sum_over_product"}});
  auto c = make_eq(*b, "pressure_gradient", {{"form", "symmetric_squared"}});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 100.0);
  double* pp = b->store.scalar("p");
  for (Index i = 0; i < b->n(); ++i) pp[i] = u(rng);
  evaluate(*b, *a);
  const std::vector<Vec2> acc1(b->store.vector("acc"), b->store.vector("acc") + b->n());
  evaluate(*b, *c);
  const Vec2* acc2 = b->store.vector("acc");
  double scale = 0;
  for (Index i = 0; i < b->n(); ++i) scale = std::max(scale, acc1[i].norm());
  for (Index i = 0; i < b->n(); ++i) ASSERT_LT((acc1[i] - acc2[i]).norm(), 1e-12 * scale) << i;
}

TEST(BasicEq, PressureGradientApproximatesGradP) {
  // p = A sin(k x) on a lattice at uniform density: acc_x -> -(A k / rho) cos(k x).
  BedSpec s;
  s.nside = 40;
  s.rho0 = {1.0, 1.0};
  auto b = make_bed(s);
  auto alloc = make_eq(*b, "pressure_gradient");  // allocates p and acc before p is set
  const double L = s.nside * b->dx, k = 2 * kPi / L, A = 3.0;
  const Vec2* x = b->store.vector("x");
  double* p = b->store.scalar("p");
  for (Index i = 0; i < b->n(); ++i) p[i] = A * std::sin(k * x[i].x());
  for (const char* form : {"sum_over_product", "symmetric_squared"}) {
    auto eq = make_eq(*b, "pressure_gradient", {{"form", form}});
    evaluate(*b, *eq);
    const Vec2* acc = b->store.vector("acc");
    const double amp = A * k;
    double err = 0;
    for (Index i = 0; i < b->n(); ++i) {
      const Vec2 expect(-amp * std::cos(k * x[i].x()), 0.0);
      err = std::max(err, (acc[i] - expect).norm());
    }
    EXPECT_LT(err / amp, 2e-2) << form;
  }
}

TEST(BasicEq, MorrisViscosityApproximatesLaplacian) {
  // Shear wave v = (U sin(k y), 0): acc -> nu laplacian v = -nu k^2 U sin(k y).
  BedSpec s;
  s.nside = 40;
  s.rho0 = {1.0, 1.0};
  s.nu = {0.05, 0.05};
  auto b = make_bed(s);
  auto eq = make_eq(*b, "morris_viscosity");
  const double L = s.nside * b->dx, k = 2 * kPi / L, U = 2.0;
  const Vec2* x = b->store.vector("x");
  Vec2* v = b->store.vector("v");
  for (Index i = 0; i < b->n(); ++i) v[i] = Vec2(U * std::sin(k * x[i].y()), 0.0);
  evaluate(*b, *eq);
  const Vec2* acc = b->store.vector("acc");
  const double amp = 0.05 * k * k * U;
  double err = 0;
  for (Index i = 0; i < b->n(); ++i) {
    const Vec2 expect(-amp * std::sin(k * x[i].y()), 0.0);
    err = std::max(err, (acc[i] - expect).norm());
  }
  EXPECT_LT(err / amp, 3e-2);
  EXPECT_DOUBLE_EQ(eq->dt_limit(b->ctx()), 0.125 * b->h * b->h / 0.05);
}

TEST(BasicEq, ZeroViscosityGivesExactlyZero) {
  BedSpec s;
  s.jitter = 0.25;
  s.two_phase = true;
  s.rho_noise = 0.02;
  s.v_noise = 1.0;
  s.nu = {0.0, 0.0};
  auto b = make_bed(s);
  auto morris = make_eq(*b, "morris_viscosity");
  evaluate(*b, *morris);
  const Vec2* acc = b->store.vector("acc");
  for (Index i = 0; i < b->n(); ++i) ASSERT_TRUE(acc[i].x() == 0.0 && acc[i].y() == 0.0) << i;
  EXPECT_EQ(morris->dt_limit(b->ctx()), meniscus::kInf);

  auto monaghan = make_eq(*b, "monaghan_viscosity", {{"c0", 10.0}, {"alpha", 0.0}});
  evaluate(*b, *monaghan);
  for (Index i = 0; i < b->n(); ++i) ASSERT_TRUE(acc[i].x() == 0.0 && acc[i].y() == 0.0) << i;

  // One inviscid phase next to a viscous one: finite everywhere.
  b->phases.nu = {0.0, 0.1};
  evaluate(*b, *morris);
  bool any = false;
  for (Index i = 0; i < b->n(); ++i) {
    ASSERT_TRUE(std::isfinite(acc[i].x()) && std::isfinite(acc[i].y())) << i;
    any = any || acc[i].norm() > 0;
  }
  EXPECT_TRUE(any);
  EXPECT_DOUBLE_EQ(morris->dt_limit(b->ctx()), 0.125 * b->h * b->h / 0.1);
}

TEST(BasicEq, MonaghanViscosityOnlyDissipates) {
  BedSpec s;
  s.jitter = 0.25;
  s.two_phase = true;
  s.rho_noise = 0.02;
  s.v_noise = 1.0;
  auto b = make_bed(s);
  auto eq = make_eq(*b, "monaghan_viscosity", {{"c0", 10.0}});
  evaluate(*b, *eq);
  const double* m = b->store.scalar("m");
  const Vec2* v = b->store.vector("v");
  const Vec2* acc = b->store.vector("acc");
  double power = 0;
  for (Index i = 0; i < b->n(); ++i) power += m[i] * v[i].dot(acc[i]);
  EXPECT_LT(power, 0.0);

  // A uniform expansion has no approaching pair: no force at all.
  const Vec2* x = b->store.vector("x");
  Vec2* vv = b->store.vector("v");
  const Vec2 c = 0.5 * (b->domain.lo + b->domain.hi);
  for (Index i = 0; i < b->n(); ++i) vv[i] = x[i] - c;
  // Periodic images break the expansion near the box edge; test the interior only.
  evaluate(*b, *eq);
  const double L = b->domain.length().x();
  for (Index i = 0; i < b->n(); ++i) {
    if (((x[i] - c).cwiseAbs().array() < 0.5 * L - 1.1 * b->support()).all()) {
      ASSERT_EQ(acc[i].norm(), 0.0) << i;
    }
  }
}

TEST(BasicEq, ContinuityIsTimeDerivativeOfSummationDensity) {
  BedSpec s;
  s.jitter = 0.25;
  s.two_phase = true;
  s.v_noise = 1.0;
  auto b = make_bed(s);
  auto cont = make_eq(*b, "continuity");
  auto sum = make_eq(*b, "summation_density");
  evaluate(*b, *cont);
  const std::vector<double> drho(b->store.scalar("drho"), b->store.scalar("drho") + b->n());
  Vec2* x = b->store.vector("x");
  const Vec2* v = b->store.vector("v");
  const std::vector<Vec2> x0(x, x + b->n());
  const double tau = 1e-5 * b->dx;  // |v| <= sqrt(2): displacements ~1e-5 dx
  auto density_at = [&](double t) {
    for (Index i = 0; i < b->n(); ++i) {
      x[i] = x0[i] + t * v[i];
      b->domain.wrap(x[i]);
    }
    b->rebuild_neighbours();
    evaluate(*b, *sum);
    return std::vector<double>(b->store.scalar("rho"), b->store.scalar("rho") + b->n());
  };
  const auto rp = density_at(tau), rm = density_at(-tau);
  double scale = 0;
  for (double d : drho) scale = std::max(scale, std::abs(d));
  ASSERT_GT(scale, 0);
  for (Index i = 0; i < b->n(); ++i) ASSERT_NEAR((rp[i] - rm[i]) / (2 * tau), drho[i], 1e-6 * scale) << i;

  // A uniform translation changes no density: exactly zero rate.
  Vec2* vv = b->store.vector("v");
  for (Index i = 0; i < b->n(); ++i) vv[i] = Vec2(0.3, -0.7);
  evaluate(*b, *cont);
  const double* d = b->store.scalar("drho");
  for (Index i = 0; i < b->n(); ++i) ASSERT_EQ(d[i], 0.0) << i;
}

TEST(BasicEq, XsphWithUniformVelocityIsIdentity) {
  BedSpec s;
  s.jitter = 0.25;
  s.two_phase = true;
  s.rho_noise = 0.02;
  auto b = make_bed(s);
  auto eq = make_eq(*b, "xsph", {{"eps", 0.5}});
  Vec2* v = b->store.vector("v");
  for (Index i = 0; i < b->n(); ++i) v[i] = Vec2(0.3, -0.7);
  evaluate(*b, *eq);
  const Vec2* dx_dt = b->store.vector("dx_dt");
  for (Index i = 0; i < b->n(); ++i) ASSERT_TRUE(dx_dt[i] == v[i]) << i;

  // Random velocities: the correction pulls towards the neighbours' mean (smaller spread), and its
  // pair terms are antisymmetric, so sum_a m_a dx_dt_a = sum_a m_a v_a to round-off.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (Index i = 0; i < b->n(); ++i) v[i] = Vec2(u(rng), u(rng));
  evaluate(*b, *eq);
  const double* m = b->store.scalar("m");
  double spread_v = 0, spread_x = 0, scale = 0;
  Vec2 pv = Vec2::Zero(), px = Vec2::Zero();
  for (Index i = 0; i < b->n(); ++i) {
    spread_v += v[i].squaredNorm();
    spread_x += dx_dt[i].squaredNorm();
    pv += m[i] * v[i];
    px += m[i] * dx_dt[i];
    scale += m[i] * v[i].norm();
  }
  EXPECT_LT(spread_x, spread_v);
  EXPECT_LT((px - pv).cwiseAbs().maxCoeff(), 1e-12 * scale);
}

TEST(BasicEq, ThermalEnergyBalancesSymmetricPressureWork) {
  // sum_a m_a (v_a . acc_a + du_a) = 0: what pressure takes from kinetic energy goes to u.
  BedSpec s;
  s.jitter = 0.25;
  s.two_phase = true;
  s.rho_noise = 0.02;
  s.v_noise = 1.0;
  auto b = make_bed(s);
  set_pressure(*b);
  auto pg = make_eq(*b, "pressure_gradient", {{"form", "symmetric_squared"}});
  auto te = make_eq(*b, "thermal_energy");
  evaluate(*b, *pg);
  evaluate(*b, *te);
  const double* m = b->store.scalar("m");
  const Vec2* v = b->store.vector("v");
  const Vec2* acc = b->store.vector("acc");
  const double* du = b->store.scalar("du");
  double total = 0, scale = 0;
  for (Index i = 0; i < b->n(); ++i) {
    total += m[i] * (v[i].dot(acc[i]) + du[i]);
    scale += m[i] * std::abs(du[i]);
  }
  ASSERT_GT(scale, 0);
  EXPECT_LT(std::abs(total) / scale, 1e-12);
}

TEST(BasicEq, EquationsOfState) {
  BedSpec s;
  s.two_phase = true;
  s.rho_noise = 0.05;
  s.v_noise = 0.5;
  auto b = make_bed(s);
  const double c0 = 12.0;
  const double* rho = b->store.scalar("rho");
  const int* phase = b->store.integer("phase");
  const Vec2* v = b->store.vector("v");
  double vmax = 0;
  for (Index i = 0; i < b->n(); ++i) vmax = std::max(vmax, v[i].norm());

  auto iso = make_eq(*b, "eos_isothermal", {{"c0", c0}});
  EXPECT_FALSE(iso->needs_kernel_values());
  evaluate(*b, *iso);
  const double* p = b->store.scalar("p");
  for (Index i = 0; i < b->n(); ++i)
    ASSERT_NEAR(p[i], c0 * c0 * (rho[i] - b->phases.rho0[phase[i]]), 1e-12 * c0 * c0) << i;
  EXPECT_EQ(b->globals.at("c_sound"), c0);
  EXPECT_NEAR(iso->dt_limit(b->ctx()), 0.25 * b->h / (c0 + vmax), 1e-15);

  // Tait: p(rho0) = p_b, dp/drho(rho0) = c0^2, and exact against the formula.
  const double gamma = 7.0, pb = 5.0;
  auto tait = make_eq(*b, "eos_tait", {{"c0", c0}, {"p_b", pb}});
  b->globals.clear();
  evaluate(*b, *tait);
  for (Index i = 0; i < b->n(); ++i) {
    const double r0 = b->phases.rho0[phase[i]];
    const double expect = c0 * c0 * r0 / gamma * (std::pow(rho[i] / r0, gamma) - 1.0) + pb;
    ASSERT_NEAR(p[i], expect, 1e-12 * std::abs(expect) + 1e-12) << i;
  }
  EXPECT_EQ(b->globals.at("c_sound"), c0);
  EXPECT_NEAR(tait->dt_limit(b->ctx()), 0.25 * b->h / (c0 + vmax), 1e-15);

  double* rw = b->store.scalar("rho");
  const double r0 = b->phases.rho0[0], e = 1e-6;
  for (Index i = 0; i < 3; ++i) b->store.integer("phase")[i] = 0;
  rw[0] = r0;
  rw[1] = r0 * (1 + e);
  rw[2] = r0 * (1 - e);
  evaluate(*b, *tait);
  EXPECT_DOUBLE_EQ(p[0], pb);
  EXPECT_NEAR((p[1] - p[2]) / (2 * e * r0), c0 * c0, 1e-6 * c0 * c0);
}

TEST(BasicEq, BodyForce) {
  BedSpec s;
  s.v_noise = 1.0;
  auto b = make_bed(s);
  auto scene_g = make_eq(*b, "body_force");
  EXPECT_FALSE(scene_g->needs_kernel_values());
  evaluate(*b, *scene_g);
  const Vec2* acc = b->store.vector("acc");
  for (Index i = 0; i < b->n(); ++i) ASSERT_TRUE(acc[i] == Vec2(0.0, -9.81)) << i;
  EXPECT_DOUBLE_EQ(scene_g->dt_limit(b->ctx()), 0.25 * std::sqrt(b->h / 9.81));

  auto own = make_eq(*b, "body_force", {{"g", {3.0, 4.0}}});
  evaluate(*b, *own);
  for (Index i = 0; i < b->n(); ++i) ASSERT_TRUE(acc[i] == Vec2(3.0, 4.0)) << i;
  EXPECT_DOUBLE_EQ(own->dt_limit(b->ctx()), 0.25 * std::sqrt(b->h / 5.0));

  b->gravity.clear();
  auto none = make_eq(*b, "body_force");
  EXPECT_EQ(none->dt_limit(b->ctx()), meniscus::kInf);

  EXPECT_THROW(make_eq(*b, "body_force", {{"g", {1.0, 2.0, 3.0}}}), meniscus::InputError);
}

}  // namespace
