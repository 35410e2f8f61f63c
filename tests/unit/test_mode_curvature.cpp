// The restoring force of a drop's mode 2, isolated from the dynamics: a lattice drop is deformed by a
// mode-2 displacement of amplitude eps (r = R (1 + eps Y) with Y = cos 2 theta in 2D, P2(cos theta) in
// 3D), one evaluation computes each scheme's curvature, and its Y-component (least-squares fit
// kappa = kappa_0 + K2 Y over the particles with a curvature, weighted by |n| V) is compared with the
// exact perturbation dK2/d eps = (n^2 - 1)/R (2D) or (n - 1)(n + 2)/R (3D), n = 2 (Lamb 1932, secs. 275
// and 355: the curvature term of the mode's frequency). A period that comes out long in the
// oscillating-droplet scenes therefore does not come from a weak curvature perturbation of the schemes on
// a lattice: measured within 4% in 2D (R/dx = 10 and 20, every scheme with a curvature) and within 0.5%
// (csf) and 2.2% (adami_2010) in 3D at R/dx = 10.
#include "test_helpers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

using meniscus::Index;
using meniscus::Vec;
using meniscus::testing::build;
using meniscus::testing::source_path;
using meniscus::testing::tagged_schemes;
using meniscus::json;

// Fit of kappa = kappa_0 + K2 Y over the particles with a curvature.
struct ModeFit {
  double kappa0 = 0, K2 = 0;
  int count = 0;
};

template <int D>
ModeFit fit_mode(const meniscus::Simulation<D>& sim, const Vec<D>& c) {
  const Index n = sim.store.size();
  const Vec<D>* x = sim.store.vector("x");
  const Vec<D>* nn = sim.store.vector("n");
  const double* kappa = sim.store.scalar("kappa");
  const double* m = sim.store.scalar("m");
  const double* rho = sim.store.scalar("rho");
  double sw = 0, sy = 0, syy = 0, sk = 0, sky = 0;
  ModeFit f;
  for (Index i = 0; i < n; ++i) {
    if (kappa[i] == 0.0) continue;
    const Vec<D> d = x[i] - c;
    const double r2 = d.squaredNorm();
    const double Y = D == 3 ? 0.5 * (3 * d[D - 1] * d[D - 1] / r2 - 1) : (d[0] * d[0] - d[1] * d[1]) / r2;
    const double w = nn[i].norm() * m[i] / rho[i];
    sw += w, sy += w * Y, syy += w * Y * Y, sk += w * kappa[i], sky += w * kappa[i] * Y;
    ++f.count;
  }
  f.K2 = (sky - sk * sy / sw) / (syy - sy * sy / sw);
  f.kappa0 = (sk - f.K2 * sy) / sw;
  return f;
}

// Lamb's mode-2 displacement field with the interface moving by R Y: the inner potential flow
// (affine, divergence free) over the drop and a band of 5 h outside it, tapered to zero by 10 h so
// that the lattice stays untouched far away and no particle crosses the periodic boundary.
template <int D>
Vec<D> mode_displacement(const Vec<D>& p, const Vec<D>& c, double R, double h) {
  const Vec<D> d = p - c;
  const double r = d.norm(), a = R + 5 * h, b = R + 10 * h;
  const double u = std::clamp((r - a) / (b - a), 0.0, 1.0), T = 1 - u * u * (3 - 2 * u);
  Vec<D> g = Vec<D>::Zero();
  if constexpr (D == 3) {
    g << -d[0] / 2, -d[1] / 2, d[2];  // grad (r^2 P2 / 2): radial part r P2
  } else {
    g << d[0], -d[1];  // grad ((x^2 - y^2)/2): radial part r cos 2 theta
  }
  return T * g;
}

// dK2/d eps by central differences at eps = +-0.01, and kappa_0 of the undeformed drop.
template <int D>
std::pair<double, double> mode_stiffness(const std::string& scene, std::vector<std::string> sets, double R, const Vec<D>& c) {
  auto sim = build<D>(meniscus::read_json_file(source_path(scene)), sets);
  const Index n = sim->store.size();
  Vec<D>* x = sim->store.vector("x");
  Vec<D>* v = sim->store.vector("v");
  const std::vector<Vec<D>> x0(x, x + n);
  const double eps = 0.01;
  double K2[2] = {0, 0}, kappa0 = 0;
  for (int s : {-1, 0, 1}) {
    for (Index i = 0; i < n; ++i) {
      x[i] = x0[i] + (s * eps) * mode_displacement<D>(x0[i], c, R, sim->h);
      v[i] = Vec<D>::Zero();
    }
    sim->evaluate();
    const ModeFit f = fit_mode(*sim, c);
    EXPECT_GT(f.count, 50);
    if (s == 0) kappa0 = f.kappa0;
    else K2[(s + 1) / 2] = f.K2;
  }
  return {(K2[1] - K2[0]) / (2 * eps), kappa0};
}

// Every seed scheme with a curvature field (the tensor form has none), at R/dx = 10 and 20: within 5%
// of (n^2 - 1)/R = 15 (measured 0.96-1.01 of it); the mean curvature within 2% of 1/R.
TEST(ModeCurvature, DeformedCircleGivesLambsCurvaturePerturbation) {
  const double R = 0.2, exact = 3.0 / R;
  const Vec<2> c(0.5, 0.5);
  int tested = 0;
  for (const std::string& scheme : tagged_schemes("seed")) {
    const json scene = meniscus::read_json_file(source_path("scenes/oscillating_droplet_linear.json"));
    if (!build<2>(scene, {"scheme=" + scheme})->store.has("kappa")) {
      std::printf("[ %s ] no curvature field: left out\n", scheme.c_str());
      continue;
    }
    ++tested;
    for (double dx : {0.02, 0.01}) {
      const auto [k, kappa0] = mode_stiffness<2>("scenes/oscillating_droplet_linear.json",
                                                 {"scheme=" + std::string(scheme), "dx=" + std::to_string(dx)}, R, c);
      std::printf("[ %s, R/dx = %.0f ] dK2/deps = %.3f (exact %.3f, ratio %.4f), kappa_0 R = %.4f\n", scheme.c_str(), R / dx, k,
                  exact, k / exact, kappa0 * R);
      EXPECT_NEAR(k / exact, 1.0, 0.05) << scheme << " at dx = " << dx;
      EXPECT_NEAR(kappa0 * R, 1.0, 0.02) << scheme << " at dx = " << dx;
    }
  }
  EXPECT_GE(tested, 2) << "the seed schemes with a curvature field";
}

// The 3D benchmark drop (R/dx = 10, quintic, h = 1.3 dx) with csf and adami_2010: within 3% of
// (n - 1)(n + 2)/R = 20 (measured 0.996 and 0.978 of it); the mean curvature within 2% of 2/R.
TEST(ModeCurvature, DeformedSphereGivesLambsCurvaturePerturbation) {
  const double R = 0.2, exact = 4.0 / R;
  const Vec<3> c(0.35, 0.35, 0.35);
  for (const char* scheme : {"csf", "adami_2010"}) {
    const auto [k, kappa0] =
        mode_stiffness<3>("scenes/oscillating_droplet_3d.json", {"scheme=" + std::string(scheme)}, R, c);
    std::printf("[ %s, 3D, R/dx = 10 ] dK2/deps = %.3f (exact %.3f, ratio %.4f), kappa_0 R / 2 = %.4f\n", scheme, k, exact,
                k / exact, kappa0 * R / 2);
    EXPECT_NEAR(k / exact, 1.0, 0.03) << scheme;
    EXPECT_NEAR(kappa0 * R / 2, 1.0, 0.02) << scheme;
  }
}

}  // namespace
