// Colour function of the phases and its kernel-smoothed version.
#include <meniscus/surface_tension.hpp>

namespace meniscus::st {
namespace {

template <int D>
class Colour : public Equation<D> {
 public:
  explicit Colour(const Params&) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "colour";
    i.doc = "Sets the colour c_a = colour[phase_a] from the phase table (scene fluids' \"colour\", default 0 for the "
            "first fluid and 1 for the others). The colour marks the phases for the interface normal n = grad c / [c].";
    i.reference = "Reference doc (Kurapati 2017), 'Physical Foundations of Multiphase Flows' and 'Continuum Surface Force "
                  "Method'; J. P. Morris, Int. J. Numer. Meth. Fluids 33 (2000) 333-353, sec. 3";
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {I("phase")};
    u.writes = {S("c")};
    return u;
  }

  bool needs_kernel_values() const override { return false; }

  void run(const StageContext<D>& ctx) override {
    const int* phase = ctx.integer("phase");
    const double* colour = ctx.phases->colour.data();
    double* c = ctx.scalar("c");
    // c_a = colour of a's phase (reference doc, "Physical Foundations of Multiphase Flows")
    for_each_particle(ctx.n(), [&](Index i) { c[i] = colour[phase[i]]; });
  }
};

template <int D>
class SmoothedColour : public Equation<D> {
 public:
  explicit SmoothedColour(const Params& p) : number_(number_weights(p)) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "smoothed_colour";
    i.doc = "Kernel-smoothed colour c_smooth_a = sum_b w_b c_b W_ab with w_b = m_b/rho_b (or V_b, see volume_weights). "
            "Normals from the smoothed colour are smoother than from the sharp one (interface_normal form smoothed_*).";
    i.reference = "Reference doc (Kurapati 2017), 'Surface Tension: Calculating the Interfacial curvature'; J. P. Morris, "
                  "Int. J. Numer. Meth. Fluids 33 (2000) 333-353 (eq. 17 as cited by PySPH's SmoothedColor)";
    i.params = {volume_weights_param()};
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("c")};
    add_volume_reads(u, number_);
    u.writes = {S("c_smooth")};
    return u;
  }

  void run(const StageContext<D>& ctx) override {
    const double* c = ctx.scalar("c");
    double* cs = ctx.scalar("c_smooth");
    with_volumes(ctx, number_, [&](const auto vol) {
      for_each_particle(ctx.n(), [&](Index i) {
        double s = 0;
        // c_a = sum_b m_b/rho_b c_b W_ab (reference doc, "Calculating the Interfacial curvature"; Morris 2000 eq. 17)
        for (const auto q : ctx.neighbours(i)) s += vol[q.j] * c[q.j] * q.w;
        cs[i] = s;
      });
    });
  }

 private:
  bool number_;
};

}  // namespace
MENISCUS_REGISTER_EQUATION(Colour);
MENISCUS_REGISTER_EQUATION(SmoothedColour);
}  // namespace meniscus::st
