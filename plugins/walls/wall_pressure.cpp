// Generalized wall boundary condition of Adami, Hu & Adams (2012): the pressure, density and
// (viscous) ghost velocity of fixed wall particles, extrapolated from the fluid around each one.
#include <meniscus/error.hpp>
#include <meniscus/registry.hpp>

#include "../equations/common.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace meniscus::walls {
namespace {

template <int D>
class WallPressure : public Equation<D> {
 public:
  explicit WallPressure(const Params& p)
      : c0_(p.num("c0")), pb_(p.num("p_b")), gamma_(p.num("gamma")), tait_(p.str("eos") == "tait"),
        no_slip_(p.str("slip") == "no_slip"), given_g_(p.vec("g")) {
    if (!given_g_.empty()) g_ = basic::dimension_vector<D>(given_g_, "/g", "the parameter g");
  }

  static PluginInfo info() {
    PluginInfo i;
    i.id = "wall_pressure";
    i.doc = "Wall particles (field wall = 1) take their state from the fluid around them (Adami, Hu & Adams 2012). "
            "Pressure (eq. 27, fixed walls: a_w = 0): p_w = (sum_f p_f W_wf + g . sum_f rho_f r_wf W_wf) / sum_f W_wf, "
            "r_wf = x_w - x_f, sums over fluid neighbours only. Density from p_w by the inverse of the scheme's EOS "
            "(eq. 28): isothermal rho_w = rho0 + (p_w - p_b)/c0^2, tait rho_w = rho0 ((p_w - p_b) gamma/(rho0 c0^2) + 1)^(1/gamma), "
            "rho0 of the wall's phase. Ghost velocity for the viscous term, written to v_ghost (fluid particles: v_ghost = v): "
            "no_slip v_w = 2 v_wall - v~_w (eq. 22), v~_w = sum_f v_f W_wf / sum_f W_wf (eq. 23), v_wall = 0; free_slip "
            "v_w = v~_w, which removes the wall's shear on locally uniform flow (the paper drops the viscous wall term instead). "
            "A wall particle with no fluid neighbour gets p = p_b, rho = rho0, v_ghost = 0. Overwrites p and rho on wall "
            "particles only, so it runs after the EOS and before the forces; a viscosity that should see the ghost velocity "
            "reads v_ghost (morris_viscosity \"velocity\": \"v_ghost\").";
    i.reference = "S. Adami, X. Y. Hu, N. A. Adams, A generalized wall boundary condition for smoothed particle "
                  "hydrodynamics, J. Comput. Phys. 231 (2012) 7057-7075, eqs. 22, 23, 27, 28";
    i.params = {
        P("c0", ParamType::Number, "speed of sound of the scheme's EOS (inverse EOS for the wall density)").unit("m/s").min(0, true),
        P("p_b", ParamType::Number, "background pressure of the scheme's EOS").unit("Pa").def(0.0),
        P("eos", ParamType::String, "which EOS to invert: isothermal (eos_isothermal) or tait (eos_tait)")
            .def("isothermal")
            .choices({"isothermal", "tait"}),
        P("gamma", ParamType::Number, "polytropic exponent of the tait EOS (unused for isothermal)").def(7.0).min(0, true),
        P("slip", ParamType::String, "velocity condition for the viscous term: no_slip or free_slip")
            .def("no_slip")
            .choices({"no_slip", "free_slip"}),
        P("g", ParamType::Vector, "body acceleration in the pressure extrapolation; [] uses the scene's gravity")
            .unit("m/s^2")
            .def(json::array()),
    };
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.reads = {I("wall"), I("phase"), S("p"), S("rho"), V("v")};
    u.writes = {S("p"), S("rho"), V("v_ghost")};
    return u;
  }

  void setup(const SetupContext& s) override {
    if (given_g_.empty()) g_ = s.gravity.empty() ? Vec<D>::Zero() : basic::dimension_vector<D>(s.gravity, "/gravity", "the scene's gravity");
  }

  void run(const StageContext<D>& ctx) override {
    if (tait_) extrapolate<true>(ctx);
    else extrapolate<false>(ctx);
  }

 private:
  // The EOS is a template argument so that the loop carries no branch on it. Each wall particle
  // reads only fluid neighbours and writes only itself: no race, independent of the thread count.
  template <bool kTait>
  void extrapolate(const StageContext<D>& ctx) const {
    const int* wall = ctx.integer("wall");
    const int* phase = ctx.integer("phase");
    const double* rho0 = ctx.phases->rho0.data();
    double* p = ctx.scalar("p");
    double* rho = ctx.scalar("rho");
    const Vec<D>* v = ctx.vector("v");
    Vec<D>* vg = ctx.vector("v_ghost");
    const Vec<D> g = g_;
    const double c2 = c0_ * c0_, pb = pb_, gam = gamma_;
    const bool no_slip = no_slip_;
    for_each_particle(ctx.n(), [&](Index i) {
      if (!wall[i]) {
        vg[i] = v[i];
        return;
      }
      double sw = 0, sp = 0;
      Vec<D> sr = Vec<D>::Zero(), sv = Vec<D>::Zero();
      // p_w = (sum_f p_f W_wf + (g - a_w) . sum_f rho_f r_wf W_wf) / sum_f W_wf, a_w = 0, r_wf = x_w - x_f = q.rij
      // v~_w = sum_f v_f W_wf / sum_f W_wf   (Adami, Hu & Adams 2012, eqs. 27 and 23)
      for (const auto q : ctx.neighbours(i)) {
        if (wall[q.j]) continue;
        sw += q.w;
        sp += p[q.j] * q.w;
        sr += (rho[q.j] * q.w) * q.rij;
        sv += q.w * v[q.j];
      }
      const double r0 = rho0[phase[i]];
      if (!(sw > 0)) {
        p[i] = pb;
        rho[i] = r0;
        vg[i].setZero();
        return;
      }
      const double pw = (sp + g.dot(sr)) / sw;
      p[i] = pw;
      // rho_w from p_w by the inverse EOS (Adami et al. 2012, eq. 28)
      if constexpr (kTait) rho[i] = r0 * std::pow(std::max((pw - pb) * gam / (r0 * c2) + 1.0, 1e-6), 1.0 / gam);
      else rho[i] = r0 + (pw - pb) / c2;
      const Vec<D> vt = sv / sw;
      // no slip: v_w = 2 v_wall - v~_w with v_wall = 0 (eq. 22); free slip: v_w = v~_w
      vg[i] = no_slip ? Vec<D>(-vt) : vt;
    });
  }

  double c0_, pb_, gamma_;
  bool tait_, no_slip_;
  std::vector<double> given_g_;
  Vec<D> g_ = Vec<D>::Zero();
};

}  // namespace
MENISCUS_REGISTER_EQUATION(WallPressure);
}  // namespace meniscus::walls
