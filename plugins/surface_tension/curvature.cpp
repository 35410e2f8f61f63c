// Interface curvature kappa = -div n_hat from the unit normals, in the three forms of the
// reference doc (simple sum, difference, and Morris' corrected form over reliable normals).
#include <meniscus/surface_tension.hpp>

namespace meniscus::st {
namespace {

enum class CurvatureForm { Sum, Difference, Corrected };

CurvatureForm curvature_form(const std::string& s) {
  if (s == "sum") return CurvatureForm::Sum;
  if (s == "difference") return CurvatureForm::Difference;
  return CurvatureForm::Corrected;
}

template <int D>
class InterfaceCurvature : public Equation<D> {
 public:
  explicit InterfaceCurvature(const Params& p)
      : form_(curvature_form(p.str("form"))), number_(number_weights(p)), extend_(p.flag("extend")) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "interface_curvature";
    i.doc = "Curvature kappa_a = -(div n_hat)_a, SIGN: positive for a drop of colour 1 in colour 0 (1/R in 2D, 2/R in "
            "3D). form = sum: kappa_a = -sum_b w_b n_hat_b . grad_a W_ab; difference: kappa_a = -sum_b w_b (n_hat_b - "
            "n_hat_a) . grad_a W_ab; corrected: kappa_a = -sum_b min(N_a,N_b) w_b (n_hat_b - n_hat_a) . grad_a W_ab / f_a "
            "with f_a = sum_b min(N_a,N_b) w_b W_ab (only reliable normals; kappa_a = 0 where N_a = 0 or f_a = 0). "
            "w_b = m_b/rho_b or V_b (volume_weights). A larger h_factor smooths the curvature. extend (corrected form "
            "only): the tails of the band (N_a = 0, delta_s_a > 0) take the Shepard mean of their reliable neighbours' "
            "kappa, so the force sigma kappa n keeps the whole of grad c.";
    i.reference = "Reference doc (Kurapati 2017), 'Surface Tension: Calculating the Interfacial curvature' (its kappa = "
                  "div n_hat has the opposite sign; the force a = -(sigma/rho)(div n_hat) n is the same); J. P. Morris, "
                  "Int. J. Numer. Meth. Fluids 33 (2000) 333-353, eqs. 22-24 (corrected form, as cited by PySPH); "
                  "J. U. Brackbill, D. B. Kothe, C. Zemach, J. Comput. Phys. 100 (1992) 335-354 (kappa = -div n_hat)";
    i.params = {
        P("form", ParamType::String, "sum | difference | corrected (see doc)")
            .def("corrected")
            .choices({"sum", "difference", "corrected"}),
        volume_weights_param(),
        extend_curvature_param(),
    };
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {V("n_hat")};
    if (form_ == CurvatureForm::Corrected) u.reads.push_back(S("N"));
    if (form_ == CurvatureForm::Corrected && extend_) u.reads.push_back(S("delta_s"));
    add_volume_reads(u, number_);
    u.writes = {S("kappa")};
    return u;
  }

  void run(const StageContext<D>& ctx) override {
    const Vec<D>* nh = ctx.vector("n_hat");
    const double* N = form_ == CurvatureForm::Corrected ? ctx.scalar("N") : nullptr;
    double* kappa = ctx.scalar("kappa");
    with_volumes(ctx, number_, [&](const auto vol) {
      switch (form_) {
        case CurvatureForm::Sum: simple<false>(ctx, vol, nh, kappa); break;
        case CurvatureForm::Difference: simple<true>(ctx, vol, nh, kappa); break;
        case CurvatureForm::Corrected:
          corrected(ctx, vol, nh, N, kappa);
          if (extend_) extend_curvature(ctx, vol, N, kappa);
          break;
      }
    });
  }

 private:
  template <bool kDifference, class Vol>
  void simple(const StageContext<D>& ctx, const Vol vol, const Vec<D>* nh, double* kappa) const {
    for_each_particle(ctx.n(), [&](Index i) {
      const Vec<D> na = kDifference ? nh[i] : Vec<D>::Zero();
      double div = 0;
      // div n_hat_a = sum_b m_b/rho_b (n_hat_b - n_hat_a) . grad_a W_ab (difference) or sum_b m_b/rho_b n_hat_b . grad_a W_ab
      // (reference doc, "Calculating the Interfacial curvature")
      for (const auto q : ctx.neighbours(i)) div += vol[q.j] * q.f * (nh[q.j] - na).dot(q.rij);
      kappa[i] = -div;
    });
  }

  template <class Vol>
  void corrected(const StageContext<D>& ctx, const Vol vol, const Vec<D>* nh, const double* N, double* kappa) const {
    for_each_particle_sparse(ctx.n(), [&](Index i) {
      if (N[i] == 0.0) {
        kappa[i] = 0.0;
        return;
      }
      const Vec<D> na = nh[i];
      double div = 0, fa = 0;
      // div n_hat_a = sum_b min(N_a,N_b) m_b/rho_b (n_hat_b - n_hat_a) . grad_a W_ab / f_a,
      // f_a = sum_b min(N_a,N_b) m_b/rho_b W_ab (reference doc, "Calculating the Interfacial curvature"; Morris 2000 eqs. 22-24)
      for (const auto q : ctx.neighbours(i)) {
        const double wb = N[q.j] * vol[q.j];  // N_a = 1 here, so min(N_a, N_b) = N_b
        div += wb * q.f * (nh[q.j] - na).dot(q.rij);
        fa += wb * q.w;
      }
      kappa[i] = fa > 0 ? -div / fa : 0.0;
    });
  }

  CurvatureForm form_;
  bool number_;
  bool extend_;
};

}  // namespace
MENISCUS_REGISTER_EQUATION(InterfaceCurvature);
}  // namespace meniscus::st
