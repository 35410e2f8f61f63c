// Uniform body force (gravity) per unit mass.
#include <meniscus/error.hpp>
#include <meniscus/registry.hpp>

#include "common.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace meniscus::basic {
namespace {

template <int D>
class BodyForce : public Equation<D> {
 public:
  explicit BodyForce(const Params& p) : given_(p.vec("g")) {
    if (!given_.empty()) g_ = dimension_vector<D>(given_, "/g", "the parameter g");
  }

  static PluginInfo info() {
    PluginInfo i;
    i.id = "body_force";
    i.doc = "Adds a uniform acceleration: acc_a += g. g defaults to the scene's gravity. Time-step limit "
            "0.25 sqrt(h/|g|).";
    i.reference = "J. J. Monaghan, Simulating free surface flows with SPH, J. Comput. Phys. 110 (1994) 399-406 "
                  "(body force and its time-step limit)";
    i.params = {
        P("g", ParamType::Vector, "acceleration, one component per dimension; [] uses the scene's gravity")
            .unit("m/s^2")
            .def(json::array()),
    };
    return i;
  }

  FieldUse fields() const override {
    FieldUse u;
    u.accumulates = {V("acc")};
    return u;
  }

  void setup(const SetupContext& s) override {
    h_ = s.h;
    if (given_.empty()) g_ = s.gravity.empty() ? Vec<D>::Zero() : dimension_vector<D>(s.gravity, "/gravity", "the scene's gravity");
  }

  bool needs_kernel_values() const override { return false; }

  void run(const StageContext<D>& ctx) override {
    Vec<D>* acc = ctx.vector("acc");
    const Vec<D> g = g_;
    for_each_particle(ctx.n(), [&](Index i) { acc[i] += g; });
  }

  double dt_limit(const StageContext<D>& ctx) const override {
    const double gn = g_.norm();
    if (!(gn > 0)) return kInf;
    const double h = h_ > 0 ? h_ : ctx.h;
    return 0.25 * std::sqrt(h / gn);
  }

 private:
  std::vector<double> given_;
  Vec<D> g_ = Vec<D>::Zero();
  double h_ = 0;
};

}  // namespace
MENISCUS_REGISTER_EQUATION(BodyForce);
}  // namespace meniscus::basic
