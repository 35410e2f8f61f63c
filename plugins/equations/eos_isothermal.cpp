// Isothermal (linear) equation of state for weakly-compressible SPH.
#include "common.hpp"

#include <meniscus/registry.hpp>

namespace meniscus::basic {
namespace {

template <int D>
class EosIsothermal : public EquationOfState<D> {
 public:
  explicit EosIsothermal(const Params& p) : EquationOfState<D>(p.num("c0"), p.num("p_b")) {}

  static PluginInfo info() {
    PluginInfo i;
    i.id = "eos_isothermal";
    i.doc = "Pressure from the isothermal EOS p_a = c0^2 (rho_a - rho0[phase_a]) + p_b, rho0 per phase. Subtracting "
            "rho0 removes the zeroth-order error of conservative pressure gradients. Publishes the global c_sound = c0. "
            "Time-step limit 0.25 h / (c0 + max|v|).";
    i.reference = "Reference doc (Kurapati 2017), 'SPH Formulations of Multiphase Flows: Equation of State'; "
                  "J. P. Morris, P. J. Fox, Y. Zhu, J. Comput. Phys. 136 (1997) 214-226";
    i.params = {
        P("c0", ParamType::Number, "artificial speed of sound (about 10x the largest flow speed)").unit("m/s").min(0, true),
        P("p_b", ParamType::Number, "background pressure added everywhere (0: none)").unit("Pa").def(0.0),
    };
    return i;
  }

  void run(const StageContext<D>& ctx) override {
    const double c2 = this->c0_ * this->c0_;
    // p = c_s^2 (rho - rho0) (reference doc, "SPH Formulations of Multiphase Flows: Equation of State")
    this->set_pressure(ctx, [c2](double rho, double rho0) { return c2 * (rho - rho0); });
  }
};

}  // namespace
MENISCUS_REGISTER_EQUATION(EosIsothermal);
}  // namespace meniscus::basic
