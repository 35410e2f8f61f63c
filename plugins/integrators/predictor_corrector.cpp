// Monaghan's predictor-corrector (midpoint) scheme with one rate evaluation per step:
// predict y_{n+1/2} = y_n + dt/2 f, evaluate f_{n+1/2}, correct y_{n+1} = y_n + dt f_{n+1/2}.
#include "integrate_common.hpp"

#include <meniscus/registry.hpp>

namespace meniscus {
namespace {

template <int D>
class PredictorCorrector : public Integrator<D> {
 public:
  explicit PredictorCorrector(const Params&) {}
  static PluginInfo info() {
    return {PluginKind::Integrator, "predictor_corrector",
            "Midpoint predictor-corrector: y_half = y_n + dt/2 f(previous), evaluate f(y_half), y_{n+1} = y_n + dt f(y_half). "
            "One rate evaluation per step; positions use the predicted velocity. Stores a start-of-step copy of every integrated field.",
            "Monaghan 1989 (J. Comput. Phys. 82:1), as in PySPH's PECIntegrator", {}};
  }
  std::vector<FieldRef> fields(const std::vector<IntegratedPair>& pairs) const override {
    std::vector<FieldRef> out;
    for (auto& p : pairs) out.push_back({p.state + "_start", p.kind});
    return out;
  }
  void step(const IntegratorContext<D>& ctx, double dt) override {
    for (auto& p : ctx.integrated()) integrate::save(ctx, p, "_start");
    // Pairs are ordered x first: x is predicted with v_n before v moves.
    for (auto& p : ctx.integrated()) integrate::axpy(ctx, p, "_start", 0.5 * dt);
    ctx.evaluate();
    for (auto& p : ctx.integrated()) integrate::axpy(ctx, p, "_start", dt);
    ctx.wrap_positions();
  }
};
MENISCUS_REGISTER_INTEGRATOR(PredictorCorrector);

}  // namespace
}  // namespace meniscus
