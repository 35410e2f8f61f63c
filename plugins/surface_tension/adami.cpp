// Adami, Hu & Adams 2010 multi-phase SPH with a reproducing-divergence curvature, on number-density
// volumes V_a = 1/sum_b W_ab, and the Hu & Adams 2006 surface stress.
//   [A10] S. Adami, X. Y. Hu, N. A. Adams, A new surface-tension formulation for multi-phase SPH using a
//         reproducing divergence approximation, J. Comput. Phys. 229 (2010) 5011-5021.
//   [HA06] X. Y. Hu, N. A. Adams, A multi-phase SPH method for macroscopic and mesoscopic flows,
//         J. Comput. Phys. 213 (2006) 844-861.
// Equation numbers of [A10] are those cited by PySPH's pysph/sph/surface_tension.py (colour gradient
// eqs. 14-15, reproducing divergence eq. 20); the momentum-equation averages (density-weighted
// inter-particle pressure, harmonic-mean viscosity) are [HA06]'s, used unchanged by [A10] (numbered
// eqs. 6-8 in Adami, Hu & Adams, J. Comput. Phys. 241 (2013) 292).
#include <meniscus/surface_tension.hpp>
#include "../equations/common.hpp"

#include <Eigen/LU>

namespace meniscus::st {
namespace {

template <int D>
class NumberDensityVolume : public Equation<D> {
 public:
  explicit NumberDensityVolume(const Params& p) : write_density_(p.flag("write_density")) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "number_density_volume";
    i.doc = "Particle volume from the number density: V_a = 1/sum_b W_ab (self included). With write_density it also "
            "sets rho_a = m_a/V_a = m_a sum_b W_ab, the multi-phase density of Hu & Adams / Adami et al., which unlike "
            "summation_density does not smear the density across an interface of different densities.";
    i.reference = "[A10] S. Adami, X. Y. Hu, N. A. Adams, J. Comput. Phys. 229 (2010) 5011-5021, sec. 2; X. Y. Hu, N. A. "
                  "Adams, J. Comput. Phys. 213 (2006) 844-861; M. S. Shadloo, M. Yildiz, Int. J. Numer. Meth. Engng 87 "
                  "(2011) 988-1006 (number density psi_a = sum_b W_ab)";
    i.params = {
        P("write_density", ParamType::Boolean, "also set rho_a = m_a sum_b W_ab (use instead of summation_density)")
            .def(false),
    };
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.writes = {S("V")};
    if (write_density_) {
      u.reads = {S("m")};
      u.writes.push_back(S("rho"));
    }
    return u;
  }

  void run(const StageContext<D>& ctx) override {
    double* V = ctx.scalar("V");
    double* rho = write_density_ ? ctx.scalar("rho") : nullptr;
    const double* m = write_density_ ? ctx.scalar("m") : nullptr;
    for_each_particle(ctx.n(), [&](Index i) {
      double psi = 0;
      // psi_a = sum_b W_ab, V_a = 1/psi_a, rho_a = m_a psi_a ([A10] sec. 2; [HA06])
      for (const auto q : ctx.neighbours(i)) psi += q.w;
      V[i] = 1.0 / psi;
      if (rho) rho[i] = m[i] * psi;
    });
  }

 private:
  bool write_density_;
};

template <int D>
class AdamiColourGradient : public Equation<D> {
 public:
  explicit AdamiColourGradient(const Params&) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "adami_colour_gradient";
    i.doc = "Density-weighted colour gradient n_a = (1/V_a) sum_b (V_a^2 + V_b^2) (c~_ab - c_a) grad_a W_ab / [c] with the "
            "density-weighted pair colour c~_ab = (rho_b c_a + rho_a c_b)/(rho_a + rho_b), so c~_ab - c_a = rho_a (c_b - "
            "c_a)/(rho_a + rho_b), and number-density volumes V (number_density_volume). Only neighbours of another colour "
            "contribute (the colour index of Hu & Adams: 1 for a particle of another phase, 0 for the own phase), so n is "
            "exactly 0 in the bulk of a disordered phase; subtracting c_a changes nothing in the continuum. Writes n (from "
            "colour 0 into colour 1); unit_normal gives N, n_hat and delta_s.";
    i.reference = "[A10] S. Adami, X. Y. Hu, N. A. Adams, J. Comput. Phys. 229 (2010) 5011-5021, eqs. 14-15 (as cited by "
                  "PySPH's AdamiColorGradient, which keeps c_a and so picks up the zero-order error sum_b (V_a^2 + V_b^2) "
                  "grad W in the bulk of colour 1); colour index: X. Y. Hu, N. A. Adams, J. Comput. Phys. 213 (2006) 844-861";
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("c"), S("V"), S("rho")};
    u.writes = {V("n")};
    return u;
  }

  void setup(const SetupContext& s) override { inv_jump_ = 1.0 / colour_jump(*s.phases); }

  void run(const StageContext<D>& ctx) override {
    const double* c = ctx.scalar("c");
    const double* V = ctx.scalar("V");
    const double* rho = ctx.scalar("rho");
    Vec<D>* n = ctx.vector("n");
    const double inv_jump = inv_jump_;
    for_each_particle(ctx.n(), [&](Index i) {
      const double Va = V[i], Va2 = Va * Va, ra = rho[i];
      // grad c_a = (1/V_a) sum_b (V_a^2 + V_b^2) (c~_ab - c_a) grad_a W_ab, c~_ab - c_a = rho_a (c_b - c_a)/(rho_a + rho_b)
      // ([A10] eqs. 14-15 with the colour index of [HA06])
      const Vec<D> g = colour_gradient_sum(ctx, i, c, [&](Index b, double dc) {
        const double Vb = V[b];
        return (Va2 + Vb * Vb) * (ra * dc / (ra + rho[b]));
      });
      n[i] = (inv_jump / Va) * g;
    });
  }

 private:
  double inv_jump_ = 1.0;
};

template <int D>
class AdamiCurvature : public Equation<D> {
 public:
  explicit AdamiCurvature(const Params& p)
      : reliable_only_(p.flag("reliable_neighbours_only")), matrix_(p.str("correction") == "matrix") {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "adami_curvature";
    i.doc = "Curvature from the reproducing divergence approximation: kappa_a = -(div n_hat)_a with (div n_hat)_a = d "
            "sum_b V_b (n_hat_a - n_hat_b) . grad_a W_ab / sum_b V_b x_ab . grad_a W_ab (d: dimension; exact for a linear "
            "field on an isotropic neighbourhood, and the denominator corrects for missing neighbours). SIGN as "
            "interface_curvature: positive for a drop of colour 1. Computed where N_a = 1 (0 elsewhere); with "
            "reliable_neighbours_only, both sums run over neighbours with N_b = 1 only. V: number_density_volume. "
            "correction = matrix: (div n_hat)_a = tr(L_a sum_b V_b (n_hat_b - n_hat_a) (x) grad_a W_ab) with L_a = "
            "(-sum_b V_b x_ab (x) grad_a W_ab)^-1 (the kernel-gradient correction of Bonet & Lok 1999), exact for a "
            "linear field on any neighbourhood, where the scalar form assumes an isotropic one: on the static drop's "
            "lattice the scalar form's force implies a jump +0.8% high at R/dx = 40, the matrix form +0.16%.";
    i.reference = "[A10] S. Adami, X. Y. Hu, N. A. Adams, J. Comput. Phys. 229 (2010) 5011-5021, eq. 20 (as cited by "
                  "PySPH's AdamiReproducingDivergence); J. Bonet, T.-S. L. Lok, Comput. Methods Appl. Mech. Engrg. 180 "
                  "(1999) 97-115 (corrected kernel gradient)";
    i.params = {
        P("reliable_neighbours_only", ParamType::Boolean,
          "restrict both sums to neighbours with a reliable normal (N_b = 1); false: all neighbours (n_hat_b = 0 for "
          "unreliable ones), as in PySPH, which gives a spurious curvature at the edges of the band of normals, even "
          "for a flat interface")
            .def(true),
        P("correction", ParamType::String,
          "scalar: Adami's normalisation by sum_b V_b x_ab . grad_a W_ab / d; matrix: the full kernel-gradient "
          "correction matrix (Bonet & Lok 1999)")
            .def("scalar")
            .choices({"scalar", "matrix"}),
    };
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {V("n_hat"), S("N"), S("V")};
    u.writes = {S("kappa")};
    return u;
  }

  void setup(const SetupContext& s) override { dim_ = s.dim > 0 ? s.dim : D; }

  void run(const StageContext<D>& ctx) override {
    const Vec<D>* nh = ctx.vector("n_hat");
    const double* N = ctx.scalar("N");
    const double* V = ctx.scalar("V");
    double* kappa = ctx.scalar("kappa");
    const double d = static_cast<double>(dim_);
    const bool reliable_only = reliable_only_;
    if (matrix_) {
      run_matrix(ctx, nh, N, V, kappa);
      return;
    }
    for_each_particle_sparse(ctx.n(), [&](Index i) {
      if (N[i] == 0.0) {
        kappa[i] = 0.0;
        return;
      }
      const Vec<D> na = nh[i];
      double num = 0, den = 0;
      // kappa_a = -d sum_b V_b (n_hat_a - n_hat_b) . grad_a W_ab / sum_b V_b x_ab . grad_a W_ab ([A10] eq. 20); grad_a W_ab = f x_ab
      for (const auto q : ctx.neighbours(i)) {
        const double wb = (reliable_only ? N[q.j] : 1.0) * V[q.j] * q.f;
        num += wb * (na - nh[q.j]).dot(q.rij);
        den += wb * q.r * q.r;
      }
      kappa[i] = den != 0.0 ? -d * num / den : 0.0;
    });
  }

 private:
  void run_matrix(const StageContext<D>& ctx, const Vec<D>* nh, const double* N, const double* V, double* kappa) const {
    using Mat = Eigen::Matrix<double, D, D>;
    const bool reliable_only = reliable_only_;
    for_each_particle_sparse(ctx.n(), [&](Index i) {
      if (N[i] == 0.0) {
        kappa[i] = 0.0;
        return;
      }
      const Vec<D> na = nh[i];
      Mat M = Mat::Zero(), G = Mat::Zero();
      // kappa_a = -tr(L_a sum_b V_b (n_hat_b - n_hat_a) (x) grad_a W_ab), L_a^-1 = -sum_b V_b x_ab (x) grad_a W_ab (Bonet & Lok 1999)
      for (const auto q : ctx.neighbours(i)) {
        const double wb = (reliable_only ? N[q.j] : 1.0) * V[q.j] * q.f;
        M.noalias() -= wb * q.rij * q.rij.transpose();
        G.noalias() += wb * (nh[q.j] - na) * q.rij.transpose();
      }
      const double det = M.determinant();
      kappa[i] = std::abs(det) > 1e-12 * std::pow(M.trace(), D) ? -(G * M.inverse()).trace() : 0.0;
    });
  }

  bool reliable_only_;
  bool matrix_;
  int dim_ = D;
};

template <int D>
class AdamiPressureGradient : public Equation<D> {
 public:
  explicit AdamiPressureGradient(const Params&) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "adami_pressure_gradient";
    i.doc = "Multi-phase pressure acceleration acc_a += -(1/m_a) sum_b (V_a^2 + V_b^2) p~_ab grad_a W_ab with the "
            "density-weighted inter-particle pressure p~_ab = (rho_b p_a + rho_a p_b)/(rho_a + rho_b) and number-density "
            "volumes V. Antisymmetric: conserves momentum. Continuous pressure across a density jump.";
    i.reference = "[A10] S. Adami, X. Y. Hu, N. A. Adams, J. Comput. Phys. 229 (2010) 5011-5021, sec. 2 (momentum "
                  "equation of X. Y. Hu, N. A. Adams, J. Comput. Phys. 213 (2006) 844-861; eqs. 7-8 of Adami et al., "
                  "J. Comput. Phys. 241 (2013) 292)";
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("m"), S("rho"), S("p"), S("V")};
    u.accumulates = {V("acc")};
    return u;
  }

  void run(const StageContext<D>& ctx) override {
    const double* m = ctx.scalar("m");
    const double* rho = ctx.scalar("rho");
    const double* p = ctx.scalar("p");
    const double* V = ctx.scalar("V");
    Vec<D>* acc = ctx.vector("acc");
    for_each_particle(ctx.n(), [&](Index i) {
      const double ra = rho[i], pa = p[i], Va2 = V[i] * V[i];
      Vec<D> a = Vec<D>::Zero();
      // acc_a = -(1/m_a) sum_b (V_a^2 + V_b^2) p~_ab grad_a W_ab, p~_ab = (rho_b p_a + rho_a p_b)/(rho_a + rho_b) ([A10] sec. 2; [HA06])
      for (const auto q : ctx.neighbours(i)) {
        const double rb = rho[q.j], Vb = V[q.j];
        const double pab = (rb * pa + ra * p[q.j]) / (ra + rb);
        a -= ((Va2 + Vb * Vb) * pab * q.f) * q.rij;
      }
      acc[i] += a / m[i];
    });
  }
};

template <int D>
class AdamiViscosity : public Equation<D> {
 public:
  explicit AdamiViscosity(const Params&) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "adami_viscosity";
    i.doc = "Multi-phase viscous acceleration acc_a += (1/m_a) sum_b (V_a^2 + V_b^2) eta~_ab v_ab (1/r_ab) dW/dr with "
            "the harmonic mean eta~_ab = 2 eta_a eta_b/(eta_a + eta_b) of the dynamic viscosities eta = rho0 nu of the "
            "phases (0 when either is 0, never NaN) and number-density volumes V. Antisymmetric: conserves momentum. "
            "Time-step limit 0.125 h^2 / max nu, scaled for a stiffer kernel than the quintic spline as in morris_viscosity.";
    i.reference = "[A10] S. Adami, X. Y. Hu, N. A. Adams, J. Comput. Phys. 229 (2010) 5011-5021, sec. 2 (X. Y. Hu, N. A. "
                  "Adams, J. Comput. Phys. 213 (2006) 844-861; eqs. 6 and 8 of Adami et al., J. Comput. Phys. 241 (2013) 292)";
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("m"), V("v"), S("V"), I("phase")};
    u.accumulates = {V("acc")};
    return u;
  }

  void setup(const SetupContext& s) override {
    h_ = s.h;
    kernel_factor_ = basic::viscous_kernel_factor(s.kernel, s.dim > 0 ? s.dim : D);
    const int np = s.phases->size();
    eta_.assign(static_cast<std::size_t>(np * np), 0.0);
    for (int a = 0; a < np; ++a)
      for (int b = 0; b < np; ++b) {
        const double ea = s.phases->rho0[a] * s.phases->nu[a], eb = s.phases->rho0[b] * s.phases->nu[b];
        eta_[a * np + b] = ea + eb > 0 ? 2.0 * ea * eb / (ea + eb) : 0.0;  // harmonic mean, 0 (not NaN) for inviscid
      }
    nphases_ = np;
  }

  void run(const StageContext<D>& ctx) override {
    const double* m = ctx.scalar("m");
    const Vec<D>* v = ctx.vector("v");
    const double* V = ctx.scalar("V");
    const int* phase = ctx.integer("phase");
    Vec<D>* acc = ctx.vector("acc");
    const double* eta = eta_.data();
    const int np = nphases_;
    for_each_particle(ctx.n(), [&](Index i) {
      const Vec<D> va = v[i];
      const double Va2 = V[i] * V[i];
      const double* eta_a = eta + phase[i] * np;
      Vec<D> a = Vec<D>::Zero();
      // acc_a = (1/m_a) sum_b (V_a^2 + V_b^2) eta~_ab v_ab (1/r) dW/dr, eta~_ab = 2 eta_a eta_b/(eta_a + eta_b) ([A10] sec. 2; [HA06])
      for (const auto q : ctx.neighbours(i)) {
        const double Vb = V[q.j];
        a += ((Va2 + Vb * Vb) * eta_a[phase[q.j]] * q.f) * (va - v[q.j]);
      }
      acc[i] += a / m[i];
    });
  }

  double dt_limit(const StageContext<D>& ctx) const override {
    return basic::viscous_dt_limit(smoothing_length(h_, ctx.h), ctx.phases->max_nu(), kernel_factor_);
  }

 private:
  double h_ = 0, kernel_factor_ = 1.0;
  int nphases_ = 0;
  std::vector<double> eta_;  // harmonic means per phase pair, filled at setup
};

template <int D>
class HuAdamsSurfaceStress : public Equation<D> {
 public:
  explicit HuAdamsSurfaceStress(const Params&) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "hu_adams_surface_stress";
    i.doc = "Momentum-conserving surface force from the traceless capillary stress Pi = sigma delta_s (I/d - n_hat n_hat) "
            "(= sigma (|grad c| I/d - grad c grad c/|grad c|), reliable normals only): acc_a += (1/m_a) sum_b (V_a^2 Pi_a + "
            "V_b^2 Pi_b) . grad_a W_ab with number-density volumes V. Continuum limit (1/rho) div Pi = (sigma/rho) kappa "
            "grad c - (1 - 1/d)(sigma/rho) grad delta_s: the same pressure jump as csf_force plus an isotropic part that "
            "integrates to zero across the interface. Time-step limit 0.25 sqrt(rho_min h^3/(2 pi sigma_max)).";
    i.reference = "X. Y. Hu, N. A. Adams, J. Comput. Phys. 213 (2006) 844-861 (surface stress); used in PySPH's "
                  "ConstructStressMatrix/SurfaceForceAdami ('adami_stress' scheme); [A10] S. Adami, X. Y. Hu, N. A. Adams, "
                  "J. Comput. Phys. 229 (2010) 5011-5021, sec. 1 (the stress form it compares with)";
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("m"), S("V"), S("N"), V("n_hat"), S("delta_s"), I("phase")};
    u.accumulates = {V("acc")};
    return u;
  }

  void setup(const SetupContext& s) override {
    h_ = s.h;
    inv_d_ = 1.0 / (s.dim > 0 ? s.dim : D);
  }

  void run(const StageContext<D>& ctx) override {
    particle_sigma(ctx, sigma_);
    const double* sigma = sigma_.data();
    const double* m = ctx.scalar("m");
    const double* V = ctx.scalar("V");
    const double* N = ctx.scalar("N");
    const Vec<D>* nh = ctx.vector("n_hat");
    const double* delta = ctx.scalar("delta_s");
    Vec<D>* acc = ctx.vector("acc");
    const double inv_d = inv_d_;
    for_each_particle(ctx.n(), [&](Index i) {
      // V_a^2 Pi_a . g = V_a^2 sigma_a N_a delta_a (g/d - n_a (n_a . g))
      const double pa = V[i] * V[i] * sigma[i] * N[i] * delta[i];
      const Vec<D> na = nh[i];
      Vec<D> a = Vec<D>::Zero();
      // acc_a = (1/m_a) sum_b (V_a^2 Pi_a + V_b^2 Pi_b) . grad_a W_ab, Pi = sigma delta_s (I/d - n_hat n_hat) ([HA06])
      for (const auto q : ctx.neighbours(i)) {
        const Index j = q.j;
        const Vec<D> g = q.f * q.rij;
        const double pb = V[j] * V[j] * sigma[j] * N[j] * delta[j];
        a += pa * (inv_d * g - na * na.dot(g)) + pb * (inv_d * g - nh[j] * nh[j].dot(g));
      }
      acc[i] += a / m[i];
    });
  }

  double dt_limit(const StageContext<D>& ctx) const override {
    return capillary_dt_limit(*ctx.phases, smoothing_length(h_, ctx.h));
  }

 private:
  double h_ = 0, inv_d_ = 1.0 / D;
  std::vector<double> sigma_;
};

}  // namespace
MENISCUS_REGISTER_EQUATION(NumberDensityVolume);
MENISCUS_REGISTER_EQUATION(AdamiColourGradient);
MENISCUS_REGISTER_EQUATION(AdamiCurvature);
MENISCUS_REGISTER_EQUATION(AdamiPressureGradient);
MENISCUS_REGISTER_EQUATION(AdamiViscosity);
MENISCUS_REGISTER_EQUATION(HuAdamsSurfaceStress);
}  // namespace meniscus::st
