// Single-mode interface metrics for a nearly flat interface y = eta(x) between two fluids, periodic
// along x (axis 0), its normal along the last axis (y in 2D): the capillary wave (against Prosperetti's
// exact solution) and the Rayleigh-Taylor growth rate (against the inviscid dispersion relation with
// surface tension). Both measure the amplitude of the mode cos(k (x - x0)) of the interface by the
// volume integral of interface_mode.hpp, not by locating the interface; the growth-rate fit shared
// with the kelvin_helmholtz metric is defined here.
#include "interface_mode.hpp"

#include "prosperetti.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace meniscus {
namespace single_mode {

double fit_growth_rate(const std::vector<double>& t_in, const std::vector<double>& la_in, Growth shape) {
  std::vector<double> t, la;
  for (std::size_t i = 0; i < t_in.size() && i < la_in.size(); ++i)
    if (std::isfinite(la_in[i]) && (shape != Growth::Sinh || t_in[i] > 0)) {
      t.push_back(t_in[i]);
      la.push_back(la_in[i]);
    }
  const std::size_t m = t.size();
  if (m < 3) return NAN;
  const double span = t.back() - t.front();
  if (!(span > 0)) return NAN;
  if (shape == Growth::Exp) {  // straight line ln a = ln A + n t
    double mt = 0, ml = 0;
    for (std::size_t i = 0; i < m; ++i) { mt += t[i]; ml += la[i]; }
    mt /= static_cast<double>(m);
    ml /= static_cast<double>(m);
    double stl = 0, stt = 0;
    for (std::size_t i = 0; i < m; ++i) { stl += (t[i] - mt) * (la[i] - ml); stt += (t[i] - mt) * (t[i] - mt); }
    return stl / stt;
  }
  auto lncosh = [](double x) { x = std::abs(x); return x + std::log1p(std::exp(-2 * x)) - std::log(2.0); };
  // ln sinh(n t) - ln n (the ln n goes into ln A): ln t at n = 0, the limit
  auto lnsinh = [](double n, double tt) {
    const double x = n * tt;
    return x > 1e-8 ? x + std::log1p(-std::exp(-2 * x)) - std::log(2.0) - std::log(n) : std::log(tt);
  };
  auto f = [&](double n, double tt) { return shape == Growth::Cosh ? lncosh(n * tt) : lnsinh(n, tt); };
  auto sse = [&](double n) {
    double mean = 0;
    for (std::size_t i = 0; i < m; ++i) mean += la[i] - f(n, t[i]);
    mean /= static_cast<double>(m);
    double s = 0;
    for (std::size_t i = 0; i < m; ++i) {
      const double r = la[i] - f(n, t[i]) - mean;
      s += r * r;
    }
    return s;
  };
  const double hi = 50.0 / std::max(span, t.back());
  const int K = 400;
  int best = 0;
  double sb = sse(0);
  for (int q = 1; q <= K; ++q) {
    const double s = sse(hi * q / K);
    if (s < sb) { sb = s; best = q; }
  }
  double lo = hi * std::max(0, best - 1) / K, up = hi * std::min(K, best + 1) / K;
  const double gr = 0.5 * (std::sqrt(5.0) - 1);
  double x1 = up - gr * (up - lo), x2 = lo + gr * (up - lo), f1 = sse(x1), f2 = sse(x2);
  for (int it = 0; it < 60; ++it) {
    if (f1 < f2) { up = x2; x2 = x1; f2 = f1; x1 = up - gr * (up - lo); f1 = sse(x1); }
    else { lo = x1; x1 = x2; f1 = f2; x2 = lo + gr * (up - lo); f2 = sse(x2); }
  }
  return 0.5 * (lo + up);
}

}  // namespace single_mode

namespace {

using T = ParamType;
using single_mode::check_pair;
using single_mode::interface_mode;
using single_mode::Mode;
using single_mode::wavelength_or_domain;

// ------------------------------------------------------------------------------------------------
template <int D>
class CapillaryWave : public Metric<D> {
 public:
  explicit CapillaryWave(const Params& p)
      : below_(p.integer("below")), above_(p.integer("above")), lambda_(p.has("wavelength") ? p.num("wavelength") : -1),
        x0_(p.num("x0")), a0_given_(p.has("a0") ? p.num("a0") : -1) {}
  static PluginInfo info() {
    return {PluginKind::Metric, "capillary_wave",
            "Small-amplitude capillary wave y = a(t) cos(k (x - x0)) between fluid `below` and fluid `above`, periodic "
            "along x, both at rest at t = 0, against Prosperetti's exact linear solution for equal kinematic viscosities "
            "(rho, nu, sigma from the scene's fluids; an InputError if the two nu differ). a(t) is the signed cos mode of "
            "the interface from the volume integral a = (1/L) (sum_below - sum_above) (m/rho0) cos(k (x - x0)) over the "
            "fluid particles (exact for a flat bottom and top; see plugins/metrics/interface_mode.hpp). a0 = the parameter, "
            "or the first sample's a (the mode content of the lattice staircase, which the linear dynamics evolve like any "
            "other initial amplitude). Values: a_over_a0 = a/a0 now, a_exact_over_a0 = Prosperetti's a(t)/a0 now, "
            "amplitude_rms_err = sqrt(mean over the samples so far of ((a - a_exact)/a0)^2) (the benchmark's figure of merit "
            "when the run ends at omega0 t = 25), a0 = the amplitude used. Prosperetti assumes unbounded fluids: keep the "
            "walls at least lambda/2 from the interface (tanh(k d) > 0.996).",
            "A. Prosperetti, Motion of two superposed viscous fluids, Phys. Fluids 24 (1981) 1217-1223; S. Popinet, "
            "S. Zaleski, Int. J. Numer. Meth. Fluids 30 (1999) 775-793, sec. 5 (the benchmark and the RMS measure); "
            "Faddeeva function: J. A. C. Weideman, SIAM J. Numer. Anal. 31 (1994) 1497-1518",
            {P("below", T::Integer, "index of the fluid below the interface (filling y < eta)").min(0).def(1),
             P("above", T::Integer, "index of the fluid above the interface").min(0).def(0),
             P("wavelength", T::Number, "wavelength lambda = 2 pi/k (default: the domain length along x; the domain must "
                                        "hold a whole number of wavelengths)").unit("m").min(0, true).optional(),
             P("x0", T::Number, "x of a crest of the initial interface").unit("m").def(0.0),
             P("a0", T::Number, "initial amplitude for the normalisation (default: the first sample's measured a)")
                 .unit("m").min(0, true).optional()}};
  }
  std::vector<std::string> names() const override { return {"a_over_a0", "a_exact_over_a0", "amplitude_rms_err", "a0"}; }
  void sample(const MetricContext<D>& c) override {
    check_pair(*c.phases, below_, above_, "capillary_wave");
    const double k = 2 * kPi / wavelength_or_domain(lambda_, c.domain->length()[0]);
    if (!exact_) {
      const double nb = c.phases->nu[below_], na = c.phases->nu[above_];
      if (std::abs(nb - na) > 1e-12 * std::max(nb, na))
        throw InputError("", "/fluids", "equal kinematic viscosities for metric 'capillary_wave' (Prosperetti's solution)",
                         "nu = " + std::to_string(nb) + " (below) and " + std::to_string(na) + " (above)");
      exact_ = std::make_unique<ProsperettiWave>(k, nb, c.phases->rho0[below_], c.phases->rho0[above_],
                                                 c.phases->sigma_of(below_, above_));
      t0_ = c.t;
    }
    const double a = interface_mode(c, below_, above_, k, x0_).c;
    if (!(a0_ > 0)) a0_ = a0_given_ > 0 ? a0_given_ : a;
    ratio_ = a / a0_;
    exact_now_ = (*exact_)(c.t - t0_);
    const double e = ratio_ - exact_now_;  // (a - a_exact)/a0
    sum_e2_ += e * e;
    ++n_;
  }
  std::vector<double> values() const override {
    return {ratio_, exact_now_, n_ > 0 ? std::sqrt(sum_e2_ / n_) : NAN, a0_};
  }

 private:
  int below_, above_;
  double lambda_, x0_, a0_given_;
  std::unique_ptr<ProsperettiWave> exact_;
  double t0_ = 0, a0_ = NAN, ratio_ = NAN, exact_now_ = NAN, sum_e2_ = 0;
  long n_ = 0;
};
MENISCUS_REGISTER_METRIC(CapillaryWave);

// ------------------------------------------------------------------------------------------------
template <int D>
class GrowthRate : public Metric<D> {
 public:
  explicit GrowthRate(const Params& p)
      : below_(p.integer("below")), above_(p.integer("above")), g_(p.num("g")),
        lambda_(p.has("wavelength") ? p.num("wavelength") : -1), x0_(p.num("x0")), a_fit_max_(p.num("a_fit_max")),
        t_fit_min_(p.num("t_fit_min")) {}
  static PluginInfo info() {
    return {PluginKind::Metric, "growth_rate",
            "Rayleigh-Taylor instability of a single mode: fluid `above` resting on fluid `below` under gravity g (downwards "
            "along y), periodic along x, interface y = a cos(k (x - x0)). a(t) = |mode k| of the interface from the volume "
            "integral of plugins/metrics/interface_mode.hpp (cos and sin parts, so a drift along x does not matter); a0 = the "
            "first sample's a. growth_rate n = least-squares fit of ln a(t) = ln A + ln cosh(n t) (the linear solution from "
            "rest; ln cosh, not a straight line, so the start-up is not mistaken for slow growth) over the samples with "
            "t >= t_fit_min up to the first with a > a_fit_max lambda (the linear phase); NaN with fewer than 3 samples. "
            "growth_rate_exact from the inviscid linear dispersion relation n^2 = A g k - sigma k^3/(rho_above + rho_below), "
            "A = (rho_above - rho_below)/(rho_above + rho_below), rho0 and sigma from the scene: sqrt(n^2) if n^2 > 0, else "
            "0 (stable: a oscillates at omega = sqrt(-n^2)); growth_rate_rel_err = |n - n_exact|/n_exact (NaN when "
            "stable). growth_rate_vpf = -nu k^2 + sqrt(nu^2 k^4 + n^2), nu = (mu_above + mu_below)/(rho_above + rho_below), "
            "the viscous-potential-flow estimate of the viscous growth (Joseph, Belanger & Beavers 1999; 0 when n^2 <= 0), "
            "which is what a viscous scheme should approach (walls at distance d lower n^2 by a further factor ~tanh(k d)). "
            "a_over_a0 = a/a0 now, a_max_over_a0 = the largest a/a0 so far (at most ~1 when stable), "
            "n2_exact = n^2.",
            "S. Chandrasekhar, Hydrodynamic and Hydromagnetic Stability (1961) ch. X, sec. 92 (surface tension: "
            "n^2 = g k (rho_2 - rho_1)/(rho_1 + rho_2) - k^3 sigma/(rho_1 + rho_2)); cut-off k_c = sqrt(g (rho_h - rho_l)/sigma); "
            "D. D. Joseph, J. Belanger, G. S. Beavers, Int. J. Multiphase Flow 25 (1999) 1263-1303 (viscous potential flow)",
            {P("below", T::Integer, "index of the (light) fluid below the interface").min(0).def(0),
             P("above", T::Integer, "index of the (heavy) fluid above the interface").min(0).def(1),
             P("g", T::Number, "magnitude of the gravity (the scene's gravity points along -y)").unit("m/s^2").min(0),
             P("wavelength", T::Number, "wavelength lambda = 2 pi/k (default: the domain length along x)").unit("m").min(0, true).optional(),
             P("x0", T::Number, "x of a crest of the initial interface").unit("m").def(0.0),
             P("a_fit_max", T::Number, "end of the linear phase: fit while a <= a_fit_max lambda (k a <= 2 pi a_fit_max)")
                 .unit("lambda").min(0, true).def(0.05),
             P("t_fit_min", T::Number, "start of the fit").unit("s").min(0).def(0.0)}};
  }
  std::vector<std::string> names() const override {
    return {"growth_rate", "growth_rate_exact", "growth_rate_rel_err", "growth_rate_vpf", "a_over_a0", "a_max_over_a0", "n2_exact"};
  }
  void sample(const MetricContext<D>& c) override {
    check_pair(*c.phases, below_, above_, "growth_rate");
    lambda_used_ = wavelength_or_domain(lambda_, c.domain->length()[0]);
    const double k = 2 * kPi / lambda_used_;
    if (first_) {
      const double rh = c.phases->rho0[above_], rl = c.phases->rho0[below_];
      const double A = (rh - rl) / (rh + rl);
      n2_ = A * g_ * k - c.phases->sigma_of(below_, above_) * k * k * k / (rh + rl);  // n^2 = A g k - sigma k^3/(rho_h + rho_l)
      const double nu = (rh * c.phases->nu[above_] + rl * c.phases->nu[below_]) / (rh + rl);
      const double nk2 = nu * k * k;
      vpf_ = n2_ > 0 ? -nk2 + std::sqrt(nk2 * nk2 + n2_) : 0.0;  // n^2 + 2 nu k^2 n - n0^2 = 0 (viscous potential flow)
      t0_ = c.t;
    }
    const Mode md = interface_mode(c, below_, above_, k, x0_);
    const double a = std::hypot(md.c, md.s);
    if (first_) { a0_ = a; first_ = false; }
    ratio_ = a / a0_;
    amax_ = std::max(amax_, ratio_);
    if (a > a_fit_max_ * lambda_used_) linear_ = false;
    if (linear_ && c.t - t0_ >= t_fit_min_ - 1e-12 && a > 0) {
      ts_.push_back(c.t - t0_);
      la_.push_back(std::log(a));
    }
  }
  std::vector<double> values() const override {
    const double n = single_mode::fit_growth_rate(ts_, la_, single_mode::Growth::Cosh);
    const double ne = n2_ > 0 ? std::sqrt(n2_) : 0.0;
    return {n, ne, ne > 0 ? std::abs(n - ne) / ne : NAN, vpf_, ratio_, amax_, n2_};
  }

 private:
  int below_, above_;
  double g_, lambda_, x0_, a_fit_max_, t_fit_min_;
  bool first_ = true, linear_ = true;
  double lambda_used_ = NAN, n2_ = NAN, vpf_ = NAN, t0_ = 0, a0_ = NAN, ratio_ = NAN, amax_ = 0;
  std::vector<double> ts_, la_;
};
MENISCUS_REGISTER_METRIC(GrowthRate);

}  // namespace
}  // namespace meniscus
