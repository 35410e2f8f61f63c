// A toy surface-tension variant built out of tree: the CSF force with the curvature clipped to
// |kappa| <= kappa_max, a limiter against the curvature spikes of a sparse interface band. It uses the
// installed helpers of <meniscus/surface_tension.hpp> (sigma per particle, colour jump, capillary time
// step), so with kappa_max = 0 (unbounded) it is the built-in csf_force to the last bit.
#include <meniscus/surface_tension.hpp>

#include <algorithm>
#include <vector>

namespace {

template <int D>
class CappedCsfForce : public meniscus::Equation<D> {
 public:
  explicit CappedCsfForce(const meniscus::Params& p)
      : kappa_max_(p.num("kappa_max") > 0 ? p.num("kappa_max") : meniscus::kInf) {}

  static meniscus::PluginInfo info() {
    meniscus::PluginInfo i;
    i.id = "capped_csf_force";
    i.doc = "CSF acceleration acc_a += (sigma_a/rho_a) [c] clip(kappa_a, -kappa_max, kappa_max) n_a (a toy variant of "
            "csf_force, identical to it when kappa_max is 0, unbounded).";
    i.reference = "docs/writing-a-plugin.md; Brackbill, Kothe & Zemach, J. Comput. Phys. 100 (1992) 335";
    i.params = {meniscus::P("kappa_max", meniscus::ParamType::Number, "largest |kappa| the force uses (0: no clip)").unit("1/m").min(0)
                    .def(0.0)};
    return i;
  }

  meniscus::FieldUse fields() const override {
    meniscus::FieldUse u;
    u.reads = {meniscus::S("rho"), meniscus::S("kappa"), meniscus::V("n"), meniscus::I("phase")};
    u.accumulates = {meniscus::V("acc")};
    return u;
  }
  bool needs_kernel_values() const override { return false; }

  void setup(const meniscus::SetupContext& s) override {
    h_ = s.h;
    jump_ = meniscus::st::colour_jump(*s.phases);
  }

  void run(const meniscus::StageContext<D>& ctx) override {
    meniscus::st::particle_sigma(ctx, sigma_);
    const double* sigma = sigma_.data();
    const double* rho = ctx.scalar("rho");
    const double* kappa = ctx.scalar("kappa");
    const meniscus::Vec<D>* n = ctx.vector("n");
    meniscus::Vec<D>* acc = ctx.vector("acc");
    const double jump = jump_, kmax = kappa_max_;
    // a_a = (sigma_a/rho_a) [c] kappa_a n_a with kappa clipped (Brackbill et al. 1992, eq. 41 in the CSF form)
    meniscus::for_each_particle(ctx.n(), [&](meniscus::Index i) {
      acc[i] += (sigma[i] * jump * std::clamp(kappa[i], -kmax, kmax) / rho[i]) * n[i];
    });
  }

  double dt_limit(const meniscus::StageContext<D>& ctx) const override {
    return meniscus::st::capillary_dt_limit(*ctx.phases, meniscus::smoothing_length(h_, ctx.h));
  }

 private:
  double kappa_max_, h_ = 0, jump_ = 1.0;
  std::vector<double> sigma_;
};
MENISCUS_REGISTER_EQUATION(CappedCsfForce);

}  // namespace
