// Phase-wise continuum surface force for any number of phases with a surface tension per pair:
// each phase i carries its own tension sigma_i (sigma_ij = sigma_i + sigma_j, multiphase_csf.hpp),
// its own indicator c_i, normal n_i = grad c_i, unit normal and curvature kappa_i = -div n_hat_i,
// and the force per unit volume is F = sum_i sigma_i kappa_i grad c_i. At an i|j interface
// c_j = 1 - c_i, so n_j = -n_i, kappa_j = -kappa_i and F = (sigma_i + sigma_j) kappa_i grad c_i =
// sigma_ij kappa grad c: the two-phase CSF (csf_force). At a triple line the three phase terms
// balance as Neumann's triangle (F is the first variation of sum_i sigma_i |boundary of i| =
// sum_{i<j} sigma_ij |interface ij|).
//   [K05] J. Kim, J. Comput. Phys. 204 (2005) 784-804 (phase-wise CSF, sigma_i decomposition);
//   [BKZ92] J. U. Brackbill, D. B. Kothe, C. Zemach, J. Comput. Phys. 100 (1992) 335-354 (CSF);
//   [M00] J. P. Morris, Int. J. Numer. Meth. Fluids 33 (2000) 333-353 (SPH normals, reliable
//         normals and the corrected curvature, eqs. 17-25, as in interface_normal / unit_normal /
//         interface_curvature).
//
// One equation, several neighbour passes: the per-phase columns (N_active x particles, N_active the
// phases with sigma_i > 0) live inside the plugin because the core's fields are one value per
// particle and are declared before the phase table is known. They are recomputed from scratch at
// every evaluation (so particle reordering needs nothing), and a scene without this equation
// allocates none of them.
#include "multiphase_csf.hpp"
#include <meniscus/surface_tension.hpp>

#include <string>
#include <vector>

namespace meniscus::st {
namespace {

enum class Indicator { Sharp, Smoothed, Shepard };

Indicator indicator_of(const std::string& s) {
  if (s == "sharp") return Indicator::Sharp;
  if (s == "smoothed") return Indicator::Smoothed;
  return Indicator::Shepard;
}

template <int D>
class MultiphaseCsfForce : public Equation<D> {
 public:
  explicit MultiphaseCsfForce(const Params& p)
      : indicator_(indicator_of(p.str("indicator"))), number_(number_weights(p)), epsilon_h_(p.num("epsilon_h")) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "multiphase_csf_force";
    i.doc =
        "Phase-wise CSF for any number of fluids: acc_a += (1/rho_a) sum_i sigma_i kappa_i,a n_i,a over the phases i "
        "with sigma_i > 0, where sigma_ij = sigma_i + sigma_j (2 fluids: sigma_01/2 each; 3 fluids: sigma_i = (sigma_ij "
        "+ sigma_ik - sigma_jk)/2; more: the exact split or an error; a negative sigma_i, i.e. a Neumann triangle that "
        "does not close, is refused). Per phase i: indicator c_i = 1 on particles of phase i, else 0; "
        "indicator = sharp uses c_i, smoothed c_i,a = sum_b w_b c_i,b W_ab, shepard (default) the same divided by sum_b "
        "w_b W_ab (so sum_i c_i = 1 exactly and sum_i n_i = 0); normal n_i,a = sum_b w_b (c_i,b - c_i,a) grad_a W_ab "
        "(points into phase i); reliable where |n_i| > epsilon_h/h (N_i = 1), n_hat_i = n_i/|n_i| there; corrected "
        "curvature kappa_i,a = -sum_b N_i,b w_b (n_hat_i,b - n_hat_i,a) . grad_a W_ab / sum_b N_i,b w_b W_ab where N_i,a "
        "= 1, else 0 (the two-phase passes smoothed_colour, interface_normal, unit_normal and interface_curvature "
        "applied to every phase). w_b = m_b/rho_b or V_b (volume_weights). With two fluids and indicator = sharp it is "
        "csf_force after interface_normal form = difference to round-off; at a two-phase interface it is sigma_ij "
        "kappa grad c. Per-phase data (N_active x particles) is held inside the plugin and recomputed at every "
        "evaluation; all passes use this equation's smoothing length. Not momentum conserving. Time-step limit 0.25 "
        "sqrt(rho_min h^3/(2 pi sigma_max)).";
    i.reference =
        "J. Kim, J. Comput. Phys. 204 (2005) 784-804 (phase-wise surface tension, sigma_i decomposition); F. Boyer, C. "
        "Lapuerta, ESAIM: M2AN 40 (2006) 653-687 (three-phase decomposition, spreading); J. U. Brackbill, D. B. Kothe, "
        "C. Zemach, J. Comput. Phys. 100 (1992) 335-354; J. P. Morris, Int. J. Numer. Meth. Fluids 33 (2000) 333-353, "
        "eqs. 17-25";
    i.params = {
        P("indicator", ParamType::String,
          "per-phase indicator the normals are the gradient of: sharp (c_i), smoothed (sum_b w_b c_i,b W_ab) or shepard "
          "(smoothed / sum_b w_b W_ab: a partition of unity)")
            .def("shepard")
            .choices({"sharp", "smoothed", "shepard"}),
        P("epsilon_h", ParamType::Number, "reliability threshold times h: n_i is reliable where |n_i| > epsilon_h / h")
            .def(0.01)
            .min(0),
        volume_weights_param(),
    };
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("rho"), I("phase")};
    add_volume_reads(u, number_);
    u.accumulates = {V("acc")};
    return u;
  }

  void setup(const SetupContext& s) override {
    h_ = s.h;
    const std::vector<double> sig = phase_sigmas(*s.phases);
    slot_.assign(sig.size(), -1);
    sigma_.clear();
    for (std::size_t i = 0; i < sig.size(); ++i)
      if (sig[i] > 0) {
        slot_[i] = static_cast<int>(sigma_.size());
        sigma_.push_back(sig[i]);
      }
    if (sigma_.size() > kMaxActive)
      throw InputError("", "/fluids", "at most " + std::to_string(kMaxActive) + " fluids with sigma_i > 0 for multiphase_csf_force",
                       std::to_string(sigma_.size()));
  }

  void run(const StageContext<D>& ctx) override {
    const Index n = ctx.n();
    const int K = static_cast<int>(sigma_.size());
    if (K == 0) return;
    const std::size_t cells = static_cast<std::size_t>(n) * static_cast<std::size_t>(K);
    c_.resize(cells);
    nrm_.resize(cells);
    nhat_.resize(cells);
    rel_.resize(cells);
    kappa_.resize(cells);
    with_volumes(ctx, number_, [&](const auto vol) {
      indicators(ctx, vol);
      normals(ctx, vol);
      curvatures(ctx, vol);
    });
    force(ctx);
  }

  double dt_limit(const StageContext<D>& ctx) const override {
    return capillary_dt_limit(*ctx.phases, smoothing_length(h_, ctx.h));
  }

 private:
  // c_[a K + s]: the indicator of active phase s at particle a (likewise the other columns).
  template <class Vol>
  void indicators(const StageContext<D>& ctx, const Vol vol) {
    const int* phase = ctx.integer("phase");
    const int K = static_cast<int>(sigma_.size());
    const int* slot = slot_.data();
    double* c = c_.data();
    if (indicator_ == Indicator::Sharp) {
      // c_i,a = [phase_a == i]  ([K05]: one indicator per phase)
      for_each_particle(ctx.n(), [&](Index a) {
        for (int s = 0; s < K; ++s) c[a * K + s] = 0.0;
        if (slot[phase[a]] >= 0) c[a * K + slot[phase[a]]] = 1.0;
      });
      return;
    }
    const bool shepard = indicator_ == Indicator::Shepard;
    for_each_particle(ctx.n(), [&](Index a) {
      double* ca = c + a * K;
      for (int s = 0; s < K; ++s) ca[s] = 0.0;
      double shep = 0;
      // c_i,a = sum_{b in i} w_b W_ab [/ sum_b w_b W_ab for shepard]  ([M00] eq. 17 per phase, as smoothed_colour)
      for (const auto q : ctx.neighbours(a)) {
        const double vw = vol[q.j] * q.w;
        shep += vw;
        const int sb = slot[phase[q.j]];
        if (sb >= 0) ca[sb] += vw;
      }
      if (shepard && shep > 0)
        for (int s = 0; s < K; ++s) ca[s] /= shep;
    });
  }

  template <class Vol>
  void normals(const StageContext<D>& ctx, const Vol vol) {
    const int K = static_cast<int>(sigma_.size());
    const double eps = epsilon_h_ / smoothing_length(h_, ctx.h);
    const double* c = c_.data();
    Vec<D>* nrm = nrm_.data();
    Vec<D>* nhat = nhat_.data();
    unsigned char* rel = rel_.data();
    for_each_particle(ctx.n(), [&](Index a) {
      Vec<D>* na = nrm + a * K;
      const double* ca = c + a * K;
      for (int s = 0; s < K; ++s) na[s].setZero();
      // n_i,a = sum_b w_b (c_i,b - c_i,a) grad_a W_ab  ([M00] eq. 17, difference form, per phase)
      for (const auto q : ctx.neighbours(a)) {
        const double* cb = c + q.j * K;
        const double vf = vol[q.j] * q.f;
        for (int s = 0; s < K; ++s) na[s] += (vf * (cb[s] - ca[s])) * q.rij;
      }
      // N_i,a = [|n_i,a| > eps], n_hat_i,a = N_i,a n_i,a/|n_i,a|  ([M00] eqs. 19-20, per phase)
      for (int s = 0; s < K; ++s) {
        const double len = na[s].norm();
        const bool ok = len > eps;
        rel[a * K + s] = ok ? 1 : 0;
        nhat[a * K + s] = ok ? Vec<D>(na[s] / len) : Vec<D>::Zero();
      }
    });
  }

  template <class Vol>
  void curvatures(const StageContext<D>& ctx, const Vol vol) {
    const int K = static_cast<int>(sigma_.size());
    const Vec<D>* nhat = nhat_.data();
    const unsigned char* rel = rel_.data();
    double* kappa = kappa_.data();
    for_each_particle(ctx.n(), [&](Index a) {
      double div[kMaxActive], fa[kMaxActive];
      const int Ks = K;  // <= kMaxActive (setup)
      for (int s = 0; s < Ks; ++s) div[s] = fa[s] = 0.0;
      bool any = false;
      for (int s = 0; s < Ks; ++s) any = any || rel[a * K + s];
      if (any) {
        // kappa_i,a = -sum_b N_i,b w_b (n_hat_i,b - n_hat_i,a) . grad_a W_ab / sum_b N_i,b w_b W_ab
        // where N_i,a = 1  ([M00] eqs. 22-24 per phase, as interface_curvature form = corrected)
        for (const auto q : ctx.neighbours(a)) {
          const double v = vol[q.j];
          for (int s = 0; s < Ks; ++s) {
            if (!rel[a * K + s] || !rel[q.j * K + s]) continue;
            div[s] += v * q.f * (nhat[q.j * K + s] - nhat[a * K + s]).dot(q.rij);
            fa[s] += v * q.w;
          }
        }
      }
      for (int s = 0; s < Ks; ++s) kappa[a * K + s] = rel[a * K + s] && fa[s] > 0 ? -div[s] / fa[s] : 0.0;
    });
  }

  void force(const StageContext<D>& ctx) {
    const int K = static_cast<int>(sigma_.size());
    const double* rho = ctx.scalar("rho");
    const double* sigma = sigma_.data();
    const double* kappa = kappa_.data();
    const Vec<D>* nrm = nrm_.data();
    Vec<D>* acc = ctx.vector("acc");
    for_each_particle(ctx.n(), [&](Index a) {
      Vec<D> f = Vec<D>::Zero();
      // F_a = sum_i sigma_i kappa_i,a n_i,a, a_a = F_a / rho_a  ([K05] phase-wise form of the [BKZ92] CSF; n_i = grad c_i)
      for (int s = 0; s < K; ++s) f += (sigma[s] * kappa[a * K + s]) * nrm[a * K + s];
      acc[a] += f / rho[a];
    });
  }

  static constexpr std::size_t kMaxActive = 16;
  Indicator indicator_;
  bool number_;
  double epsilon_h_, h_ = 0;
  std::vector<int> slot_;        // phase -> active slot (-1: sigma_i = 0, not computed)
  std::vector<double> sigma_;    // sigma_i of the active phases
  std::vector<double> c_, kappa_;
  std::vector<Vec<D>> nrm_, nhat_;
  std::vector<unsigned char> rel_;
};

}  // namespace
MENISCUS_REGISTER_EQUATION(MultiphaseCsfForce);
}  // namespace meniscus::st
