// Initial velocity of a drop's small-amplitude shape mode: Lamb's potential flow (Hydrodynamics, 1932,
// secs. 275 and 292), the field whose period Lamb's formula gives. The Morris/Adami field
// (oscillating_drop) is rotational and excites the drop at a large amplitude; this one starts the
// linear mode itself.
#include <meniscus/error.hpp>
#include <meniscus/registry.hpp>

#include <cmath>

namespace meniscus {
namespace {

template <int D>
class DropMode : public Initializer<D> {
 public:
  explicit DropMode(const Params& p) : n_(static_cast<int>(p.num("n"))), U_(p.num("U")), R_(p.num("R")) {
    const auto c = p.vec("center");
    for (int k = 0; k < D; ++k) c_[k] = k < static_cast<int>(c.size()) ? c[k] : 0.0;
    if (D == 3 && n_ != 2)
      throw InputError("", "/n", "mode n = 2 in 3D (the axisymmetric P2 mode about z)", std::to_string(n_));
  }
  static PluginInfo info() {
    return {PluginKind::Initializer, "drop_mode",
            "Potential flow of the linear shape mode n of a drop of radius R about `center`, scaled so that the radial "
            "velocity of the surface is U cos(n theta) (2D, theta from the x axis) or U P2(cos theta) (3D, n = 2 only, "
            "theta from the z axis). 2D inside: u_r = U (r/R)^(n-1) cos(n theta), u_theta = -U (r/R)^(n-1) sin(n theta); "
            "outside: u_r = U (R/r)^(n+1) cos(n theta), u_theta = U (R/r)^(n+1) sin(n theta). 3D inside: "
            "u = U/(2R) (-x, -y, 2z); outside: the gradient of -(U R/3) (R/r)^3 P2(cos theta). The normal velocity is "
            "continuous across r = R, the tangential one jumps (a vortex sheet, smoothed by the viscosity). The drop "
            "then deforms by a = U/omega: keep U/(omega R) to a few per cent for the linear period. Apply it to the "
            "drop and the surrounding fluid alike.",
            "H. Lamb, Hydrodynamics, 6th ed. (1932) secs. 275 (2D) and 292 (3D)",
            {P("n", ParamType::Integer, "mode number (2D: n >= 2; 3D: 2)").min(2).def(2),
             P("U", ParamType::Number, "radial surface velocity amplitude").unit("m/s").def(0.1),
             P("R", ParamType::Number, "drop radius").unit("m").min(0, true).def(0.2),
             P("center", ParamType::Vector, "centre of the drop (missing components are 0)").unit("m").def(json::array({0.5, 0.5}))}};
  }
  void apply(const Vec<D>& x, Vec<D>& v) const override {
    Vec<D> d = x - c_;
    v.setZero();
    const double r = d.norm();
    if constexpr (D == 2) {
      const double th = std::atan2(d[1], d[0]);
      const double ur_scale = r < R_ ? std::pow(r / R_, n_ - 1) : std::pow(R_ / r, n_ + 1);
      const double ur = U_ * ur_scale * std::cos(n_ * th);
      const double ut = (r < R_ ? -1.0 : 1.0) * U_ * ur_scale * std::sin(n_ * th);
      v[0] = ur * std::cos(th) - ut * std::sin(th);
      v[1] = ur * std::sin(th) + ut * std::cos(th);
    } else {
      if (r < R_) {
        v = U_ / (2 * R_) * Vec<D>(-d[0], -d[1], 2 * d[2]);  // grad of (U/(2R)) r^2 P2(cos theta)
      } else {
        // grad of -(U R^4/6) (3 z^2 r^-5 - r^-3)
        const double r2 = r * r, r5 = r2 * r2 * r, r7 = r5 * r2, z = d[2], k = -U_ * std::pow(R_, 4) / 6;
        v[0] = k * (3 * d[0] / r5 - 15 * d[0] * z * z / r7);
        v[1] = k * (3 * d[1] / r5 - 15 * d[1] * z * z / r7);
        v[2] = k * (9 * z / r5 - 15 * z * z * z / r7);
      }
    }
  }

 private:
  int n_;
  double U_, R_;
  Vec<D> c_ = Vec<D>::Zero();
};
MENISCUS_REGISTER_INITIALIZER(DropMode);

}  // namespace
}  // namespace meniscus
