// Continuum surface force (CSF): the surface tension as a body force concentrated at the interface.
#include <meniscus/surface_tension.hpp>

namespace meniscus::st {
namespace {

template <int D>
class CsfForce : public Equation<D> {
 public:
  explicit CsfForce(const Params&) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "csf_force";
    i.doc = "CSF surface-tension acceleration acc_a += (sigma_a/rho_a) kappa_a n_a [c], i.e. F_s = sigma kappa grad c "
            "per unit volume, with kappa = -div n_hat (positive for a colour-1 drop) from interface_curvature (or "
            "adami_curvature) and the unnormalised normal n = grad c/[c] from interface_normal. This is the reference "
            "doc's a_s = -(sigma/rho)(div n_hat) n; the pressure inside a drop ends up higher by sigma kappa. sigma_a: "
            "sigma_of(0,1) for two phases; with more phases, sigma between a's phase and that of its nearest neighbour "
            "of another phase. Not momentum conserving. Time-step limit 0.25 sqrt(rho_min h^3/(2 pi sigma_max)).";
    i.reference = "Reference doc (Kurapati 2017), 'Surface Tension' (surface tension force) and 'Continuum Surface Force "
                  "Method'; J. U. Brackbill, D. B. Kothe, C. Zemach, J. Comput. Phys. 100 (1992) 335-354; J. P. Morris, "
                  "Int. J. Numer. Meth. Fluids 33 (2000) 333-353 (eq. 25 as cited by PySPH's CSFSurfaceTensionForce)";
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("rho"), S("kappa"), V("n"), I("phase")};
    u.accumulates = {V("acc")};
    return u;
  }

  void setup(const SetupContext& s) override {
    h_ = s.h;
    jump_ = colour_jump(*s.phases);
  }
  bool needs_kernel_values() const override { return false; }

  void run(const StageContext<D>& ctx) override {
    particle_sigma(ctx, sigma_);
    const double* sigma = sigma_.data();
    const double* rho = ctx.scalar("rho");
    const double* kappa = ctx.scalar("kappa");
    const Vec<D>* n = ctx.vector("n");
    Vec<D>* acc = ctx.vector("acc");
    const double jump = jump_;
    // a_a = (sigma/rho_a) kappa_a n_a [c] = -(sigma/rho_a)(div n_hat)_a n_a (reference doc, "Surface Tension"; Morris 2000 eq. 25)
    for_each_particle(ctx.n(), [&](Index i) { acc[i] += (sigma[i] * jump * kappa[i] / rho[i]) * n[i]; });
  }

  double dt_limit(const StageContext<D>& ctx) const override {
    return capillary_dt_limit(*ctx.phases, smoothing_length(h_, ctx.h));
  }

 private:
  double h_ = 0, jump_ = 1.0;
  std::vector<double> sigma_;
};

}  // namespace
MENISCUS_REGISTER_EQUATION(CsfForce);
}  // namespace meniscus::st
