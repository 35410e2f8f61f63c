// A toy equation plugin: linear damping a_i += -gamma v_i, so every speed decays as exp(-gamma t).
// It includes only Meniscus's public headers and registers itself when the library is loaded.
#include <meniscus/registry.hpp>

namespace {

template <int D>
class LinearDamping : public meniscus::Equation<D> {
 public:
  explicit LinearDamping(const meniscus::Params& p) : gamma_(p.num("gamma")) {}

  static meniscus::PluginInfo info() {
    return {meniscus::PluginKind::Equation, "linear_damping",
            "Linear damping: acc_a += -gamma v_a (a toy plugin: speeds decay as exp(-gamma t)).",
            "docs/writing-a-plugin.md",
            {meniscus::P("gamma", meniscus::ParamType::Number, "damping rate").unit("1/s").min(0).def(1.0)}};
  }

  meniscus::FieldUse fields() const override {
    meniscus::FieldUse u;
    u.reads = {meniscus::V("v")};
    u.accumulates = {meniscus::V("acc")};
    return u;
  }
  bool needs_kernel_values() const override { return false; }

  void run(const meniscus::StageContext<D>& ctx) override {
    const meniscus::Vec<D>* v = ctx.vector("v");
    meniscus::Vec<D>* acc = ctx.vector("acc");
    // a_i = -gamma v_i
    meniscus::for_each_particle(ctx.n(), [&](meniscus::Index i) { acc[i] -= gamma_ * v[i]; });
  }

  double dt_limit(const meniscus::StageContext<D>&) const override { return gamma_ > 0 ? 0.01 / gamma_ : meniscus::kInf; }

 private:
  double gamma_;
};
MENISCUS_REGISTER_EQUATION(LinearDamping);

}  // namespace

MENISCUS_PLUGIN_ENTRY()
