// Metrics of wall-bounded scenes: the hydrostatic pressure error of a resting column, and fluid
// particles that got through a wall.
#include <meniscus/error.hpp>
#include <meniscus/registry.hpp>

#include <algorithm>
#include <cmath>

namespace meniscus::walls {
namespace {

using T = ParamType;

template <int D>
class HydrostaticPressure : public Metric<D> {
 public:
  explicit HydrostaticPressure(const Params& p)
      : surface_(p.num("surface")), g_(p.num("g")), pb_(p.num("p_b")), axis_(p.integer("axis")),
        depth_(p.has("depth") ? p.num("depth") : -1), exclude_(p.has("exclude_top") ? p.num("exclude_top") : -1) {
    if (axis_ >= D) throw InputError("", "/axis", "an axis below the scene's dim " + std::to_string(D), std::to_string(axis_));
  }
  static PluginInfo info() {
    return {PluginKind::Metric, "hydrostatic_pressure",
            "Pressure error of a fluid at hydrostatic rest under gravity g along -axis with a free surface at `surface`: "
            "e_a = |p_a - p_b - rho0 g (surface - y_a)| / (rho0 g H), rho0 of the particle's phase, H = `depth` (default "
            "surface - domain.min[axis]), over fluid particles (wall = 0 where walls exist) deeper than `exclude_top` below "
            "the surface (default 3 h: the kernel-truncated surface layers). Values: p_rel_err = max_a e_a, p_rel_err_rms = "
            "sqrt(mean_a e_a^2), samples = the number of particles measured.",
            "Exact hydrostatic profile p = rho0 g (H - y) of a fluid at rest; a check of the wall condition of S. Adami, "
            "X. Y. Hu, N. A. Adams, J. Comput. Phys. 231 (2012) 7057-7075",
            {P("surface", T::Number, "free-surface height (coordinate along axis)").unit("m"),
             P("g", T::Number, "gravity magnitude (acting along -axis)").unit("m/s^2").min(0, true),
             P("p_b", T::Number, "background pressure of the EOS, subtracted").unit("Pa").def(0.0),
             P("axis", T::Integer, "vertical axis (0 = x, 1 = y, 2 = z)").min(0).max(2).def(1),
             P("depth", T::Number, "reference depth H of the error scale (default surface - domain.min[axis])").unit("m").min(0, true).optional(),
             P("exclude_top", T::Number, "band below the surface left out (default 3 h)").unit("m").min(0).optional()}};
  }
  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("p"), V("x"), I("phase")};
    return u;
  }
  std::vector<std::string> names() const override { return {"p_rel_err", "p_rel_err_rms", "samples"}; }
  void sample(const MetricContext<D>& c) override {
    const Vec<D>* x = c.vector("x");
    const double* p = c.scalar("p");
    const int* ph = c.integer("phase");
    const int* wall = c.has("wall") ? c.integer("wall") : nullptr;
    const double H = depth_ > 0 ? depth_ : surface_ - c.domain->lo[axis_];
    const double band = exclude_ >= 0 ? exclude_ : 3 * c.h;
    double mx = 0, s2 = 0;
    long k = 0;
    for (Index i = 0; i < c.n(); ++i) {
      if (wall && wall[i]) continue;
      const double y = x[i][axis_];
      if (y > surface_ - band) continue;
      const double r0 = c.phases->rho0[ph[i]];
      // e_a = |p_a - p_b - rho0 g (surface - y_a)| / (rho0 g H)
      const double e = std::abs(p[i] - pb_ - r0 * g_ * (surface_ - y)) / (r0 * g_ * H);
      mx = std::max(mx, e);
      s2 += e * e;
      ++k;
    }
    max_ = k ? mx : NAN;
    rms_ = k ? std::sqrt(s2 / k) : NAN;
    n_ = static_cast<double>(k);
  }
  std::vector<double> values() const override { return {max_, rms_, n_}; }

 private:
  double surface_, g_, pb_;
  int axis_;
  double depth_, exclude_;
  double max_ = NAN, rms_ = NAN, n_ = 0;
};

template <int D>
class WallPenetration : public Metric<D> {
 public:
  explicit WallPenetration(const Params&) {}
  static PluginInfo info() {
    return {PluginKind::Metric, "wall_penetration",
            "Fluid particles that passed through a wall face of the domain. A face counts as walled when some wall "
            "particle lies beyond it (the scene's \"walls\" faces); a fluid particle (wall = 0) beyond a walled face "
            "(x_k < domain.min[k] or x_k > domain.max[k]) has penetrated. Values: wall_penetration = count at this "
            "sample, wall_penetration_max = the largest count over the samples so far. Walls painted by regions "
            "inside the domain are not checked.",
            "Impermeability of the wall condition of S. Adami, X. Y. Hu, N. A. Adams, J. Comput. Phys. 231 (2012) "
            "7057-7075 (no fluid particle may cross a wall)",
            {}};
  }
  FieldUse fields() const override {
    FieldUse u;
    u.reads = {V("x"), I("wall")};
    return u;
  }
  std::vector<std::string> names() const override { return {"wall_penetration", "wall_penetration_max"}; }
  void sample(const MetricContext<D>& c) override {
    const Vec<D>* x = c.vector("x");
    const int* wall = c.integer("wall");
    const Index n = c.n();
    const Domain<D>& dom = *c.domain;
    std::array<bool, D> lo{}, hi{};
    for (Index i = 0; i < n; ++i)
      if (wall[i])
        for (int k = 0; k < D; ++k) {
          lo[k] = lo[k] || x[i][k] < dom.lo[k];
          hi[k] = hi[k] || x[i][k] > dom.hi[k];
        }
    long cnt = 0;
    for (Index i = 0; i < n; ++i) {
      if (wall[i]) continue;
      bool out = false;
      for (int k = 0; k < D; ++k) out = out || (lo[k] && x[i][k] < dom.lo[k]) || (hi[k] && x[i][k] > dom.hi[k]);
      cnt += out;
    }
    now_ = static_cast<double>(cnt);
    max_ = std::max(max_, now_);
  }
  std::vector<double> values() const override { return {now_, max_}; }

 private:
  double now_ = 0, max_ = 0;
};

}  // namespace
MENISCUS_REGISTER_METRIC(HydrostaticPressure);
MENISCUS_REGISTER_METRIC(WallPenetration);
}  // namespace meniscus::walls
