// Kelvin-Helmholtz instability of one interface mode with surface tension: the growth rate fitted in
// the linear phase against the inviscid dispersion relation, the drift speed of the mode, the
// Richardson number of the scene and whether the amplitude grows at all.
#include "interface_mode.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace meniscus {
namespace {

using T = ParamType;
namespace sm = single_mode;

template <int D>
class KelvinHelmholtz : public Metric<D> {
 public:
  explicit KelvinHelmholtz(const Params& p)
      : below_(p.integer("below")), above_(p.integer("above")), u_below_(p.num("u_below")), u_above_(p.num("u_above")),
        lambda_(p.has("wavelength") ? p.num("wavelength") : -1), x0_(p.num("x0")),
        shape_(p.str("start") == "velocity" ? sm::Growth::Sinh : sm::Growth::Cosh), a_fit_max_(p.num("a_fit_max")),
        t_fit_min_(p.num("t_fit_min")), v0_(p.has("v0") ? p.num("v0") : -1), a0_given_(p.has("a0") ? p.num("a0") : -1) {
    if (shape_ == sm::Growth::Sinh && !(v0_ > 0) && !(a0_given_ > 0))
      throw InputError("", "/v0", "v0 (the shear_layer initializer's v0) or a0 for metric 'kelvin_helmholtz' with start = velocity",
                       "neither");
  }
  static PluginInfo info() {
    return {PluginKind::Metric, "kelvin_helmholtz",
            "Kelvin-Helmholtz instability of a single mode with surface tension: fluid `below` streaming at u_below and "
            "fluid `above` at u_above along x (axis 0), periodic along x, interface y = a cos(k (x - x0 - c t)), no "
            "gravity. a(t) = |mode k| of the interface from the volume integral of plugins/metrics/interface_mode.hpp "
            "(cos and sin parts: the mode drifts along x). Linear inviscid theory of the vortex sheet (Chandrasekhar 1961, "
            "sec. 101, g = 0): n^2 = k^2 rho_b rho_a (u_a - u_b)^2/(rho_a + rho_b)^2 - sigma k^3/(rho_a + rho_b), the "
            "mode drifting at c = (rho_b u_b + rho_a u_a)/(rho_a + rho_b); unstable iff the Richardson number "
            "Ri = sigma k (rho_a + rho_b)/(rho_a rho_b (u_a - u_b)^2) < 1 (Shadloo & Yildiz 2011). From a displaced "
            "interface with each fluid streaming uniformly (start = displacement; the velocity jump's normal component "
            "is projected out by the pressure at once) a(t) = a0 cosh(n t); from a flat interface with the potential "
            "velocity of the shear_layer initializer (start = velocity) a(t) = (v0/n) sinh(n t). growth_rate = "
            "least-squares fit of ln a = ln A + ln cosh(n t) (or ln sinh(n t)) over the samples with t >= t_fit_min up to "
            "the first with a > a_fit_max lambda (the linear phase), as for growth_rate; NaN with fewer than 3 samples. "
            "growth_rate_exact = sqrt(n^2) if n^2 > 0, else 0 (stable: a oscillates at omega = sqrt(-n^2)); "
            "growth_rate_rel_err = |n - n_exact|/n_exact (NaN when stable); richardson = Ri; n2_exact = n^2. "
            "phase_speed = least-squares slope (weights a^2) of the crest position x0 + arg(mode)/k (unwrapped) over the "
            "fitted samples against phase_speed_exact = c (meaningful while the mode grows). a = the amplitude now, a_over_a0 = a/a0, "
            "a_max_over_a0 = the largest a/a0 so far (at most ~1 when stable: from a displaced start a = a0 |cos(omega t)|), "
            "a0 = the parameter, else the first sample's a (start = displacement) or v0/sqrt(|n^2|) (start = velocity; "
            "then a/a0 = sinh(n t), or |sin(omega t)| when stable; the rate without surface tension when |n^2| is below "
            "1e-6 of it, Ri = 1). a_exact_over_a0 = that linear inviscid a(t)/a0 now: cosh(n t) or |cos(omega t)| "
            "(displacement); (v0/a0) times sinh(n t)/n, |sin(omega t)|/omega or t (Ri = 1) (velocity). Not in the "
            "reference: viscosity, which besides damping the mode by ~nu k^2 diffuses the sheet into a "
            "layer of vorticity thickness delta = sqrt(4 pi nu t), and any finite thickness of the layer lowers n by "
            "~(2/3) k delta for k delta << 1 (Rayleigh's broken-line profile); walls at distances d_b, d_a (rho -> "
            "rho coth(k d) in the dynamic condition: for k d = pi on both sides n^2 rises by 0.4% of the surface-tension "
            "term).",
            "S. Chandrasekhar, Hydrodynamic and Hydromagnetic Stability (1961) ch. XI, secs. 100-101 (vortex sheet with "
            "surface tension); M. S. Shadloo, M. Yildiz, Numerical modeling of Kelvin-Helmholtz instability using smoothed "
            "particle hydrodynamics, Int. J. Numer. Meth. Engng 87 (2011) 988-1006 (the Richardson number, the SPH setup); "
            "Lord Rayleigh, Proc. London Math. Soc. 11 (1880) 57-70 (the broken-line shear layer)",
            {P("below", T::Integer, "index of the fluid below the interface (filling y < eta)").min(0).def(0),
             P("above", T::Integer, "index of the fluid above the interface").min(0).def(1),
             P("u_below", T::Number, "stream speed of the fluid below, along x").unit("m/s"),
             P("u_above", T::Number, "stream speed of the fluid above, along x").unit("m/s"),
             P("wavelength", T::Number, "wavelength lambda = 2 pi/k (default: the domain length along x)").unit("m").min(0, true).optional(),
             P("x0", T::Number, "x of a crest of the initial interface (start = displacement), or where its normal "
                                "velocity crosses zero upwards (start = velocity)").unit("m").def(0.0),
             P("start", T::String, "the initial state, for the shape of the fit: displacement (cosh) or velocity (sinh)")
                 .def("displacement").choices({"displacement", "velocity"}),
             P("a_fit_max", T::Number, "end of the linear phase: fit while a <= a_fit_max lambda (k a <= 2 pi a_fit_max)")
                 .unit("lambda").min(0, true).def(0.05),
             P("t_fit_min", T::Number, "start of the fit (time since the first sample)").unit("s").min(0).def(0.0),
             P("v0", T::Number, "start = velocity: the normal-velocity amplitude v0 of the shear_layer initializer")
                 .unit("m/s").min(0, true).optional(),
             P("a0", T::Number, "amplitude for a_over_a0 and a_max_over_a0 (default: the first sample's a for start = "
                                "displacement, v0/sqrt(|n^2|) for start = velocity)").unit("m").min(0, true).optional()}};
  }
  std::vector<std::string> names() const override {
    return {"growth_rate", "growth_rate_exact", "growth_rate_rel_err", "richardson", "n2_exact", "phase_speed",
            "phase_speed_exact", "a", "a_over_a0", "a_exact_over_a0", "a_max_over_a0"};
  }
  void sample(const MetricContext<D>& c) override {
    sm::check_pair(*c.phases, below_, above_, "kelvin_helmholtz");
    lambda_used_ = sm::wavelength_or_domain(lambda_, c.domain->length()[0]);
    const double k = 2 * kPi / lambda_used_;
    if (first_) {
      const double rb = c.phases->rho0[below_], ra = c.phases->rho0[above_], sigma = c.phases->sigma_of(below_, above_);
      const double du = u_above_ - u_below_;
      n02_ = k * k * rb * ra * du * du / ((ra + rb) * (ra + rb));  // without surface tension
      n2_ = n02_ - sigma * k * k * k / (ra + rb);
      ri_ = du != 0 ? sigma * k * (ra + rb) / (ra * rb * du * du) : std::numeric_limits<double>::infinity();
      c_exact_ = (rb * u_below_ + ra * u_above_) / (ra + rb);
      t0_ = c.t;
    }
    const sm::Mode md = sm::interface_mode(c, below_, above_, k, x0_);
    a_ = std::hypot(md.c, md.s);
    if (first_) {
      // the linear amplitude scale: a0 cosh(n t) from a displaced start; (v0/n) sinh(n t), or (v0/omega) sin(omega t)
      // when stable, from the velocity start
      const double rate = std::abs(n2_) > 1e-6 * n02_ ? std::sqrt(std::abs(n2_)) : std::sqrt(n02_);
      a0_ = a0_given_ > 0 ? a0_given_ : shape_ == sm::Growth::Sinh ? v0_ / rate : a_;
      first_ = false;
    }
    ratio_ = a_ / a0_;
    amax_ = std::max(amax_, ratio_);
    exact_ = exact_ratio(c.t - t0_);
    if (a_ > a_fit_max_ * lambda_used_) linear_ = false;
    const double t = c.t - t0_;
    if (linear_ && t >= t_fit_min_ - 1e-12 && a_ > 0) {
      // crest at x0 + phi/k, phi = arg(c + i s), unwrapped against the previous fitted sample
      double phi = std::atan2(md.s, md.c);
      if (!xs_.empty()) {
        const double prev = (xs_.back() - x0_) * k;
        phi += 2 * kPi * std::round((prev - phi) / (2 * kPi));
      }
      ts_.push_back(t);
      la_.push_back(std::log(a_));
      xs_.push_back(x0_ + phi / k);
      ws_.push_back(a_ * a_);  // the phase's noise ~ 1/a
    }
  }
  std::vector<double> values() const override {
    const double n = sm::fit_growth_rate(ts_, la_, shape_);
    const double ne = n2_ > 0 ? std::sqrt(n2_) : 0.0;
    return {n, ne, ne > 0 ? std::abs(n - ne) / ne : NAN, ri_, n2_, slope(ts_, xs_, ws_), c_exact_, a_, ratio_, exact_, amax_};
  }

 private:
  // The linear inviscid a(t)/a0 of the start: cosh(n t) or |cos(omega t)| (displacement), sinh(n t) or
  // |sin(omega t)| (velocity, a0 = v0/sqrt(|n^2|)); for a given a0 the latter scaled by v0/(a0 rate).
  double exact_ratio(double t) const {
    const double r = std::sqrt(std::abs(n2_));
    if (shape_ == sm::Growth::Cosh) return n2_ >= 0 ? std::cosh(r * t) : std::abs(std::cos(r * t));
    if (!(v0_ > 0)) return NAN;
    const double lin = std::abs(n2_) > 1e-6 * n02_ ? (n2_ > 0 ? std::sinh(r * t) : std::abs(std::sin(r * t))) / r : t;
    return v0_ * lin / a0_;
  }

  // Weighted least-squares slope of x(t).
  static double slope(const std::vector<double>& t, const std::vector<double>& x, const std::vector<double>& w) {
    const std::size_t m = t.size();
    if (m < 3) return NAN;
    double sw = 0, mt = 0, mx = 0;
    for (std::size_t i = 0; i < m; ++i) { sw += w[i]; mt += w[i] * t[i]; mx += w[i] * x[i]; }
    if (!(sw > 0)) return NAN;
    mt /= sw;
    mx /= sw;
    double stx = 0, stt = 0;
    for (std::size_t i = 0; i < m; ++i) { stx += w[i] * (t[i] - mt) * (x[i] - mx); stt += w[i] * (t[i] - mt) * (t[i] - mt); }
    return stt > 0 ? stx / stt : NAN;
  }

  int below_, above_;
  double u_below_, u_above_, lambda_, x0_;
  sm::Growth shape_;
  double a_fit_max_, t_fit_min_, v0_, a0_given_;
  bool first_ = true, linear_ = true;
  double lambda_used_ = NAN, n02_ = NAN, n2_ = NAN, ri_ = NAN, c_exact_ = NAN, t0_ = 0, a0_ = NAN, a_ = NAN, ratio_ = NAN, exact_ = NAN, amax_ = 0;
  std::vector<double> ts_, la_, xs_, ws_;
};
MENISCUS_REGISTER_METRIC(KelvinHelmholtz);

}  // namespace
}  // namespace meniscus
