// Kinetic-energy conservation and interface mixing of a uniformly translating layered flow (interface
// stability test of the CSF formulation).
#include <meniscus/registry.hpp>

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <vector>

namespace meniscus {
namespace {

using T = ParamType;

template <int D>
class KineticEnergy : public Metric<D> {
 public:
  explicit KineticEnergy(const Params& p)
      : ys_(p.vec("interfaces_y")), axis_(p.integer("axis")), band_(p.has("band") ? p.num("band") : -1),
        share_(p.num("share")) {}
  static PluginInfo info() {
    return {PluginKind::Metric, "kinetic_energy",
            "Kinetic energy KE = sum m |v|^2/2 against its first sample, and mixing across flat interfaces. Values: "
            "ke_rel_change_max = max over the samples so far of |KE/KE0 - 1|; mixing_fraction = fraction of all particles "
            "that lie farther than `band` (default 2 h) from every interface (planes normal to `axis` at interfaces_y, "
            "periodic distance) and have more than `share` of their neighbours within the kernel support (class 0, self "
            "excluded) of another phase. The interfaces move with the mean particle displacement since the first sample "
            "(tracked by particle id, minimum image), so a uniform translation does not count as mixing; ke_log10_mean = "
            "log10 of the mean particle kinetic energy m |v|^2/2 (-6.55 for the interface_instability setup, where the "
            "exact answer is a uniform translation with constant KE).",
            "Kurapati 2017, 'Surface tension in SPH' (PySPH report), Results and Discussions: stability of an interface; "
            "PySPH examples/surface_tension/interface_instability.py",
            {P("interfaces_y", T::Vector, "initial interface positions along `axis`").unit("m").def(json::array({0.25, 0.75})),
             P("axis", T::Integer, "axis normal to the interfaces (0 = x, 1 = y, 2 = z)").min(0).max(2).def(1),
             P("band", T::Number, "half-width of the band around each interface left out of the mixing count (default 2 h)")
                 .unit("m").min(0).optional(),
             P("share", T::Number, "a particle counts as mixed above this fraction of other-phase neighbours").min(0).max(1).def(0.5)}};
  }
  std::vector<std::string> names() const override { return {"ke_rel_change_max", "mixing_fraction", "ke_log10_mean"}; }
  void sample(const MetricContext<D>& c) override {
    const Vec<D>* x = c.vector("x");
    const Vec<D>* v = c.vector("v");
    const double* m = c.scalar("m");
    const int* ph = c.integer("phase");
    const int* id = c.integer("id");
    const Index n = c.n();
    const int ax = std::min(axis_, D - 1);
    double ke = 0;
    for (Index i = 0; i < n; ++i) ke += 0.5 * m[i] * v[i].squaredNorm();  // KE = sum m |v|^2 / 2
    if (first_) {
      ke0_ = ke;
      x0_.clear();
      for (Index i = 0; i < n; ++i) x0_[id[i]] = x[i][ax];
    }
    if (ke0_ > 0) dke_ = std::max(dke_, std::abs(ke / ke0_ - 1));
    else dke_ = NAN;
    log_mean_ = n > 0 && ke > 0 ? std::log10(ke / n) : NAN;

    // Mean displacement along the axis since the first sample (minimum image on a periodic axis).
    const double L = c.domain->length()[ax];
    const bool per = c.domain->periodic[ax];
    auto wrap1 = [&](double d) {
      if (per) d -= L * std::round(d / L);
      return d;
    };
    double shift = 0;
    long k = 0;
    for (Index i = 0; i < n; ++i) {
      auto it = x0_.find(id[i]);
      if (it == x0_.end()) continue;
      shift += wrap1(x[i][ax] - it->second);
      ++k;
    }
    if (k > 0) shift /= static_cast<double>(k);
    first_ = false;

    const double band = band_ >= 0 ? band_ : 2 * c.h;
    const double rs = c.support();
    long mixed = 0;
    for (Index i = 0; i < n && i < c.pair_rows(); ++i) {
      bool far = true;
      for (double y : ys_) far = far && std::abs(wrap1(x[i][ax] - (y + shift))) > band;
      if (!far) continue;
      long nb = 0, other = 0;
      for (const auto [j, r] : c.pairs(i)) {
        if (j == i || !(r < rs)) continue;
        ++nb;
        other += ph[j] != ph[i];
      }
      if (nb > 0 && static_cast<double>(other) > share_ * static_cast<double>(nb)) ++mixed;
    }
    mixing_ = n > 0 ? static_cast<double>(mixed) / n : NAN;
  }
  std::vector<double> values() const override { return {dke_, mixing_, log_mean_}; }

 private:
  std::vector<double> ys_;
  int axis_;
  double band_, share_;
  bool first_ = true;
  double ke0_ = 0, dke_ = 0, mixing_ = NAN, log_mean_ = NAN;
  std::unordered_map<int, double> x0_;
};
MENISCUS_REGISTER_METRIC(KineticEnergy);

}  // namespace
}  // namespace meniscus
