// Transport-velocity correction (Adami, Hu & Adams 2013): particles are advected with
// v + dv, where a background pressure p_b pushes them towards a uniform arrangement. This removes
// the particle disorder (tensile instability) that plain WCSPH develops in negative-pressure regions.
#include <meniscus/registry.hpp>

namespace meniscus {
namespace {

template <int D>
class TransportVelocity : public Equation<D> {
 public:
  explicit TransportVelocity(const Params& p) : pb_(p.has("p_b") ? p.num("p_b") : -1), factor_(p.num("p_b_factor")) {}
  static PluginInfo info() {
    return {PluginKind::Equation, "transport_velocity",
            "Advection velocity dx_dt_a = v_a + dv_a with dv_a = -(dt/2) (p_b / m_a) sum_b (V_a^2 + V_b^2) grad_a W_ab, "
            "V = m/rho (multi-phase: any phases, V from the scheme's density). The factor dt/2 is the paper's: its "
            "integrator advects with v~(t + dt/2) = v(t + dt/2) + (dt/2) a_pb (eqs. 14-16, as PySPH's TransportVelocityStep); "
            "until 2026-12-22 this plugin used dt, i.e. twice the paper's p_b. Only the particle positions feel p_b; add "
            "transport_velocity_stress in a later stage for the momentum equation's extra stress term A = rho v (dv). "
            "Time-step limit: none of its own (the acoustic limit with c0^2 ~ p_b/rho0 covers it).",
            "S. Adami, X. Y. Hu, N. A. Adams, A transport-velocity formulation for smoothed particle hydrodynamics, "
            "J. Comput. Phys. 241 (2013) 292-307, eqs. (13)-(16)",
            {P("p_b", ParamType::Number, "background pressure driving the correction (absent: p_b_factor rho0 c_sound^2, rho0 of each particle's fluid)")
                 .unit("Pa")
                 .min(0)
                 .optional(),
             P("p_b_factor", ParamType::Number,
               "without p_b: p_b = p_b_factor rho0 c_sound^2, rho0 of the particle's fluid and c_sound the speed of sound the "
               "equation of state publishes (p_b = rho0 c0^2 as in PySPH's transport-velocity examples)")
                 .min(0)
                 .def(1.0)}};
  }
  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("m"), S("rho"), V("v"), I("phase")};
    u.writes = {V("dx_dt")};
    return u;
  }
  void run(const StageContext<D>& ctx) override {
    const double* m = ctx.scalar("m");
    const double* rho = ctx.scalar("rho");
    const Vec<D>* v = ctx.vector("v");
    const int* ph = ctx.integer("phase");
    Vec<D>* dxdt = ctx.vector("dx_dt");
    // Without p_b, each phase's p_b = p_b_factor rho0 c0^2, so the correction's acceleration scales
    // with 1/V alike in a light and a heavy phase (PySPH's TVF examples take p_b = rho0 c0^2).
    double c2 = 0;
    if (pb_ < 0) {
      const double* c_sound = ctx.find_global("c_sound");
      const double c0 = c_sound ? *c_sound : 0.0;
      c2 = factor_ * c0 * c0;
    }
    const std::vector<double>& rho0 = ctx.phases->rho0;
    const double half_dt = 0.5 * ctx.dt;  // v~ = v + (dt/2) a_pb (Adami et al. 2013, eq. 15)
    for_each_particle(ctx.n(), [&](Index i) {
      const double c = half_dt * (pb_ >= 0 ? pb_ : c2 * rho0[static_cast<std::size_t>(ph[i])]);
      const double Vi = m[i] / rho[i];
      Vec<D> s = Vec<D>::Zero();
      // dv_a = -(dt/2) (p_b / m_a) sum_b (V_a^2 + V_b^2) grad_a W_ab  (Adami et al. 2013, eqs. 13 and 15)
      for (const auto q : ctx.neighbours(i)) {
        const double Vj = m[q.j] / rho[q.j];
        s += (Vi * Vi + Vj * Vj) * q.grad_w();
      }
      dxdt[i] = v[i] - (c / m[i]) * s;
    });
  }

 private:
  double pb_, factor_;
};
MENISCUS_REGISTER_EQUATION(TransportVelocity);

}  // namespace
}  // namespace meniscus

namespace meniscus {
namespace {

template <int D>
class TransportVelocityStress : public Equation<D> {
 public:
  explicit TransportVelocityStress(const Params&) {}
  static PluginInfo info() {
    return {PluginKind::Equation, "transport_velocity_stress",
            "The momentum-equation term of the transport-velocity formulation, due to advecting with v + dv: "
            "acc_a += (1/m_a) sum_b (V_a^2 + V_b^2) (A_a + A_b)/2 . grad_a W_ab with A = rho v (dv)^T, dv = dx_dt - v. "
            "Run it in a stage after transport_velocity.",
            "S. Adami, X. Y. Hu, N. A. Adams, J. Comput. Phys. 241 (2013) 292-307, eqs. (8) and (14)",
            {}};
  }
  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("m"), S("rho"), V("v"), V("dx_dt")};
    u.accumulates = {V("acc")};
    return u;
  }
  void run(const StageContext<D>& ctx) override {
    const double* m = ctx.scalar("m");
    const double* rho = ctx.scalar("rho");
    const Vec<D>* v = ctx.vector("v");
    const Vec<D>* dxdt = ctx.vector("dx_dt");
    Vec<D>* acc = ctx.vector("acc");
    for_each_particle(ctx.n(), [&](Index i) {
      const double Vi = m[i] / rho[i];
      const Eigen::Matrix<double, D, D> Ai = rho[i] * v[i] * (dxdt[i] - v[i]).transpose();
      Vec<D> a = Vec<D>::Zero();
      // acc_a += (1/m_a) sum_b (V_a^2 + V_b^2) 0.5 (A_a + A_b) . grad_a W_ab  (Adami et al. 2013, eq. 14)
      for (const auto q : ctx.neighbours(i)) {
        const double Vj = m[q.j] / rho[q.j];
        const Eigen::Matrix<double, D, D> Aj = rho[q.j] * v[q.j] * (dxdt[q.j] - v[q.j]).transpose();
        a += (Vi * Vi + Vj * Vj) * (0.5 * (Ai + Aj)) * q.grad_w();
      }
      acc[i] += a / m[i];
    });
  }
};
MENISCUS_REGISTER_EQUATION(TransportVelocityStress);

}  // namespace
}  // namespace meniscus
