// Linear damping, acc_a += -gamma v_a, that also fetches rho without declaring it in fields(): the
// loader's dataflow check cannot see the read; the field check (Debug builds, MENISCUS_CHECK_FIELDS=1)
// must. tests/field_check.sh runs it.
#include <meniscus/registry.hpp>

namespace {

template <int D>
class UndeclaredRead : public meniscus::Equation<D> {
 public:
  explicit UndeclaredRead(const meniscus::Params& p) : gamma_(p.num("gamma")) {}

  static meniscus::PluginInfo info() {
    return {meniscus::PluginKind::Equation, "undeclared_read", "Linear damping that reads rho without declaring it (a test).",
            "tests/field_check.sh", {meniscus::P("gamma", meniscus::ParamType::Number, "damping rate").unit("1/s").min(0).def(1.0)}};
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
    const double* rho = ctx.scalar("rho");  // not declared
    meniscus::Vec<D>* acc = ctx.vector("acc");
    meniscus::for_each_particle(ctx.n(), [&](meniscus::Index i) { acc[i] -= gamma_ * (rho[i] / rho[i]) * v[i]; });
  }

 private:
  double gamma_;
};
MENISCUS_REGISTER_EQUATION(UndeclaredRead);

}  // namespace

MENISCUS_PLUGIN_ENTRY()
