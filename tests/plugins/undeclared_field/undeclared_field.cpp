// An equation that breaks the field contract on purpose: it declares only that it writes p, and
// fetches rho as well. The loader's dataflow check cannot see that read; the field check (Debug
// builds, or MENISCUS_CHECK_FIELDS=1) must. tests/external_plugin.sh runs it.
#include <meniscus/registry.hpp>

namespace {

template <int D>
class UndeclaredRead : public meniscus::Equation<D> {
 public:
  explicit UndeclaredRead(const meniscus::Params&) {}
  static meniscus::PluginInfo info() {
    return {meniscus::PluginKind::Equation, "undeclared_read", "p = rho, reading rho without declaring it (a test)",
            "tests/external_plugin.sh", {}};
  }
  meniscus::FieldUse fields() const override { return {{}, {meniscus::S("p")}, {}, {}, {}}; }
  bool needs_kernel_values() const override { return false; }
  void run(const meniscus::StageContext<D>& ctx) override {
    double* p = ctx.scalar("p");
    const double* rho = ctx.scalar("rho");
    meniscus::for_each_particle(ctx.n(), [&](meniscus::Index i) { p[i] = rho[i]; });
  }
};
MENISCUS_REGISTER_EQUATION(UndeclaredRead);

}  // namespace

MENISCUS_PLUGIN_ENTRY()
