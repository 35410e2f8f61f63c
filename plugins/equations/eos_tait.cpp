// Tait equation of state for weakly-compressible SPH.
#include "common.hpp"

#include <meniscus/registry.hpp>

#include <cmath>

namespace meniscus::basic {
namespace {

template <int D>
class EosTait : public EquationOfState<D> {
 public:
  explicit EosTait(const Params& p) : EquationOfState<D>(p.num("c0"), p.num("p_b")), gamma_(p.num("gamma")) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "eos_tait";
    i.doc = "Pressure from the Tait EOS p_a = c0^2 rho0/gamma ((rho_a/rho0)^gamma - 1) + p_b, rho0 = rho0[phase_a]. "
            "Stiff (gamma = 7) so density variations stay near (v/c0)^2. Publishes the global c_sound = c0. "
            "Time-step limit 0.25 h / (c0 + max|v|).";
    i.reference = "Reference doc (Kurapati 2017), 'SPH formulations of basic Navier Stokes Equations: Equation of "
                  "State'; J. J. Monaghan, Simulating free surface flows with SPH, J. Comput. Phys. 110 (1994) 399-406; "
                  "G. K. Batchelor, An Introduction to Fluid Dynamics (1967)";
    i.params = {
        P("c0", ParamType::Number, "artificial speed of sound at rho0 (about 10x the largest flow speed)").unit("m/s").min(0, true),
        P("gamma", ParamType::Number, "polytropic exponent (7 for water)").def(7.0).min(0, true),
        P("p_b", ParamType::Number, "background pressure added everywhere (0: none)").unit("Pa").def(0.0),
    };
    return i;
  }

  void run(const StageContext<D>& ctx) override {
    const double b = this->c0_ * this->c0_ / gamma_, g = gamma_;
    // p = c0^2 rho0/gamma ((rho/rho0)^gamma - 1) (reference doc, "Equation of State"; Monaghan 1994)
    this->set_pressure(ctx, [b, g](double rho, double rho0) { return b * rho0 * (std::pow(rho / rho0, g) - 1.0); });
  }

 private:
  double gamma_;
};

}  // namespace
MENISCUS_REGISTER_EQUATION(EosTait);
}  // namespace meniscus::basic
