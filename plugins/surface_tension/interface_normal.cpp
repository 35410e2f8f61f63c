// Interface normal n = grad c / [c] in the forms of the reference doc, and its reliability test,
// unit normal and surface delta.
#include <meniscus/surface_tension.hpp>

namespace meniscus::st {
namespace {

enum class NormalForm { Sum, SmoothedSum, Difference, SmoothedDifference };

NormalForm normal_form(const std::string& s) {
  if (s == "sum") return NormalForm::Sum;
  if (s == "smoothed_sum") return NormalForm::SmoothedSum;
  if (s == "smoothed_difference") return NormalForm::SmoothedDifference;
  return NormalForm::Difference;
}

template <int D>
class InterfaceNormal : public Equation<D> {
 public:
  explicit InterfaceNormal(const Params& p) : form_(normal_form(p.str("form"))), number_(number_weights(p)) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "interface_normal";
    i.doc = "Interface normal n_a = (grad c)_a / [c] ([c] = largest minus smallest phase colour, 1 for colours 0/1), "
            "pointing from colour 0 into colour 1. form = sum: n_a = sum_b w_b c_b grad_a W_ab; smoothed_sum: the same "
            "with c_smooth (from smoothed_colour); difference: n_a = sum_b w_b (c_b - c_a) grad_a W_ab, exact for "
            "constant c on any particle set; smoothed_difference: the difference form on c_smooth. w_b = m_b/rho_b or "
            "V_b (volume_weights). Writes the vector n; unit_normal turns it into N, n_hat and delta_s.";
    i.reference = "Reference doc (Kurapati 2017), 'Surface Tension: Calculating the Interfacial curvature' (the three "
                  "normal estimates); J. P. Morris, Int. J. Numer. Meth. Fluids 33 (2000) 333-353 (difference form, "
                  "eq. 17 as cited by PySPH's MorrisColorGradient)";
    i.params = {
        P("form", ParamType::String, "which SPH estimate of grad c (see doc)")
            .def("difference")
            .choices({"sum", "smoothed_sum", "difference", "smoothed_difference"}),
        volume_weights_param(),
    };
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    const bool smoothed = form_ == NormalForm::SmoothedSum || form_ == NormalForm::SmoothedDifference;
    u.reads = {smoothed ? S("c_smooth") : S("c")};
    add_volume_reads(u, number_);
    u.writes = {V("n")};
    return u;
  }

  void setup(const SetupContext& s) override { inv_jump_ = 1.0 / colour_jump(*s.phases); }

  void run(const StageContext<D>& ctx) override {
    const bool smoothed = form_ == NormalForm::SmoothedSum || form_ == NormalForm::SmoothedDifference;
    const bool difference = form_ == NormalForm::Difference || form_ == NormalForm::SmoothedDifference;
    const double* c = ctx.scalar(smoothed ? "c_smooth" : "c");
    Vec<D>* n = ctx.vector("n");
    with_volumes(ctx, number_, [&](const auto vol) {
      if (difference) gradient<true>(ctx, vol, c, n);
      else gradient<false>(ctx, vol, c, n);
    });
  }

 private:
  template <bool kDifference, class Vol>
  void gradient(const StageContext<D>& ctx, const Vol vol, const double* c, Vec<D>* n) const {
    const double inv_jump = inv_jump_;
    for_each_particle(ctx.n(), [&](Index i) {
      const double ca = kDifference ? c[i] : 0.0;
      Vec<D> g = Vec<D>::Zero();
      // n_a = sum_b m_b/rho_b (c_b - c_a) grad_a W_ab (difference) or sum_b m_b/rho_b c_b grad_a W_ab (sum)
      // (reference doc, "Calculating the Interfacial curvature"; Morris 2000 eq. 17)
      for (const auto q : ctx.neighbours(i)) g += (vol[q.j] * (c[q.j] - ca) * q.f) * q.rij;
      n[i] = inv_jump * g;
    });
  }

  NormalForm form_;
  bool number_;
  double inv_jump_ = 1.0;
};

template <int D>
class UnitNormal : public Equation<D> {
 public:
  explicit UnitNormal(const Params& p) : epsilon_h_(p.num("epsilon_h")), tails_(p.flag("tails")) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "unit_normal";
    i.doc = "Reliability, unit normal and surface delta from the normal n: N_a = 1 if |n_a| > epsilon else 0 with "
            "epsilon = epsilon_h / h (h: this equation's smoothing length); n_hat_a = n_a/|n_a| where N_a = 1, else 0; "
            "delta_s_a = |n_a| (every particle). Far from the interface n is small and of random direction, so only "
            "reliable normals (N = 1) enter the curvature. tails: n_hat_a = n_a/|n_a| wherever |n_a| > 0 (N still "
            "marks the reliable ones), for the forces that reach the band's tails (sy11_surface_force with an extended "
            "curvature, tensor_surface_force with reliable_only false).";
    i.reference = "Reference doc (Kurapati 2017), 'Surface Tension' (reliable normals, epsilon = 0.01/h) and 'Continuum "
                  "Surface Force Method' (delta_s = |n|); J. P. Morris, Int. J. Numer. Meth. Fluids 33 (2000) 333-353 "
                  "(eqs. 19-20 as cited by PySPH)";
    i.params = {
        P("epsilon_h", ParamType::Number, "reliability threshold times h: a normal is reliable when |n| > epsilon_h / h")
            .def(0.01)
            .min(0),
        P("tails", ParamType::Boolean, "a unit normal also where |n| <= epsilon (N = 0), for forces that use the whole band")
            .def(false),
    };
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {V("n")};
    u.writes = {S("N"), V("n_hat"), S("delta_s")};
    return u;
  }

  void setup(const SetupContext& s) override { h_ = s.h; }
  bool needs_kernel_values() const override { return false; }

  void run(const StageContext<D>& ctx) override {
    const double eps = epsilon_h_ / smoothing_length(h_, ctx.h);
    const Vec<D>* n = ctx.vector("n");
    double* N = ctx.scalar("N");
    Vec<D>* nh = ctx.vector("n_hat");
    double* delta = ctx.scalar("delta_s");
    const bool tails = tails_;
    // N_a = [|n_a| > eps], n_hat_a = N_a n_a/|n_a|, delta_s = |n_a| (reference doc, "Surface Tension"; Morris 2000 eqs. 19-20)
    for_each_particle(ctx.n(), [&](Index i) {
      const double len = n[i].norm();
      const bool reliable = len > eps;
      N[i] = reliable ? 1.0 : 0.0;
      nh[i] = reliable || (tails && len > 0) ? Vec<D>(n[i] / len) : Vec<D>::Zero();
      delta[i] = len;
    });
  }

 private:
  double epsilon_h_;
  bool tails_;
  double h_ = 0;
};

}  // namespace
MENISCUS_REGISTER_EQUATION(InterfaceNormal);
MENISCUS_REGISTER_EQUATION(UnitNormal);
}  // namespace meniscus::st
