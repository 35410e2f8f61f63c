// Surface tension without the delta-function singularity: F_s = sigma kappa grad c is split into
// grad(sigma kappa c) (absorbed into a modified pressure) and the remainder -sigma c grad kappa.
#include <meniscus/surface_tension.hpp>

namespace meniscus::st {
namespace {

// Which colour the split uses: the identity sigma kappa grad c = grad(sigma kappa c) - sigma c grad kappa holds for
// any colour field, and it reproduces the CSF force of the scheme's normals only with the colour they come from.
inline ParamSpec colour_param() {
  return P("colour", ParamType::String,
           "c (the particle colour, as the reference writes it) or c_smooth (the smoothed colour of smoothed_colour, "
           "whose gradient the csf normals are): with c, a particle of the other fluid in the band keeps its "
           "unreduced pressure among reduced neighbours")
      .def("c")
      .choices({"c", "c_smooth"});
}

template <int D>
class SingularityPressure : public Equation<D> {
 public:
  explicit SingularityPressure(const Params& p) : colour_(p.str("colour")) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "singularity_pressure";
    i.doc = "Modified pressure p_star_a = p_a - sigma_a kappa_a c_a/[c], written to its own field p_star (p keeps "
            "the thermodynamic pressure, which metrics read); use it with pressure_gradient {\"pressure\": \"p_star\"} in a "
            "later stage. kappa is the curvature equation's: 0 where the normal is not reliable (N_a = 0) unless that "
            "equation extends it to the band's tails. With singularity_force this replaces the CSF force: sigma kappa "
            "grad c = grad(sigma kappa c) - sigma c grad kappa.";
    i.reference = "Reference doc (Kurapati 2017), 'Removing the Singularity' (p* = p - sigma kappa c, [c] = 1)";
    i.params = {colour_param()};
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("p"), S("kappa"), S(colour_), I("phase")};
    u.writes = {S("p_star")};
    return u;
  }

  void setup(const SetupContext& s) override { inv_jump_ = 1.0 / colour_jump(*s.phases); }
  bool needs_kernel_values() const override { return false; }

  void run(const StageContext<D>& ctx) override {
    particle_sigma(ctx, sigma_);
    const double* sigma = sigma_.data();
    const double* kappa = ctx.scalar("kappa");
    const double* c = ctx.scalar(colour_);
    const double* p = ctx.scalar("p");
    double* p_star = ctx.scalar("p_star");
    const double inv_jump = inv_jump_;
    // p*_a = p_a - sigma kappa_a c_a (reference doc, "Removing the Singularity")
    for_each_particle(ctx.n(), [&](Index i) { p_star[i] = p[i] - sigma[i] * kappa[i] * c[i] * inv_jump; });
  }

 private:
  std::string colour_;
  double inv_jump_ = 1.0;
  std::vector<double> sigma_;
};

template <int D>
class SingularityForce : public Equation<D> {
 public:
  explicit SingularityForce(const Params& p) : number_(number_weights(p)), colour_(p.str("colour")) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "singularity_force";
    i.doc = "Remainder of the split CSF force: acc_a += -(sigma_a/rho_a) (c_a/[c]) (grad kappa)_a with the SPH gradient "
            "(grad kappa)_a = sum_b w_b (kappa_b - kappa_a) grad_a W_ab (w_b = m_b/rho_b or V_b; kappa as in "
            "singularity_pressure). Use with singularity_pressure, which moves grad(sigma kappa c) into the pressure. Time-step "
            "limit 0.25 sqrt(rho_min h^3/(2 pi sigma_max)).";
    i.reference = "Reference doc (Kurapati 2017), 'Removing the Singularity' (F*_s = -sigma c grad kappa)";
    i.params = {volume_weights_param(), colour_param()};
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("rho"), S("kappa"), S(colour_), I("phase")};
    add_volume_reads(u, number_);
    u.accumulates = {V("acc")};
    return u;
  }

  void setup(const SetupContext& s) override {
    h_ = s.h;
    inv_jump_ = 1.0 / colour_jump(*s.phases);
  }

  void run(const StageContext<D>& ctx) override {
    particle_sigma(ctx, sigma_);
    const double* sigma = sigma_.data();
    const double* rho = ctx.scalar("rho");
    const double* kappa = ctx.scalar("kappa");
    const double* c = ctx.scalar(colour_);
    Vec<D>* acc = ctx.vector("acc");
    const double inv_jump = inv_jump_;
    with_volumes(ctx, number_, [&](const auto vol) {
      for_each_particle(ctx.n(), [&](Index i) {
        const double ka = kappa[i];
        Vec<D> g = Vec<D>::Zero();
        // (grad kappa)_a = sum_b m_b/rho_b (kappa_b - kappa_a) grad_a W_ab; a_a = -(sigma/rho_a) c_a grad kappa
        // (reference doc, "Removing the Singularity")
        for (const auto q : ctx.neighbours(i)) g += (vol[q.j] * (kappa[q.j] - ka) * q.f) * q.rij;
        acc[i] -= (sigma[i] * c[i] * inv_jump / rho[i]) * g;
      });
    });
  }

  double dt_limit(const StageContext<D>& ctx) const override {
    return capillary_dt_limit(*ctx.phases, smoothing_length(h_, ctx.h));
  }

 private:
  bool number_;
  std::string colour_;
  double h_ = 0, inv_jump_ = 1.0;
  std::vector<double> sigma_;
};

}  // namespace
MENISCUS_REGISTER_EQUATION(SingularityPressure);
MENISCUS_REGISTER_EQUATION(SingularityForce);
}  // namespace meniscus::st
