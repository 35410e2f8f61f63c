// Surface stress for any number of phases with a surface tension per pair of phases (Hu & Adams
// 2006): each particle carries the sum over the other phases l of the capillary stress of the
// interface between its own phase k and l, and the force is its momentum-conserving divergence.
// With two phases it is hu_adams_surface_stress; with three it holds a lens or a triple junction
// in the balance of Neumann's triangle.
//   [HA06] X. Y. Hu, N. A. Adams, A multi-phase SPH method for macroscopic and mesoscopic flows,
//          J. Comput. Phys. 213 (2006) 844-861, sec. 2.3 (multi-phase interface stress).
#include <meniscus/surface_tension.hpp>

#include <meniscus/error.hpp>

#include <array>
#include <string>

namespace meniscus::st {
namespace {

template <int D>
std::vector<FieldRef> stress_columns() {
  std::vector<FieldRef> f;
  for (int k = 0; k < D; ++k) f.push_back(V("Pi_" + std::to_string(k)));
  return f;
}

template <int D>
class MultiphaseStress : public Equation<D> {
 public:
  explicit MultiphaseStress(const Params& p) : eps_h_(p.num("epsilon_h")) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "multiphase_stress";
    i.doc = "Capillary stress of every particle a (phase k) from its interfaces with each other phase l: with the "
            "indicator gradient G_l = sum_{b in l} V_b grad_a W_ab (number-density volumes V; it points from k into l and "
            "is 0 away from an l interface), Pi_a = sum_{l != k} sigma_kl (|G_l| I/d - G_l G_l/|G_l|), summed where "
            "|G_l| > epsilon_h/h. Written as the d columns Pi_0 .. Pi_{d-1} (vector fields) for multiphase_stress_force "
            "in a later stage. Two phases: Pi = sigma delta_s (I/d - n_hat n_hat), the stress of hu_adams_surface_stress.";
    i.reference = "[HA06] X. Y. Hu, N. A. Adams, J. Comput. Phys. 213 (2006) 844-861, sec. 2.3";
    i.params = {P("epsilon_h", ParamType::Number, "|G_l| below epsilon_h/h counts as no interface with l").min(0).def(0.01)};
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("V"), I("phase")};
    u.writes = stress_columns<D>();
    return u;
  }

  void setup(const SetupContext& s) override {
    h_ = s.h;
    np_ = s.phases->size();
    if (np_ > 8) throw InputError("", "/fluids", "at most 8 fluids for multiphase_stress", std::to_string(np_) + " fluids");
    sigma_ = s.phases->sigma;
  }

  void run(const StageContext<D>& ctx) override {
    const double* V = ctx.scalar("V");
    const int* phase = ctx.integer("phase");
    std::array<Vec<D>*, D> Pi;
    for (int k = 0; k < D; ++k) Pi[k] = ctx.vector("Pi_" + std::to_string(k));
    const int np = np_;
    const double* sigma = sigma_.data();
    const double gmin = eps_h_ / smoothing_length(h_, ctx.h);
    constexpr double inv_d = 1.0 / D;
    for_each_particle(ctx.n(), [&](Index i) {
      constexpr int kMaxPhases = 8;
      std::array<Vec<D>, kMaxPhases> G;
      for (int l = 0; l < np; ++l) G[l].setZero();
      const int pk = phase[i];
      // G_l = sum_{b in phase l} V_b grad_a W_ab  ([HA06] sec. 2.3, one colour function per phase)
      for (const auto q : ctx.neighbours(i))
        if (phase[q.j] != pk) G[phase[q.j]] += (V[q.j] * q.f) * q.rij;
      Eigen::Matrix<double, D, D> S = Eigen::Matrix<double, D, D>::Zero();
      for (int l = 0; l < np; ++l) {
        if (l == pk) continue;
        const double g = G[l].norm();
        // Pi_kl = sigma_kl (|G| I/d - G G / |G|)
        if (g > gmin) S += sigma[pk * np + l] * (g * inv_d * Eigen::Matrix<double, D, D>::Identity() - G[l] * G[l].transpose() / g);
      }
      for (int k = 0; k < D; ++k) Pi[k][i] = S.col(k);
    });
  }

 private:
  double eps_h_, h_ = 0;
  int np_ = 0;
  std::vector<double> sigma_;
};

template <int D>
class MultiphaseStressForce : public Equation<D> {
 public:
  explicit MultiphaseStressForce(const Params&) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "multiphase_stress_force";
    i.doc = "Surface acceleration from the capillary stress of multiphase_stress: acc_a += (1/m_a) sum_b (V_a^2 Pi_a + "
            "V_b^2 Pi_b) . grad_a W_ab (antisymmetric in a, b: conserves linear momentum). Time-step limit 0.25 sqrt(rho_min "
            "h^3/(2 pi sigma_max)).";
    i.reference = "[HA06] X. Y. Hu, N. A. Adams, J. Comput. Phys. 213 (2006) 844-861, sec. 2.3";
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("m"), S("V")};
    for (auto& f : stress_columns<D>()) u.reads.push_back(f);
    u.accumulates = {V("acc")};
    return u;
  }

  void setup(const SetupContext& s) override { h_ = s.h; }

  void run(const StageContext<D>& ctx) override {
    const double* m = ctx.scalar("m");
    const double* V = ctx.scalar("V");
    std::array<const Vec<D>*, D> Pi;
    for (int k = 0; k < D; ++k) Pi[k] = ctx.vector("Pi_" + std::to_string(k));
    Vec<D>* acc = ctx.vector("acc");
    for_each_particle(ctx.n(), [&](Index i) {
      const double Va2 = V[i] * V[i];
      Vec<D> a = Vec<D>::Zero();
      // acc_a = (1/m_a) sum_b (V_a^2 Pi_a + V_b^2 Pi_b) . grad_a W_ab  ([HA06] sec. 2.3)
      for (const auto q : ctx.neighbours(i)) {
        const Vec<D> g = q.f * q.rij;
        const double Vb2 = V[q.j] * V[q.j];
        for (int k = 0; k < D; ++k) a += (Va2 * g[k]) * Pi[k][i] + (Vb2 * g[k]) * Pi[k][q.j];  // Pi symmetric: (Pi . g) = sum_k Pi_col_k g_k
      }
      acc[i] += a / m[i];
    });
  }

  double dt_limit(const StageContext<D>& ctx) const override {
    return capillary_dt_limit(*ctx.phases, smoothing_length(h_, ctx.h));
  }

 private:
  double h_ = 0;
};

}  // namespace
MENISCUS_REGISTER_EQUATION(MultiphaseStress);
MENISCUS_REGISTER_EQUATION(MultiphaseStressForce);
}  // namespace meniscus::st
