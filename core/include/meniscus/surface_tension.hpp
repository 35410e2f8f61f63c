#pragma once
// Shared pieces of the surface-tension plugins, installed so that an out-of-tree variant uses the same
// ones: the neighbour volume weights (m_b/rho_b or the number-density volume V_b), the curvature's
// extension to the band's tails, the colour-gradient sum, the surface-tension coefficient a particle feels, the colour jump
// [c], and the capillary time-step limit (examples/toy_plugin/capped_csf.cpp uses them).
//
// Conventions used by every plugin of this folder (see the reference doc, Kurapati 2017,
// "Continuum Surface Force Method" and "Surface Tension"):
//   c      colour, PhaseTable::colour[phase] (0 for the first fluid, 1 for the others by default);
//   n      = grad c / [c], points from colour 0 into colour 1;
//   n_hat  = n/|n| where |n| > epsilon (N = 1), else 0 (N = 0); delta_s = |n|;
//   kappa  = -div n_hat (Brackbill, Kothe & Zemach 1992; Morris 2000): POSITIVE for a drop of
//            colour 1 in colour 0 (kappa = 1/R in 2D, 2/R in 3D), negative for a drop of colour 0;
//   force  F_s = sigma kappa grad c = sigma kappa n [c] per unit volume, i.e. a = sigma kappa n / rho.
//          This is the doc's a_s = -(sigma/rho) (div n_hat) n, and it pushes interface particles
//          towards the colour-1 side of a colour-1 drop: the pressure inside a drop is higher,
//          p_in - p_out = +sigma/R (2D), +2 sigma/R (3D), whichever colour the drop has.
#include <meniscus/equation.hpp>
#include <meniscus/registry.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace meniscus::st {

// ---- neighbour volumes -----------------------------------------------------------------------

inline ParamSpec volume_weights_param() {
  return P("volume_weights", ParamType::String,
           "how a neighbour b is weighted: mass_density uses m_b/rho_b; number_density uses V_b = 1/sum_c W_bc, the field "
           "V written by number_density_volume in an earlier stage (better for large density ratios)")
      .def("mass_density")
      .choices({"mass_density", "number_density"});
}

inline bool number_weights(const Params& p) { return p.str("volume_weights") == "number_density"; }

// The fields a volume weight reads.
inline void add_volume_reads(FieldUse& u, bool number) {
  if (number) {
    u.reads.push_back(S("V"));
  } else {
    u.reads.push_back(S("m"));
    u.reads.push_back(S("rho"));
  }
}

// m_b / rho_b, divided once per particle before the pair loops (the same quotient, so the same bits),
// not once per pair: the loops then gather one value and do no division.
struct MassVolume {
  const double* v;
  double operator[](Index b) const { return v[b]; }
};
struct NumberVolume {
  const double* V;
  double operator[](Index b) const { return V[b]; }
};

// Calls body(vol) with vol[b] the volume of particle b; the choice is made once per run, so the
// pair loops inside body carry no branch on it.
template <int D, class F>
void with_volumes(const StageContext<D>& ctx, bool number, F&& body) {
  if (number) {
    body(NumberVolume{ctx.scalar("V")});
    return;
  }
  // A scratch per calling thread (runs of different simulations may share a process), kept between
  // calls so that it is allocated once.
  thread_local std::vector<double> volume;
  const double* m = ctx.scalar("m");
  const double* rho = ctx.scalar("rho");
  const Index n = ctx.n();
  volume.resize(static_cast<std::size_t>(n));
  double* const v = volume.data();
  for_each_particle(n, [&](Index b) { v[b] = m[b] / rho[b]; });
  body(MassVolume{v});
}

// ---- curvature in the tails of the band ---------------------------------------------------------

// The `extend` parameter of the corrected curvature forms.
inline ParamSpec extend_curvature_param() {
  return P("extend", ParamType::Boolean,
           "also give a curvature to the particles of the band's tails (0 < |n| <= epsilon, N = 0): the Shepard mean "
           "sum_b N_b V_b kappa_b W_ab / sum_b N_b V_b W_ab of their reliable neighbours. Without it the tails carry "
           "no force, and the pressure jump of a drop converges to about 0.995 sigma kappa (smoothed colour, "
           "epsilon_h = 0.01) instead of sigma kappa")
      .def(false);
}

// kappa_a for the particles with N_a = 0 and delta_s_a > 0 (a normal, but not a reliable one), from the
// reliable neighbours' kappa (written before this call); 0 where none is reliable. The reliable
// particles' kappa is only read, so the pass is race-free.
template <int D, class Vol>
void extend_curvature(const StageContext<D>& ctx, const Vol vol, const double* N, double* kappa) {
  const double* delta = ctx.scalar("delta_s");
  for_each_particle_sparse(ctx.n(), [&](Index i) {
    if (N[i] != 0.0 || delta[i] == 0.0) return;
    double s = 0, f = 0;
    // kappa_a = sum_b N_b V_b kappa_b W_ab / sum_b N_b V_b W_ab (Shepard mean over reliable neighbours)
    for (const auto q : ctx.neighbours(i)) {
      const double wb = N[q.j] * vol[q.j] * q.w;
      s += wb * kappa[q.j];
      f += wb;
    }
    kappa[i] = f > 0 ? s / f : 0.0;
  });
}

// ---- colour gradient ---------------------------------------------------------------------------

// sum_b w_ab (c_b - c_a) grad_a W_ab for particle a: the loop the colour-gradient forms share, each
// giving its pair term pair(b, c_b - c_a) = w_ab (c_b - c_a) (Shadloo-Yildiz's 2/(psi_a + psi_b), Adami's
// (V_a^2 + V_b^2) rho_a/(rho_a + rho_b)).
template <int D, class Pair>
Vec<D> colour_gradient_sum(const StageContext<D>& ctx, Index a, const double* c, Pair&& pair) {
  const double ca = c[a];
  Vec<D> g = Vec<D>::Zero();
  for (const auto q : ctx.neighbours(a)) g += (pair(q.j, c[q.j] - ca) * q.f) * q.rij;
  return g;
}

// ---- colour jump and surface tension coefficient -----------------------------------------------

// [c]: the largest minus the smallest phase colour (1 for the default colours 0/1); 1 when every
// phase has the same colour (there is no interface then and n = 0 anyway).
inline double colour_jump(const PhaseTable& ph) {
  if (ph.colour.empty()) return 1.0;
  const auto [lo, hi] = std::minmax_element(ph.colour.begin(), ph.colour.end());
  return *hi - *lo > 0 ? *hi - *lo : 1.0;
}

// sigma_a, the coefficient particle a feels: 0 for one phase; sigma_of(0,1) for two phases; for more
// phases (a simple documented rule) sigma between a's phase and the phase of a's nearest neighbour of
// another phase within this equation's support, 0 when there is none. Reads only the pair list
// (j, r), never kernel values, so it also serves equations that do not use neighbours.
template <int D>
void particle_sigma(const StageContext<D>& ctx, std::vector<double>& out) {
  const Index n = ctx.n();
  out.resize(static_cast<std::size_t>(n));
  const PhaseTable& ph = *ctx.phases;
  if (ph.size() <= 2) {
    const double s = ph.size() == 2 ? ph.sigma_of(0, 1) : 0.0;
    std::fill(out.begin(), out.end(), s);
    return;
  }
  const int* phase = ctx.integer("phase");
  const double support = ctx.support();
  double* o = out.data();
  for_each_particle(n, [&](Index i) {
    const int pa = phase[i];
    double rmin = support, s = 0.0;
    // sigma_a = sigma(phase_a, phase of the nearest b with phase_b != phase_a)
    for (const auto q : ctx.pairs(i)) {
      if (phase[q.j] != pa && q.r < rmin) {
        rmin = q.r;
        s = ph.sigma_of(pa, phase[q.j]);
      }
    }
    o[i] = s;
  });
}

// ---- time step --------------------------------------------------------------------------------

// Capillary-wave limit dt <= 0.25 sqrt(rho_min h^3 / (2 pi sigma_max)): the explicit surface-tension
// constraint of Brackbill, Kothe & Zemach 1992 (J. Comput. Phys. 100:335) in the SPH form of Morris
// 2000 (Int. J. Numer. Meth. Fluids 33:333) and PySPH; rho_min is the smallest reference density of
// the phase table (the light phase limits the step).
inline double capillary_dt_limit(const PhaseTable& ph, double h) {
  const double s = ph.max_sigma();
  if (!(s > 0)) return kInf;
  return 0.25 * std::sqrt(ph.min_rho0() * h * h * h / (2.0 * kPi * s));
}

}  // namespace meniscus::st
