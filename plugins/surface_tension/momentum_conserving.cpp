// Momentum-conserving surface tension: the divergence of the capillary stress tensor
// S = delta_s (I - n_hat n_hat), with the optional shift S* = S - I max(delta_s).
#include <meniscus/surface_tension.hpp>

namespace meniscus::st {
namespace {

// Reduction: the largest surface delta, for the shifted tensor.
template <int D>
class MaxDeltaS : public Equation<D> {
 public:
  explicit MaxDeltaS(const Params&) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "max_delta_s";
    i.doc = "Reduction: publishes the global max_delta_s = max_a delta_s_a (delta_s = |n| from unit_normal), used by "
            "tensor_surface_force with shift_by_max_delta. Must run in a stage before the force.";
    i.reference = "Reference doc (Kurapati 2017), 'Momentum Conserving Form' (S* = S - I max(delta_s))";
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("delta_s")};
    u.global_writes = {"max_delta_s"};
    return u;
  }

  bool needs_kernel_values() const override { return false; }

  void run(const StageContext<D>& ctx) override {
    const double* delta = ctx.scalar("delta_s");
    const Index n = ctx.n();
    double dmax = 0;
    // max(delta_s) over all particles (reference doc, "Momentum Conserving Form"); a max reduction is thread-count independent
#pragma omp parallel for schedule(static) reduction(max : dmax)
    for (Index i = 0; i < n; ++i) dmax = std::max(dmax, delta[i]);
    ctx.global("max_delta_s") = dmax;
  }
};

template <int D>
class TensorSurfaceForce : public Equation<D> {
 public:
  explicit TensorSurfaceForce(const Params& p)
      : shift_(p.flag("shift_by_max_delta")), number_(number_weights(p)), reliable_only_(p.flag("reliable_only")) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "tensor_surface_force";
    i.doc = "Momentum-conserving surface tension as the divergence of the stress S = delta_s (I - n_hat n_hat) (delta_s = "
            "|n|, reliable normals only: S_a = 0 where N_a = 0): acc_a += (1/m_a) sum_b V_a V_b (sigma_a S_a + sigma_b "
            "S_b) . grad_a W_ab with V = m/rho, i.e. sum_b m_b (S_a + S_b)/(rho_a rho_b) . grad_a W_ab for constant "
            "sigma (volume_weights = number_density: V = 1/sum W). Continuum limit (1/rho) div(sigma S) = (sigma/rho) kappa "
            "grad c, the same force and sign as csf_force (higher pressure inside a drop). The pair force is "
            "antisymmetric, so total momentum is conserved to round-off. shift_by_max_delta: S* = S - I max(delta_s) "
            "(global max_delta_s from the max_delta_s equation in an earlier stage), which adds an isotropic compression "
            "sigma max(delta_s) and removes the tensile (attractive) part that can make the plain form unstable. "
            "Time-step limit 0.25 sqrt(rho_min h^3/(2 pi sigma_max)).";
    i.reference = "Reference doc (Kurapati 2017), 'Momentum Conserving Form'; B. Lafaurie et al., J. Comput. Phys. 113 "
                  "(1994) 134-147 (kappa n delta_s = div[(I - n_hat n_hat) delta_s]); J. P. Morris, Int. J. Numer. Meth. "
                  "Fluids 33 (2000) 333-353, sec. 4";
    i.params = {
        P("shift_by_max_delta", ParamType::Boolean,
          "use S* = S - I max(delta_s) (needs the global max_delta_s from an earlier stage)")
            .def(false),
        P("reliable_only", ParamType::Boolean,
          "true: S = N delta_s (I - n_hat n_hat), the reliable normals only; false: every particle with a unit normal "
          "(unit_normal's tails), so that the band's tails, about 0.5% of the jump with epsilon_h = 0.01, carry stress too")
            .def(true),
        volume_weights_param(),
    };
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("m"), S("rho"), S("N"), V("n_hat"), S("delta_s"), I("phase")};
    if (number_) u.reads.push_back(S("V"));
    if (shift_) u.global_reads = {"max_delta_s"};
    u.accumulates = {V("acc")};
    return u;
  }

  void setup(const SetupContext& s) override { h_ = s.h; }

  void run(const StageContext<D>& ctx) override {
    particle_sigma(ctx, sigma_);
    const double* sigma = sigma_.data();
    const double* m = ctx.scalar("m");
    const double* N = ctx.scalar("N");
    const Vec<D>* nh = ctx.vector("n_hat");
    const double* delta = ctx.scalar("delta_s");
    Vec<D>* acc = ctx.vector("acc");
    const double dmax = shift_ ? ctx.global("max_delta_s") : 0.0;
    // The stress's weight: N_a (reliable normals only) or 1 wherever a unit normal exists (the tails too).
    const bool reliable_only = reliable_only_;
    const auto weight = [&](Index a) { return reliable_only ? N[a] : (nh[a].squaredNorm() > 0 ? 1.0 : 0.0); };
    with_volumes(ctx, number_, [&](const auto vol) {
      for_each_particle(ctx.n(), [&](Index i) {
        // sigma_a S*_a . g = sigma_a (N_a delta_a (g - n_a (n_a . g)) - dmax g), S*_a = N_a delta_a (I - n_a n_a) - dmax I
        const double sa = sigma[i] * weight(i) * delta[i], ta = sigma[i] * dmax;
        const Vec<D> na = nh[i];
        Vec<D> a = Vec<D>::Zero();
        // acc_a = (1/m_a) sum_b V_a V_b (sigma_a S_a + sigma_b S_b) . grad_a W_ab = sum_b m_b (S_a + S_b)/(rho_a rho_b) . grad_a W_ab
        // (reference doc, "Momentum Conserving Form"); 1/m_a and V_a leave the sum
        for (const auto q : ctx.neighbours(i)) {
          const Index j = q.j;
          const Vec<D> g = q.f * q.rij;
          const double sb = sigma[j] * weight(j) * delta[j], tb = sigma[j] * dmax;
          const Vec<D> sg = sa * (g - na * na.dot(g)) + sb * (g - nh[j] * nh[j].dot(g)) - (ta + tb) * g;
          a += vol[j] * sg;
        }
        acc[i] += (vol[i] / m[i]) * a;
      });
    });
  }

  double dt_limit(const StageContext<D>& ctx) const override {
    return capillary_dt_limit(*ctx.phases, smoothing_length(h_, ctx.h));
  }

 private:
  bool shift_, number_, reliable_only_;
  double h_ = 0;
  std::vector<double> sigma_;
};

}  // namespace
MENISCUS_REGISTER_EQUATION(MaxDeltaS);
MENISCUS_REGISTER_EQUATION(TensorSurfaceForce);
}  // namespace meniscus::st
