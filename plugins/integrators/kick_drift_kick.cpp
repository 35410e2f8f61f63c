// Kick-drift-kick (velocity Verlet): symplectic for conservative forces, one evaluation per step,
// no extra storage.
#include "integrate_common.hpp"

#include <meniscus/registry.hpp>

namespace meniscus {
namespace {

template <int D>
class KickDriftKick : public Integrator<D> {
 public:
  explicit KickDriftKick(const Params&) {}
  static PluginInfo info() {
    return {PluginKind::Integrator, "kick_drift_kick",
            "Velocity Verlet: v += dt/2 a; x += dt v (or dx_dt); evaluate; v += dt/2 a. Density and energy rates are kicked "
            "like velocities; a position rate dx_dt = v + dv (transport velocity, XSPH) is kicked with v. One rate evaluation per step, no stored copies.",
            "Verlet 1967; Swope et al. 1982 (J. Chem. Phys. 76:637)", {}};
  }
  void step(const IntegratorContext<D>& ctx, double dt) override {
    kick(ctx, 0.5 * dt);
    for (auto& p : ctx.integrated())
      if (p.state == "x") integrate::axpy(ctx, p, "", dt);
    ctx.evaluate();
    kick(ctx, 0.5 * dt);
    ctx.wrap_positions();
  }

 private:
  // A position rate other than v (transport velocity, XSPH) was evaluated as v + dv with the v of
  // that moment; it gets the same kicks as v so that the drift uses v^{n+1/2} + dv, not a stale v.
  static void kick(const IntegratorContext<D>& ctx, double c) {
    const IntegratedPair* xp = nullptr;
    const IntegratedPair* vp = nullptr;
    for (auto& p : ctx.integrated()) {
      if (p.state == "x") xp = &p;
      if (p.state == "v") vp = &p;
    }
    if (xp && vp && xp->rate != "v") integrate::axpy(ctx, {xp->rate, vp->rate, FieldKind::Vector}, "", c);
    for (auto& p : ctx.integrated())
      if (p.state != "x") integrate::axpy(ctx, p, "", c);
  }
};
MENISCUS_REGISTER_INTEGRATOR(KickDriftKick);

}  // namespace
}  // namespace meniscus
