#pragma once
// Small helpers shared by the basic weakly-compressible equations (EOS time-step limits, the
// smoothing length an equation works with).
#include <meniscus/equation.hpp>
#include <meniscus/error.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace meniscus::basic {

// Largest particle speed. OpenMP max-reduction: the result does not depend on the thread count.
template <int D>
double max_speed(const Vec<D>* v, Index n) {
  double m2 = 0;
#pragma omp parallel for schedule(static) reduction(max : m2)
  for (Index i = 0; i < n; ++i) m2 = std::max(m2, v[i].squaredNorm());
  return std::sqrt(m2);
}

// Acoustic (CFL) limit of a weakly-compressible EOS: a signal crosses 0.25 h per step at the
// speed of sound plus the flow speed (Monaghan 1992, Annu. Rev. Astron. Astrophys. 30:543, Sec. 10).
template <int D>
double acoustic_dt_limit(const StageContext<D>& ctx, double h, double c0) {
  return 0.25 * h / (c0 + max_speed(ctx.vector("v"), ctx.n()));
}

// The explicit viscous step 0.125 h^2/nu (Morris, Fox & Zhu 1997; PySPH) holds for the quintic spline,
// whose second-derivative weight (Kernel::second_derivative_weight) is 1.870, 924/478 and 2 in 1, 2 and
// 3D. A kernel with a larger weight at the same h (2D: Wendland C4 4.5, cubic spline 2.86) is stiffer and
// gets a proportionally smaller step: Wendland C4 at h = 1.5 dx, nu = 0.2 went unstable at the full one.
inline double viscous_kernel_factor(const Kernel* k, int dim) {
  if (!k) return 1.0;
  const double quintic = dim == 1 ? 1.8704555 : dim == 2 ? 924.0 / 478.0 : 2.0;
  return std::min(1.0, quintic * (1 + 1e-6) / k->second_derivative_weight(dim));
}
inline double viscous_dt_limit(double h, double nu_max, double kernel_factor) {
  return nu_max > 0 ? 0.125 * h * h / nu_max * kernel_factor : kInf;
}

// A vector parameter (or the scene's gravity) as a Vec<D>; an InputError at `pointer` when it does not
// have D components.
template <int D>
Vec<D> dimension_vector(const std::vector<double>& g, const std::string& pointer, const std::string& what) {
  if (static_cast<int>(g.size()) != D)
    throw InputError("", pointer, what + " with " + std::to_string(D) + " components (the scene's dimension)",
                     std::to_string(g.size()) + " components");
  Vec<D> out;
  for (int k = 0; k < D; ++k) out[k] = g[k];
  return out;
}

// What every weakly-compressible equation of state shares: it writes p from rho and the phase's
// rho0, publishes c_sound = c0 for the health checks, and limits dt acoustically. Subclasses
// implement run() with their p(rho).
template <int D>
class EquationOfState : public Equation<D> {
 public:
  EquationOfState(double c0, double pb) : c0_(c0), pb_(pb) {}
  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("rho"), I("phase"), V("v")};  // v: only for dt_limit
    u.writes = {S("p")};
    u.global_writes = {"c_sound"};
    return u;
  }
  void setup(const SetupContext& s) override { h_ = s.h; }
  bool needs_kernel_values() const override { return false; }
  double dt_limit(const StageContext<D>& ctx) const override {
    return acoustic_dt_limit(ctx, smoothing_length(h_, ctx.h), c0_);
  }

 protected:
  // p_a = pressure(rho_a, rho0[phase_a]) + p_b for every particle, then the global c_sound = c0: the
  // part every EOS shares, so that one differs from another by its formula only.
  template <class F>
  void set_pressure(const StageContext<D>& ctx, F pressure) const {
    const double* rho = ctx.scalar("rho");
    const int* phase = ctx.integer("phase");
    double* p = ctx.scalar("p");
    const double* rho0 = ctx.phases->rho0.data();
    const double pb = pb_;
    for_each_particle(ctx.n(), [&](Index i) { p[i] = pressure(rho[i], rho0[phase[i]]) + pb; });
    ctx.global("c_sound") = c0_;
  }

  double c0_, pb_;
  double h_ = 0;
};

}  // namespace meniscus::basic
