// Droplet metrics: Laplace pressure jump (static, square and density-ratio droplets), droplet shape
// relaxation (square droplet) and the mode-2 oscillation period (oscillating droplet).
//
// All three locate the drop by the centre of mass of the inner phase, computed periodic-aware: a
// first estimate from the circle-mapped (angular) mean on each periodic axis, then refined by the mean
// minimum-image separation from that estimate. This is exact for any drop smaller than half the box
// on each periodic axis (it may straddle the periodic boundary); it is meaningless for an inner phase
// that spans a whole periodic axis (a band).
#include <meniscus/error.hpp>
#include <meniscus/registry.hpp>

#include "viscous_drop_mode.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace meniscus {
namespace {

using T = ParamType;

void check_phases(const PhaseTable& ph, int inner, int outer, const char* metric) {
  if (inner >= ph.size() || outer >= ph.size() || inner == outer)
    throw InputError("", "/metrics", std::string("two different fluid indices below ") + std::to_string(ph.size()) +
                                         " for metric '" + metric + "' (inner, outer)",
                     std::to_string(inner) + ", " + std::to_string(outer));
}

// Periodic-aware centre of mass of the particles of `phase` (see the file comment). Returns false when
// the phase has no particle.
template <int D>
bool phase_centre(const MetricContext<D>& c, int phase, Vec<D>& out) {
  const Vec<D>* x = c.vector("x");
  const double* m = c.scalar("m");
  const int* ph = c.integer("phase");
  const Domain<D>& dom = *c.domain;
  const Vec<D> L = dom.length();
  Vec<D> sx = Vec<D>::Zero(), sc = Vec<D>::Zero(), ss = Vec<D>::Zero();
  double M = 0;
  for (Index i = 0; i < c.n(); ++i) {
    if (ph[i] != phase) continue;
    M += m[i];
    for (int k = 0; k < D; ++k) {
      if (dom.periodic[k]) {
        const double th = 2 * kPi * (x[i][k] - dom.lo[k]) / L[k];  // theta = 2 pi (x - lo)/L
        sc[k] += m[i] * std::cos(th);
        ss[k] += m[i] * std::sin(th);
      } else {
        sx[k] += m[i] * x[i][k];
      }
    }
  }
  if (!(M > 0)) return false;
  Vec<D> c0;
  for (int k = 0; k < D; ++k) {
    if (dom.periodic[k]) {
      double th = std::atan2(ss[k], sc[k]);
      if (th < 0) th += 2 * kPi;
      c0[k] = dom.lo[k] + th / (2 * kPi) * L[k];
    } else {
      c0[k] = sx[k] / M;
    }
  }
  dom.wrap(c0);
  Vec<D> d = Vec<D>::Zero();  // refine: c = c0 + sum m sep(x, c0) / M
  for (Index i = 0; i < c.n(); ++i)
    if (ph[i] == phase) d += m[i] * dom.separation(x[i], c0);
  out = c0 + d / M;
  dom.wrap(out);
  return true;
}

template <int D>
Index count_phase(const MetricContext<D>& c, int phase) {
  const int* ph = c.integer("phase");
  Index n = 0;
  for (Index i = 0; i < c.n(); ++i) n += ph[i] == phase;
  return n;
}

// Radius of the circle (2D) or sphere (3D) of the given area/volume.
template <int D>
double equivalent_radius(double measure) {
  return D == 2 ? std::sqrt(measure / kPi) : std::cbrt(3 * measure / (4 * kPi));
}

// ------------------------------------------------------------------------------------------------
template <int D>
class LaplacePressure : public Metric<D> {
 public:
  explicit LaplacePressure(const Params& p)
      : inner_(p.integer("inner")), outer_(p.integer("outer")), margin_(p.has("margin") ? p.num("margin") : -1),
        t_avg_(p.has("t_average") ? p.num("t_average") : -1), window_(p.has("window") ? p.num("window") : -1) {}
  static PluginInfo info() {
    return {PluginKind::Metric, "laplace_pressure",
            "Pressure jump across a drop of fluid `inner` in fluid `outer`. The drop's equivalent radius R_eq = sqrt(A/pi) "
            "comes from its current area A = sum m/rho over the inner particles (3D: the sphere of volume sum m/rho), and "
            "its centre is the inner phase's centre of mass (periodic-aware; the drop may straddle a periodic boundary but "
            "must be smaller than half the box). Values: dp = mean p of inner particles closer than R_eq - margin to the "
            "centre minus mean p of outer particles farther than R_eq + margin; dp_exact = sigma/R_eq (2D) or 2 sigma/R_eq "
            "(3D), sigma from the scene's surface_tension between the two fluids; dp_rel_err = |dp - dp_exact|/dp_exact; "
            "max_speed = max |v| over all particles; spurious_ca = mu max|v| / sigma, the capillary number of the spurious "
            "currents with mu = rho0_outer nu_outer; spurious_ca_max_late = the largest spurious_ca of the samples in the "
            "second half of the run so far (t >= t_last/2): the currents of a static drop fluctuate, so one instant's value "
            "can be a lucky low. With t_average set, the summary's dp is averaged over whole windows of length `window` "
            "from t_average on (default: the box's acoustic period L_max/c_sound, at which a WCSPH pressure rings): the mean "
            "of the complete windows' means, so the ringing is averaged over whole periods, not aliased; dp_exact is the mean "
            "over the same samples, and dp_rel_err_sd = the standard deviation of the windows' means over dp_exact, the "
            "uncertainty of dp_rel_err (NaN with fewer than 2 windows; with no complete window the summary takes the plain "
            "mean of the samples since t_average, and says so in summary.json \"warnings\"; a run that ends before "
            "t_average gets the last sample's values and a warning). Sample at least 20 times a window "
            "(output.metrics_every does by default).",
            "Laplace law dp = sigma kappa; Morris 2000 (Int. J. Numer. Meth. Fluids 33:333) sec. 5.1; Adami, Hu & Adams 2010 "
            "(J. Comput. Phys. 229:5011) sec. 4.1; PySPH examples/surface_tension/equilibrium_rod.py",
            {P("inner", T::Integer, "index of the drop's fluid in the scene's fluids").min(0).def(1),
             P("outer", T::Integer, "index of the surrounding fluid").min(0).def(0),
             P("margin", T::Number, "distance from the interface R_eq within which particles are left out (default 2 h)")
                 .unit("m").min(0).optional(),
             P("t_average", T::Number, "average dp over the samples with t >= t_average for the summary (absent: last sample)")
                 .unit("s").min(0).optional(),
             P("window", T::Number, "length of the averaging windows (default: L_max/c_sound, the box's acoustic period; "
                                    "0: one plain mean over the samples, no spread)")
                 .unit("s").min(0).optional()}};
  }
  FieldUse fields() const override {
    FieldUse u;
    u.reads = {S("p"), S("m"), S("rho")};
    return u;
  }
  bool uses_neighbours() const override { return false; }
  std::vector<std::string> names() const override {
    return {"dp", "dp_exact", "dp_rel_err", "max_speed", "spurious_ca", "spurious_ca_max_late", "dp_rel_err_sd"};
  }
  void sample(const MetricContext<D>& c) override {
    check_phases(*c.phases, inner_, outer_, "laplace_pressure");
    const double sigma = c.phases->sigma_of(inner_, outer_);
    const double mu = c.phases->rho0[outer_] * c.phases->nu[outer_];
    const Vec<D>* x = c.vector("x");
    const Vec<D>* v = c.vector("v");
    const double* p = c.scalar("p");
    const double* m = c.scalar("m");
    const double* rho = c.scalar("rho");
    const int* ph = c.integer("phase");
    const double margin = margin_ >= 0 ? margin_ : 2 * c.h;
    if (window_ < 0) {
      double c0 = 0;
      if (c.globals) {
        const auto it = c.globals->find("c_sound");
        if (it != c.globals->end()) c0 = it->second;
      }
      window_ = c0 > 0 ? c.domain->length().maxCoeff() / c0 : 0.0;  // the box's acoustic period L/c0
    }
    last_t_ = c.t;
    vmax_ = 0;
    double area = 0;
    for (Index i = 0; i < c.n(); ++i) {
      vmax_ = std::max(vmax_, v[i].norm());
      if (ph[i] == inner_) area += m[i] / rho[i];  // A = sum m/rho (3D: the volume)
    }
    ca_ = sigma > 0 ? mu * vmax_ / sigma : NAN;  // Ca = mu |u|max / sigma
    history_.emplace_back(c.t, ca_);
    ca_late_ = NAN;
    for (const auto& [t, ca] : history_)
      if (t >= 0.5 * c.t - 1e-12 && (std::isnan(ca_late_) || ca > ca_late_)) ca_late_ = ca;
    dp_ = dp_exact_ = NAN;
    Vec<D> ctr;
    if (!phase_centre(c, inner_, ctr) || !(area > 0)) return;
    const double R = equivalent_radius<D>(area);
    dp_exact_ = (D == 2 ? 1.0 : 2.0) * sigma / R;  // Laplace: sigma/R (2D), 2 sigma/R (3D)
    double s_in = 0, s_out = 0;
    long k_in = 0, k_out = 0;
    for (Index i = 0; i < c.n(); ++i) {
      const double r = c.domain->separation(x[i], ctr).norm();
      if (ph[i] == inner_ && r < R - margin) { s_in += p[i]; ++k_in; }
      else if (ph[i] == outer_ && r > R + margin) { s_out += p[i]; ++k_out; }
    }
    if (k_in > 0 && k_out > 0) dp_ = s_in / k_in - s_out / k_out;
    if (t_avg_ >= 0 && c.t >= t_avg_ - 1e-12 && std::isfinite(dp_)) add_to_average(c.t);
  }
  std::vector<double> values() const override { return row(dp_, dp_exact_, spread()); }
  std::vector<double> final_values() const override {
    if (t_avg_ < 0 || n_all_ == 0) return values();  // no sample since t_average: the last one (see warnings())
    if (windows_.empty()) return row(n_all_ > 0 ? sum_all_ / n_all_ : NAN, n_all_ > 0 ? sum_exact_ / n_all_ : NAN, NAN);
    double s = 0;
    for (double w : windows_) s += w;
    return row(s / static_cast<double>(windows_.size()), exact_windows_ / n_windowed_, spread());
  }

 private:
  // Windows [t_average + k W, t_average + (k+1) W): a sample closes the window before its own.
  void add_to_average(double t) {
    sum_all_ += dp_;
    sum_exact_ += dp_exact_;
    ++n_all_;
    if (!(window_ > 0)) return;
    const long k = static_cast<long>(std::floor((t - t_avg_) / window_ + 1e-9));
    if (k != win_k_ && win_n_ > 0) {
      windows_.push_back(win_sum_ / win_n_);
      exact_windows_ += win_exact_;
      n_windowed_ += win_n_;
      win_sum_ = win_exact_ = 0;
      win_n_ = 0;
    }
    win_k_ = k;
    win_sum_ += dp_;
    win_exact_ += dp_exact_;
    ++win_n_;
  }
  double spread() const {  // sd of the complete windows' means over dp_exact
    const std::size_t k = windows_.size();
    if (k < 2 || !(n_windowed_ > 0)) return NAN;
    double mean = 0, ss = 0;
    for (double w : windows_) mean += w;
    mean /= static_cast<double>(k);
    for (double w : windows_) ss += (w - mean) * (w - mean);
    return std::sqrt(ss / static_cast<double>(k - 1)) / (exact_windows_ / n_windowed_);
  }
  std::vector<std::string> warnings() const override {
    if (t_avg_ < 0 || last_t_ < 0) return {};
    if (n_all_ == 0)
      return {fmt::format("t_average = {:g} is past the run's end (t = {:g}): dp is the last sample's, not an average; "
                          "lower the metric's t_average or run longer", t_avg_, last_t_)};
    if (window_ > 0 && windows_.empty())
      return {fmt::format("the samples since t_average = {:g} (to t = {:g}) fill no whole window of {:g}: dp is their plain "
                          "mean, which may alias the acoustic ringing, and dp_rel_err_sd is not known",
                          t_avg_, last_t_, window_)};
    return {};
  }
  std::vector<double> row(double dp, double exact, double sd) const {
    return {dp, exact, std::abs(dp - exact) / exact, vmax_, ca_, ca_late_, sd};
  }
  int inner_, outer_;
  double margin_, t_avg_, window_;
  double dp_ = NAN, dp_exact_ = NAN, vmax_ = NAN, ca_ = NAN, ca_late_ = NAN;
  double last_t_ = -1;  // time of the last sample
  std::vector<std::pair<double, double>> history_;  // (t, spurious_ca) of every sample
  double sum_all_ = 0, sum_exact_ = 0;  // every sample since t_average
  long n_all_ = 0;
  std::vector<double> windows_;  // means of dp over the complete windows
  double exact_windows_ = 0;     // sum of dp_exact over the complete windows' samples
  long n_windowed_ = 0;
  long win_k_ = -1;  // the open window
  double win_sum_ = 0, win_exact_ = 0;
  long win_n_ = 0;
};
MENISCUS_REGISTER_METRIC(LaplacePressure);

// ------------------------------------------------------------------------------------------------
template <int D>
class DropletShape : public Metric<D> {
 public:
  explicit DropletShape(const Params& p)
      : inner_(p.integer("inner")), outer_(p.integer("outer")), bins_(p.integer("bins")), contact_(p.num("contact")) {}
  static PluginInfo info() {
    return {PluginKind::Metric, "droplet_shape",
            "Shape relaxation of a drop of fluid `inner` in fluid `outer` (square droplet). circularity = R_max/R_min - 1 "
            "of the interface: the interface particles are the inner particles with an outer-phase neighbour closer than "
            "contact dx; their distances from the inner centre of mass (periodic-aware) are averaged in `bins` equal "
            "angular sectors (3D: bins azimuthal x bins/2 equal-area polar sectors) to damp the particle noise, and "
            "R_max/R_min is taken over the non-empty sectors (0 for a circle; ~a/b - 1 for an ellipse of axes a > b; "
            "~sqrt(2) - 1 less the bin averaging for a square). area_drift = A/A0 - 1 with A = sum m/rho over the inner "
            "particles (A0: first sample); N dx^2 would be constant by construction. ke_final_over_peak = current kinetic "
            "energy sum m |v|^2/2 over the largest seen so far (NaN while it has been 0).",
            "Square-droplet test: PySPH examples/surface_tension/square_droplet.py; SPHinXsys test_2d_square_droplet; "
            "Zhang, Hu & Adams (J. Comput. Phys. 2017); final state a circle of the same area",
            {P("inner", T::Integer, "index of the drop's fluid").min(0).def(1),
             P("outer", T::Integer, "index of the surrounding fluid").min(0).def(0),
             P("bins", T::Integer, "number of angular sectors for the radius average").min(4).max(4096).def(32),
             P("contact", T::Number, "an inner particle is on the interface if an outer particle is closer than contact dx")
                 .unit("dx").min(0, true).max(4.0).def(1.5)}};
  }
  std::vector<std::string> names() const override { return {"circularity", "area_drift", "ke_final_over_peak"}; }
  void sample(const MetricContext<D>& c) override {
    check_phases(*c.phases, inner_, outer_, "droplet_shape");
    const Vec<D>* x = c.vector("x");
    const Vec<D>* v = c.vector("v");
    const double* m = c.scalar("m");
    const double* rho = c.scalar("rho");
    const int* ph = c.integer("phase");
    const Index n = c.n();
    double ke = 0, area = 0;
    for (Index i = 0; i < n; ++i) {
      ke += 0.5 * m[i] * v[i].squaredNorm();
      if (ph[i] == inner_) area += m[i] / rho[i];  // A = sum m/rho
    }
    ke_peak_ = std::max(ke_peak_, ke);
    ke_ratio_ = ke_peak_ > 0 ? ke / ke_peak_ : NAN;
    if (first_) { area0_ = area; first_ = false; }
    drift_ = area0_ > 0 ? area / area0_ - 1 : NAN;

    circ_ = NAN;
    Vec<D> ctr;
    if (!phase_centre(c, inner_, ctr)) return;
    const int nphi = bins_, nth = D == 2 ? 1 : std::max(2, bins_ / 2);
    std::vector<double> sum(static_cast<std::size_t>(nphi) * nth, 0.0);
    std::vector<long> cnt(sum.size(), 0);
    const double rc = contact_ * c.dx;
    for (Index i = 0; i < n && i < c.pair_rows(); ++i) {
      if (ph[i] != inner_) continue;
      bool iface = false;
      for (const auto [j, r] : c.pairs(i))
        if ((iface = j != i && ph[j] == outer_ && r < rc)) break;
      if (!iface) continue;
      const Vec<D> s = c.domain->separation(x[i], ctr);
      const double r = s.norm();
      if (!(r > 0)) continue;
      const double phi = std::atan2(s[1], s[0]);  // in [-pi, pi]
      int b = std::min(nphi - 1, static_cast<int>((phi + kPi) / (2 * kPi) * nphi));
      int bt = 0;
      if (D == 3) bt = std::min(nth - 1, static_cast<int>((s[D - 1] / r + 1) * 0.5 * nth));  // equal-area in cos(theta)
      const std::size_t q = static_cast<std::size_t>(bt) * nphi + b;
      sum[q] += r;
      ++cnt[q];
    }
    double rmin = kInf, rmax = 0;
    int used = 0;
    for (std::size_t q = 0; q < sum.size(); ++q) {
      if (cnt[q] == 0) continue;
      const double rb = sum[q] / cnt[q];
      rmin = std::min(rmin, rb);
      rmax = std::max(rmax, rb);
      ++used;
    }
    if (used >= 2 && rmin > 0) circ_ = rmax / rmin - 1;  // R_max/R_min - 1 over sector means
  }
  std::vector<double> values() const override { return {circ_, drift_, ke_ratio_}; }

 private:
  int inner_, outer_, bins_;
  double contact_;
  bool first_ = true;
  double area0_ = 0, ke_peak_ = 0;
  double circ_ = NAN, drift_ = NAN, ke_ratio_ = NAN;
};
MENISCUS_REGISTER_METRIC(DropletShape);

// ------------------------------------------------------------------------------------------------
template <int D>
class OscillationPeriod : public Metric<D> {
 public:
  explicit OscillationPeriod(const Params& p)
      : inner_(p.integer("inner")), outer_(p.integer("outer")), R_(p.has("R") ? p.num("R") : -1), t_min_(p.num("t_min")),
        subtract_mean_(p.flag("subtract_mean")) {
    const auto ax = p.vec("axes");
    if (ax.size() != 2 || ax[0] == ax[1] || ax[0] < 0 || ax[1] < 0 || ax[0] >= D || ax[1] >= D || ax[0] != std::floor(ax[0]) ||
        ax[1] != std::floor(ax[1]))
      throw InputError("", "/metrics", "oscillation_period axes: two different whole axis indices below " + std::to_string(D),
                       std::to_string(ax.size()) + " values or an invalid index");
    a_ = static_cast<int>(ax[0]);
    b_ = static_cast<int>(ax[1]);
  }
  static PluginInfo info() {
    return {PluginKind::Metric, "oscillation_period",
            "Mode-2 oscillation of a drop of fluid `inner` in fluid `outer`. At every sample it records "
            "s(t) = (Ixx - Iyy)/M (axes: other pair), the difference of the inner phase's second moments about its (periodic-aware) centre "
            "of mass, M its mass (value moment_diff). period = 2 x the mean interval between the zero crossings (linear "
            "interpolation) of s minus its mean over the samples (subtract_mean false: s itself, whose equilibrium value is "
            "0 for a circle), samples with t < t_min ignored; NaN with fewer than 2 crossings. period_exact = 2 pi/omega "
            "from Lamb's inviscid mode-2 frequency, 2D: omega^2 = 6 sigma/((rho_in + rho_out) R^3); 3D: omega^2 = "
            "24 sigma/((3 rho_in + 2 rho_out) R^3), rho = the fluids' rho0, R the param or the equivalent radius of the "
            "inner area N dx^2 (volume N dx^3). period_rel_err = |period - period_exact|/period_exact. amplitude_decay = "
            "-d ln|A|/dt (1/s): least-squares slope of the log of the extremum amplitudes |s| (one per complete half "
            "cycle between crossings, and one in the last, incomplete half cycle when |s| has already fallen 10% below "
            "its peak there; each refined by the parabola through 3 samples, which may be unevenly spaced) against their "
            "times; for two extrema "
            "-ln(A2/A1)/(t2-t1); NaN with fewer than 2. period_extrema = 2 x the mean interval between those extremum "
            "times (NaN with fewer than 2): unlike the crossings it is not biased by an offset of s, which makes the half "
            "cycles alternate long and short; period_extrema_rel_err and period_extrema_viscous_rel_err compare it with "
            "period_exact and period_viscous. Needs a metric cadence (output.metrics_every, by default at most L/(20 c0)) of at most ~T/40, e.g. "
            "0.005 s for T = 0.32 s, and at least 1.5 periods of samples. Weak viscosity damps at ~2 n^2 nu/R^2 (equal "
            "fluids) and lengthens the period by 1/sqrt(1 - zeta^2); keep nu small when judging period_rel_err. "
            "period_viscous = 2 pi/omega and decay_viscous = gamma of the linear viscous normal mode s = -gamma + i omega "
            "(the cylinder in 2D, the sphere in 3D; NaN with one inviscid fluid), from the fluids' rho0 and nu with no-slip "
            "at the interface: the interfacial boundary layer lowers omega by O(sqrt(nu/(omega R^2))), 6% at nu = 0.005 "
            "for R = 0.2 in 2D, 4% at nu = 0.002 in 3D, far more than the 1/sqrt(1 - zeta^2) "
            "estimate; period_viscous_rel_err = |period - period_viscous|/period_viscous is the error of the scheme.",
            "H. Lamb, Hydrodynamics (1932) sec. 275 (2D: omega_n^2 = (n^3 - n) sigma/((rho1 + rho2) R^3)); Morris 2000 "
            "(Int. J. Numer. Meth. Fluids 33:333) sec. 5.3; A. Prosperetti, J. Mec. 19 (1980) 149 (viscous drop modes); Adami, Hu & Adams 2010 (J. Comput. Phys. 229:5011) sec. 4.3",
            {P("inner", T::Integer, "index of the drop's fluid").min(0).def(1),
             P("outer", T::Integer, "index of the surrounding fluid").min(0).def(0),
             P("R", T::Number, "drop radius for period_exact (default: equivalent radius of N_inner dx^D)").unit("m").min(0, true).optional(),
             P("t_min", T::Number, "ignore samples before this time").unit("s").min(0).def(0.0),
             P("subtract_mean", T::Boolean, "take the zero crossings of s minus its mean (false: of s)").def(true),
             P("axes", T::Vector, "the two axes a, b of s = (I_aa - I_bb)/M (default x, y; [2, 0] for the 3D P2 mode about z of "
                                  "drop_mode)").def(json::array({0, 1}))}};
  }
  std::vector<std::string> names() const override {
    return {"period", "period_exact", "period_rel_err", "amplitude_decay", "moment_diff", "period_viscous", "period_viscous_rel_err",
            "decay_viscous", "period_extrema", "period_extrema_rel_err", "period_extrema_viscous_rel_err"};
  }
  void sample(const MetricContext<D>& c) override {
    check_phases(*c.phases, inner_, outer_, "oscillation_period");
    if (!(period_exact_ > 0)) {
      const double R = R_ > 0 ? R_ : equivalent_radius<D>(count_phase(c, inner_) * std::pow(c.dx, D));
      const double ri = c.phases->rho0[inner_], ro = c.phases->rho0[outer_];
      const double sigma = c.phases->sigma_of(inner_, outer_);
      const double w2 = D == 2 ? 6 * sigma / ((ri + ro) * R * R * R)            // Lamb 2D, n = 2
                               : 24 * sigma / ((3 * ri + 2 * ro) * R * R * R);  // Lamb 3D, n = 2
      period_exact_ = w2 > 0 ? 2 * kPi / std::sqrt(w2) : NAN;
      const double nui = c.phases->nu[inner_], nuo = c.phases->nu[outer_];
      if (w2 > 0 && nui == 0 && nuo == 0) {
        period_viscous_ = period_exact_;
        decay_viscous_ = 0;
      } else if (w2 > 0 && nui > 0 && nuo > 0) {  // one inviscid fluid: no no-slip mode (NaN)
        const auto sv = D == 2 ? viscous_drop_mode_2d(2, R, {ri, nui}, {ro, nuo}, sigma) : viscous_drop_mode_3d(2, R, {ri, nui}, {ro, nuo}, sigma);
        period_viscous_ = 2 * kPi / sv.imag();
        decay_viscous_ = -sv.real();
      }
    }
    s_now_ = NAN;
    Vec<D> ctr;
    if (!phase_centre(c, inner_, ctr)) return;
    const Vec<D>* x = c.vector("x");
    const double* m = c.scalar("m");
    const int* ph = c.integer("phase");
    double ixx = 0, iyy = 0, M = 0;
    for (Index i = 0; i < c.n(); ++i) {
      if (ph[i] != inner_) continue;
      const Vec<D> s = c.domain->separation(x[i], ctr);
      ixx += m[i] * s[a_] * s[a_];
      iyy += m[i] * s[b_] * s[b_];
      M += m[i];
    }
    s_now_ = (ixx - iyy) / M;  // (Ixx - Iyy)/M
    if (c.t >= t_min_ - 1e-12) {
      ts_.push_back(c.t);
      ss_.push_back(s_now_);
    }
  }
  std::vector<double> values() const override {
    auto r = analyse(ts_, ss_, subtract_mean_);
    auto rel = [](double v, double ref) { return std::abs(v - ref) / ref; };
    return {r.period,        period_exact_,  rel(r.period, period_exact_),  r.decay,
            s_now_,          period_viscous_, rel(r.period, period_viscous_), decay_viscous_,
            r.period_extrema, rel(r.period_extrema, period_exact_), rel(r.period_extrema, period_viscous_)};
  }

  // Zero crossings and extrema of a sampled oscillation (public for reuse in tests through the metric).
  struct Analysis {
    double period = NAN, decay = NAN, period_extrema = NAN;
  };
  static Analysis analyse(const std::vector<double>& t, const std::vector<double>& s0, bool subtract_mean) {
    Analysis a;
    const std::size_t n = t.size();
    if (n < 3) return a;
    double mean = 0;
    if (subtract_mean) {
      for (double v : s0) mean += v;
      mean /= static_cast<double>(n);
    }
    std::vector<double> s(n);
    for (std::size_t i = 0; i < n; ++i) s[i] = s0[i] - mean;
    std::vector<double> tc;          // crossing times
    std::vector<std::size_t> ic;     // sample index just after each crossing
    for (std::size_t i = 1; i < n; ++i) {
      if (s[i - 1] == 0 && i > 1) continue;  // counted at the previous step
      if ((s[i - 1] < 0 && s[i] >= 0) || (s[i - 1] > 0 && s[i] <= 0) || (i == 1 && s[0] == 0)) {
        const double den = s[i] - s[i - 1];
        const double f = den != 0 ? -s[i - 1] / den : 0.0;  // linear interpolation of the crossing
        tc.push_back(t[i - 1] + f * (t[i] - t[i - 1]));
        ic.push_back(i);
      }
    }
    if (tc.size() >= 2) a.period = 2 * (tc.back() - tc.front()) / static_cast<double>(tc.size() - 1);
    // One extremum of |s| per half cycle between crossings, refined by the parabola through 3 samples.
    // The last half cycle counts once |s| has fallen 10% below its peak there (two samples at least
    // after it), so that a run ending between a peak and the next crossing keeps that peak.
    auto peak = [&](std::size_t lo, std::size_t hi) {  // index of the largest |s| in [lo, hi)
      std::size_t best = lo;
      for (std::size_t i = lo; i < hi; ++i)
        if (std::abs(s[i]) > std::abs(s[best])) best = i;
      return best;
    };
    std::vector<std::size_t> peaks;
    for (std::size_t q = 0; q + 1 < ic.size(); ++q) peaks.push_back(peak(ic[q], ic[q + 1]));
    if (!ic.empty()) {
      const std::size_t last = peak(ic.back(), n);
      if (last + 2 < n && std::abs(s[n - 1]) < 0.9 * std::abs(s[last])) peaks.push_back(last);
    }
    std::vector<double> te, la;
    for (const std::size_t best : peaks) {
      double tb = t[best], ab = std::abs(s[best]);
      if (best > 0 && best + 1 < n) {
        // y = y1 + b x + a x^2 through (-h0, y0), (0, y1), (h1, y2): the output times follow the steps,
        // so the cadence is only nearly uniform.
        const double y0 = std::abs(s[best - 1]), y1 = ab, y2 = std::abs(s[best + 1]);
        const double h0 = t[best] - t[best - 1], h1 = t[best + 1] - t[best];
        if (h0 > 0 && h1 > 0) {
          const double d0 = (y0 - y1) / h0, d2 = (y2 - y1) / h1;
          const double a2 = (d0 + d2) / (h0 + h1), b = (d2 * h0 - d0 * h1) / (h0 + h1);
          if (a2 < 0) {
            const double x = -b / (2 * a2);
            if (std::abs(x) <= std::max(h0, h1)) {
              tb += x;
              ab = y1 - b * b / (4 * a2);
            }
          }
        }
      }
      if (ab > 0) { te.push_back(tb); la.push_back(std::log(ab)); }
    }
    // An offset of s (an equilibrium shape that is not quite round, or a mean shift) makes the
    // half cycles alternate long and short, which biases the crossing period over an odd number of
    // them; the extremum times do not move with an offset.
    if (te.size() >= 2) a.period_extrema = 2 * (te.back() - te.front()) / static_cast<double>(te.size() - 1);
    if (te.size() >= 2) {
      const double k = static_cast<double>(te.size());
      double st = 0, sl = 0, stt = 0, stl = 0;
      for (std::size_t i = 0; i < te.size(); ++i) { st += te[i]; sl += la[i]; stt += te[i] * te[i]; stl += te[i] * la[i]; }
      const double den = k * stt - st * st;
      if (den > 0) a.decay = -(k * stl - st * sl) / den;  // -d ln A / dt
    }
    return a;
  }

 private:
  int inner_, outer_;
  double R_, t_min_;
  bool subtract_mean_;
  int a_ = 0, b_ = 1;  // s = (I_aa - I_bb)/M
  double period_exact_ = NAN, s_now_ = NAN, period_viscous_ = NAN, decay_viscous_ = NAN;
  std::vector<double> ts_, ss_;
};
MENISCUS_REGISTER_METRIC(OscillationPeriod);

}  // namespace
}  // namespace meniscus
