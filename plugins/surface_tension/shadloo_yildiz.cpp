// Shadloo & Yildiz 2011 surface tension on number densities psi_a = sum_b W_ab:
//   [SY11] M. S. Shadloo, M. Yildiz, Numerical modeling of Kelvin-Helmholtz instability using smoothed
//          particle hydrodynamics, Int. J. Numer. Meth. Engng 87 (2011) 988-1006.
// Equation numbers as cited by PySPH's pysph/sph/surface_tension.py (colour gradient eq. 13, Dirac
// delta eq. 14, curvature eq. 15, force eqs. 7 and 9), with Morris' correction over reliable normals
// (J. P. Morris, Int. J. Numer. Meth. Fluids 33 (2000) 333-353, eqs. 22-24 as cited by PySPH).
// The pair volume 2/(psi_a + psi_b) = 2 V_a V_b/(V_a + V_b) uses V = 1/psi from number_density_volume.
#include <meniscus/surface_tension.hpp>

namespace meniscus::st {
namespace {

// 2/(psi_a + psi_b) with psi = 1/V.
inline double pair_volume(double Va, double Vb) { return 2.0 * Va * Vb / (Va + Vb); }

// The SY11 colour gradient of particle i (shared by the normal and the Dirac delta).
template <int D>
Vec<D> sy11_gradient(const StageContext<D>& ctx, Index i, const double* c, const double* V, double inv_jump) {
  const double Va = V[i];
  // grad C_a = sum_b 2/(psi_a + psi_b) (C_b - C_a) grad_a W_ab ([SY11] eq. 13)
  return inv_jump * colour_gradient_sum(ctx, i, c, [&](Index b, double dc) { return pair_volume(Va, V[b]) * dc; });
}

template <int D>
class Sy11ColourGradient : public Equation<D> {
 public:
  explicit Sy11ColourGradient(const Params&) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "sy11_colour_gradient";
    i.doc = "Number-density colour gradient n_a = sum_b 2/(psi_a + psi_b) (c_b - c_a) grad_a W_ab / [c], psi = 1/V "
            "(number_density_volume). Writes n (from colour 0 into colour 1); unit_normal gives N, n_hat, delta_s.";
    i.reference = "[SY11] M. S. Shadloo, M. Yildiz, Int. J. Numer. Meth. Engng 87 (2011) 988-1006, eq. 13 (as cited by "
                  "PySPH's SY11ColorGradient)";
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("c"), S("V")};
    u.writes = {V("n")};
    return u;
  }

  void setup(const SetupContext& s) override { inv_jump_ = 1.0 / colour_jump(*s.phases); }

  void run(const StageContext<D>& ctx) override {
    const double* c = ctx.scalar("c");
    const double* V = ctx.scalar("V");
    Vec<D>* n = ctx.vector("n");
    const double inv_jump = inv_jump_;
    for_each_particle(ctx.n(), [&](Index i) { n[i] = sy11_gradient(ctx, i, c, V, inv_jump); });
  }

 private:
  double inv_jump_ = 1.0;
};

template <int D>
class Sy11DiracDelta : public Equation<D> {
 public:
  explicit Sy11DiracDelta(const Params&) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "sy11_dirac_delta";
    i.doc = "Discretised surface delta ddelta_a = |sum_b 2/(psi_a + psi_b) (c_b - c_a) grad_a W_ab| / [c]: the magnitude "
            "of the SY11 colour gradient, meant to be evaluated with its own (smaller) smoothing length, e.g. h_factor "
            "0.8 as in PySPH's khi_sy11 example. Writes the scalar ddelta.";
    i.reference = "[SY11] M. S. Shadloo, M. Yildiz, Int. J. Numer. Meth. Engng 87 (2011) 988-1006, eq. 14 (as cited by "
                  "PySPH's SY11DiracDelta)";
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("c"), S("V")};
    u.writes = {S("ddelta")};
    return u;
  }

  void setup(const SetupContext& s) override { inv_jump_ = 1.0 / colour_jump(*s.phases); }

  void run(const StageContext<D>& ctx) override {
    const double* c = ctx.scalar("c");
    const double* V = ctx.scalar("V");
    double* dd = ctx.scalar("ddelta");
    const double inv_jump = inv_jump_;
    // delta_a = |grad C_a| ([SY11] eq. 14)
    for_each_particle(ctx.n(), [&](Index i) { dd[i] = sy11_gradient(ctx, i, c, V, inv_jump).norm(); });
  }

 private:
  double inv_jump_ = 1.0;
};

template <int D>
class Sy11Curvature : public Equation<D> {
 public:
  explicit Sy11Curvature(const Params& p) : corrected_(p.flag("morris_correction")), extend_(p.flag("extend")) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "sy11_curvature";
    i.doc = "Number-density curvature kappa_a = sum_b 2/(psi_a + psi_b) (n_hat_a - n_hat_b) . grad_a W_ab (= -div n_hat, "
            "positive for a drop of colour 1). morris_correction: the sum runs over min(N_a,N_b) = 1 only and is divided "
            "by f_a = sum_b min(N_a,N_b) 2/(psi_a + psi_b) W_ab (kappa = 0 where N_a = 0, unless extend). V = 1/psi "
            "from number_density_volume. extend (with morris_correction): the band's tails (N_a = 0, delta_s_a > 0) "
            "take the Shepard mean of their reliable neighbours' kappa; the force reaches them when unit_normal gives "
            "them a normal (tails).";
    i.reference = "[SY11] M. S. Shadloo, M. Yildiz, Int. J. Numer. Meth. Engng 87 (2011) 988-1006, eq. 15; correction: "
                  "J. P. Morris, Int. J. Numer. Meth. Fluids 33 (2000) 333-353, eqs. 22-24 (both as cited by PySPH's "
                  "InterfaceCurvatureFromNumberDensity)";
    i.params = {
        P("morris_correction", ParamType::Boolean, "only reliable normals, normalised by their local number density f_a")
            .def(true),
        extend_curvature_param(),
    };
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {V("n_hat"), S("N"), S("V")};
    if (corrected_ && extend_) u.reads.push_back(S("delta_s"));
    u.writes = {S("kappa")};
    return u;
  }

  void run(const StageContext<D>& ctx) override {
    const Vec<D>* nh = ctx.vector("n_hat");
    const double* N = ctx.scalar("N");
    const double* V = ctx.scalar("V");
    double* kappa = ctx.scalar("kappa");
    const bool corrected = corrected_;
    auto body = [&](Index i) {
      if (corrected && N[i] == 0.0) {
        kappa[i] = 0.0;
        return;
      }
      const Vec<D> na = nh[i];
      const double Va = V[i];
      double k = 0, fa = 0;
      // kappa_a = sum_b min(N_a,N_b) 2/(psi_a + psi_b) (n_hat_a - n_hat_b) . grad_a W_ab / f_a ([SY11] eq. 15; Morris 2000 eqs. 22-24)
      for (const auto q : ctx.neighbours(i)) {
        const double wb = (corrected ? N[q.j] : 1.0) * pair_volume(Va, V[q.j]);
        k += wb * q.f * (na - nh[q.j]).dot(q.rij);
        fa += wb * q.w;
      }
      kappa[i] = corrected ? (fa > 0 ? k / fa : 0.0) : k;
    };
    // The corrected form works on the reliable normals only, a band around the interface.
    if (corrected) for_each_particle_sparse(ctx.n(), body);
    else for_each_particle(ctx.n(), body);
    if (corrected && extend_) extend_curvature(ctx, NumberVolume{V}, N, kappa);
  }

 private:
  bool corrected_;
  bool extend_;
};

template <int D>
class Sy11SurfaceForce : public Equation<D> {
 public:
  explicit Sy11SurfaceForce(const Params& p) : delta_field_(p.str("delta")) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "sy11_surface_force";
    i.doc = "Surface-tension acceleration acc_a += (sigma_a/rho_a) kappa_a delta_a n_hat_a (force per unit volume sigma "
            "kappa delta n_hat; higher pressure inside a drop, as csf_force). delta = ddelta (sy11_dirac_delta, default) "
            "or delta_s (= |n| from unit_normal). sigma_a as in csf_force. Time-step limit 0.25 sqrt(rho_min h^3/(2 pi "
            "sigma_max)).";
    i.reference = "[SY11] M. S. Shadloo, M. Yildiz, Int. J. Numer. Meth. Engng 87 (2011) 988-1006, eqs. 7 and 9 (as cited "
                  "by PySPH's ShadlooYildizSurfaceTensionForce)";
    i.params = {
        P("delta", ParamType::String, "which surface delta: ddelta (from sy11_dirac_delta) or delta_s (from unit_normal)")
            .def("ddelta")
            .choices({"ddelta", "delta_s"}),
    };
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("rho"), S("kappa"), V("n_hat"), S(delta_field_), I("phase")};
    u.accumulates = {V("acc")};
    return u;
  }

  void setup(const SetupContext& s) override { h_ = s.h; }
  bool needs_kernel_values() const override { return false; }

  void run(const StageContext<D>& ctx) override {
    particle_sigma(ctx, sigma_);
    const double* sigma = sigma_.data();
    const double* rho = ctx.scalar("rho");
    const double* kappa = ctx.scalar("kappa");
    const double* delta = ctx.scalar(delta_field_);
    const Vec<D>* nh = ctx.vector("n_hat");
    Vec<D>* acc = ctx.vector("acc");
    // a_a = (sigma/rho_a) kappa_a delta_a n_hat_a ([SY11] eqs. 7, 9)
    for_each_particle(ctx.n(), [&](Index i) { acc[i] += (sigma[i] * kappa[i] * delta[i] / rho[i]) * nh[i]; });
  }

  double dt_limit(const StageContext<D>& ctx) const override {
    return capillary_dt_limit(*ctx.phases, smoothing_length(h_, ctx.h));
  }

 private:
  std::string delta_field_;
  double h_ = 0;
  std::vector<double> sigma_;
};

}  // namespace
MENISCUS_REGISTER_EQUATION(Sy11ColourGradient);
MENISCUS_REGISTER_EQUATION(Sy11DiracDelta);
MENISCUS_REGISTER_EQUATION(Sy11Curvature);
MENISCUS_REGISTER_EQUATION(Sy11SurfaceForce);
}  // namespace meniscus::st
