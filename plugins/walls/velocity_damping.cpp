// Linear velocity damping during an initial settling period (relaxing a column to hydrostatic rest).
#include <meniscus/registry.hpp>

namespace meniscus::walls {
namespace {

template <int D>
class VelocityDamping : public Equation<D> {
 public:
  explicit VelocityDamping(const Params& p) : gamma_(p.num("gamma")), t_end_(p.num("t_end")) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "velocity_damping";
    i.doc = "Settling aid, not physics: acc_a += -gamma v_a while t < t_end, nothing afterwards. It removes the "
            "acoustic oscillation of a fluid started from rest at rho0 under gravity (decay rate about gamma/2 for "
            "modes slower than gamma), so a hydrostatic state is reached in a few 1/gamma. gamma = 0 disables it. "
            "Time-step limit 0.5/gamma while active (explicit damping is stable for gamma dt < 2).";
    i.reference = "No paper: a common WCSPH device for settling an initial state (a numerical relaxation, "
                  "switched off before anything is measured); docs/scenes.md, hydrostatic_tank";
    i.params = {
        P("gamma", ParamType::Number, "damping rate").unit("1/s").min(0).def(0.0),
        P("t_end", ParamType::Number, "damping acts while t < t_end").unit("s").min(0).def(0.0),
    };
    return i;
  }
  FieldUse fields() const override {
    FieldUse u;
    u.reads = {V("v")};
    u.accumulates = {V("acc")};
    return u;
  }
  bool needs_kernel_values() const override { return false; }
  void run(const StageContext<D>& ctx) override {
    if (!(gamma_ > 0) || ctx.t >= t_end_) return;
    const Vec<D>* v = ctx.vector("v");
    Vec<D>* acc = ctx.vector("acc");
    const double gm = gamma_;
    // a_a = -gamma v_a
    for_each_particle(ctx.n(), [&](Index i) { acc[i] -= gm * v[i]; });
  }
  double dt_limit(const StageContext<D>& ctx) const override {
    return gamma_ > 0 && ctx.t < t_end_ ? 0.5 / gamma_ : kInf;
  }

 private:
  double gamma_, t_end_;
};

}  // namespace
MENISCUS_REGISTER_EQUATION(VelocityDamping);
}  // namespace meniscus::walls
