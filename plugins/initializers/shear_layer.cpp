// Initial velocity of a plane shear layer (Kelvin-Helmholtz): a uniform stream along x plus the
// potential flow of one small interface mode.
#include <meniscus/registry.hpp>

#include <cmath>

namespace meniscus {
namespace {

template <int D>
class ShearLayer : public Initializer<D> {
 public:
  explicit ShearLayer(const Params& p)
      : U_(p.num("U")), v0_(p.num("v0")), k_(2 * kPi / p.num("wavelength")), y0_(p.num("y0")), x0_(p.num("x0")) {}
  static PluginInfo info() {
    return {PluginKind::Initializer, "shear_layer",
            "A uniform stream u = U along x (axis 0) plus the irrotational, divergence-free velocity of one mode of a "
            "vortex sheet at y = y0 (y the last axis): below, u' = v0 exp(k (y - y0)) cos(k (x - x0)), v' = v0 exp(k (y - y0)) "
            "sin(k (x - x0)); above, u' = -v0 exp(-k (y - y0)) cos(k (x - x0)), v' = v0 exp(-k (y - y0)) sin(k (x - x0)); "
            "k = 2 pi/wavelength. The normal velocity v' is continuous across y = y0 (v' = v0 sin(k (x - x0)) there), the "
            "tangential one jumps by 2 v0 cos(k (x - x0)). Give each stream's region its own U and the same v0, wavelength, "
            "y0, x0. For a flat interface (eta = 0 at t = 0) the inviscid linear theory gives eta(t) = (v0/n) sinh(n t) "
            "sin(k (x - x0 - c t)) with n the growth rate of the dispersion relation and c the density-weighted mean "
            "speed of the streams (see the kelvin_helmholtz metric); v0 = 0 gives the plain stream.",
            "S. Chandrasekhar, Hydrodynamic and Hydromagnetic Stability (1961) ch. XI, secs. 100-101",
            {P("U", ParamType::Number, "speed of the stream along x").unit("m/s").def(0.0),
             P("v0", ParamType::Number, "amplitude of the normal velocity of the interface mode").unit("m/s").def(0.0),
             P("wavelength", ParamType::Number, "wavelength of the mode").unit("m").min(0, true).def(1.0),
             P("y0", ParamType::Number, "level of the (undisturbed) interface").unit("m").def(0.0),
             P("x0", ParamType::Number, "x where the interface's normal velocity crosses zero upwards").unit("m").def(0.0)}};
  }
  void apply(const Vec<D>& x, Vec<D>& v) const override {
    const double y = x[D - 1] - y0_, th = k_ * (x[0] - x0_);
    const double e = std::exp(-k_ * std::abs(y));
    v.setZero();
    v[0] = U_ + (y < 0 ? 1.0 : -1.0) * v0_ * e * std::cos(th);
    v[D - 1] = v0_ * e * std::sin(th);
  }

 private:
  double U_, v0_, k_, y0_, x0_;
};
MENISCUS_REGISTER_INITIALIZER(ShearLayer);

}  // namespace
}  // namespace meniscus
