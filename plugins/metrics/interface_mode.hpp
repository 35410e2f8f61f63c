// Helpers shared by the single-mode interface metrics (capillary_wave, growth_rate in
// interface_mode.cpp; kelvin_helmholtz in kelvin_helmholtz.cpp): the interface mode from a volume
// integral over the particles, and the least-squares fit of a growth rate in the linear phase.
//
// The mode amplitude: for a nearly flat interface y = eta(x) between two fluids, periodic along x
// (axis 0), its normal along the last axis, with the fluid `below` filling y < eta(x) above a flat
// bottom (a wall, or any fixed level) and `above` the rest up to a flat top,
//   int_below cos(k x) dA - int_above cos(k x) dA = 2 int_0^L eta cos(k x) dx = a L   (L a multiple of lambda),
// so a = (1/L) (sum_below V_i cos(k x_i) - sum_above V_i cos(k x_i)) with the particle rest volumes
// V_i = m_i/rho0_i (no density smearing across the interface enters; weak compressibility changes V
// by ~(c0 Ma)^2 only). The sum is a quadrature over the particles as a Lagrangian map of the fluid:
// smooth displacements keep it accurate to sub-particle amplitudes; wall particles are left out.
#pragma once

#include <meniscus/error.hpp>
#include <meniscus/registry.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace meniscus::single_mode {

inline void check_pair(const PhaseTable& ph, int below, int above, const char* metric) {
  if (below >= ph.size() || above >= ph.size() || below == above)
    throw InputError("", "/metrics", std::string("two different fluid indices below ") + std::to_string(ph.size()) +
                                         " for metric '" + metric + "' (below, above)",
                     std::to_string(below) + ", " + std::to_string(above));
}

struct Mode {
  double c = 0, s = 0;  // cos and sin components of the interface mode: eta ~ c cos(k (x - x0)) + s sin(k (x - x0))
};

// Mode k of the interface from the volume integral of the file comment (x along axis 0).
template <int D>
Mode interface_mode(const MetricContext<D>& c, int below, int above, double k, double x0) {
  const Vec<D>* x = c.vector("x");
  const double* m = c.scalar("m");
  const int* ph = c.integer("phase");
  const int* wall = c.has("wall") ? c.integer("wall") : nullptr;
  const double* rho0 = c.phases->rho0.data();
  double sc = 0, ss = 0;
  for (Index i = 0; i < c.n(); ++i) {
    if (wall && wall[i]) continue;
    const double sgn = ph[i] == below ? 1.0 : ph[i] == above ? -1.0 : 0.0;
    if (sgn == 0) continue;
    const double V = m[i] / rho0[ph[i]];  // rest volume
    const double th = k * (x[i][0] - x0);
    sc += sgn * V * std::cos(th);
    ss += sgn * V * std::sin(th);
  }
  double area = 1;  // the domain's extent across x (1 in 2D): a = sum / (L_x * extent)
  for (int q = 1; q < D - 1; ++q) area *= c.domain->length()[q];
  const double L = c.domain->length()[0] * area;
  return {sc / L, ss / L};  // a = (1/L) (sum_below - sum_above) V cos(k x)
}

inline double wavelength_or_domain(double given, double Lx) { return given > 0 ? given : Lx; }

// Shape of the linear growth of an amplitude a(t) = A f(n t) from t = 0.
enum class Growth {
  Cosh,  // a = A cosh(n t): displaced interface, no velocity perturbation (starts at rest relative to the mode)
  Sinh,  // a = A sinh(n t): flat interface, velocity perturbation (a(0) = 0)
  Exp,   // a = A exp(n t): the growing eigenmode itself
};

// Least-squares fit of ln a_i = ln A + ln f(n t_i) over n (ln A eliminated: the mean residual); for
// Cosh and Sinh over n >= 0 by a scan of 400 rates up to 50/t_max and a golden-section refinement
// around the best, for Exp in closed form (any sign). Samples with t <= 0 are left out for Sinh.
// NaN with fewer than 3 samples or no time span.
double fit_growth_rate(const std::vector<double>& t, const std::vector<double>& la, Growth shape);

}  // namespace meniscus::single_mode
