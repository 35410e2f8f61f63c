// Angles at the triple junctions of a lens of fluid `lens` sitting on the interface between fluid
// `upper` (above, +y) and fluid `lower` (2D), against Neumann's triangle: at equilibrium the three
// tensions balance, sum over the three interfaces of sigma t = 0 (t the unit tangent leaving the junction).
#include <meniscus/error.hpp>
#include <meniscus/registry.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace meniscus {
namespace {

using P2 = Eigen::Vector2d;

// Least-squares circle through points (Kasa: x^2 + y^2 + a x + b y + c = 0, linear in a, b, c).
bool fit_circle(const std::vector<P2>& p, P2& centre, double& radius) {
  if (p.size() < 5) return false;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  for (const auto& q : p) {
    const Eigen::Vector3d row(q.x(), q.y(), 1.0);
    A += row * row.transpose();
    r -= row * q.squaredNorm();
  }
  const Eigen::Vector3d s = A.ldlt().solve(r);
  centre = P2(-s[0] / 2, -s[1] / 2);
  const double r2 = centre.squaredNorm() - s[2];
  if (!(r2 > 0) || !s.allFinite()) return false;
  radius = std::sqrt(r2);
  return true;
}

double angle_deg(const P2& a, const P2& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / kPi;
}

template <int D>
class TripleJunction : public Metric<D> {
 public:
  explicit TripleJunction(const Params& p)
      : lens_(p.integer("lens")), upper_(p.integer("upper")), lower_(p.integer("lower")), pair_(p.num("pair_distance")) {}
  static PluginInfo info() {
    return {PluginKind::Metric, "triple_junction",
            "Angles at the two triple junctions of a lens of fluid `lens` on the interface between `upper` (above, +y) and "
            "`lower` (2D; the lens must lie at least 0.25 box lengths from a periodic boundary and from the other interface). "
            "Interface points are the midpoints of neighbour pairs of different phases closer than pair_distance dx. "
            "Circles are fitted (least squares) to the lens-upper and lens-lower points farther than 2 h from the "
            "upper-lower interface, a line to the upper-lower points farther than 3 h beyond the lens's ends; the junctions "
            "are the circles' intersections, and the angles (degrees) are those between the interfaces' tangents there: "
            "angle_lens inside the lens, angle_upper and angle_lower in the outer fluids (mean of the two junctions; they "
            "sum to 360). angle_*_exact from Neumann's triangle sigma_ul t_ul + sigma_lens,u t + sigma_lens,l t = 0: "
            "cos(angle_lens) = (s_ul^2 - s_u^2 - s_l^2)/(2 s_u s_l) with s_u = sigma(lens, upper), s_l = sigma(lens, "
            "lower), s_ul = sigma(upper, lower), and likewise for the others. angle_err_max = the largest |angle - exact| "
            "of the three. NaN until the fits succeed.",
            "F. Neumann (1894), Vorlesungen ueber die Theorie der Capillaritaet; J. S. Rowlinson, B. Widom, Molecular "
            "Theory of Capillarity (1982) sec. 1.4; the reference document's future-work item 'three phase interaction'",
            {P("lens", ParamType::Integer, "index of the lens's fluid").min(0).def(2),
             P("upper", ParamType::Integer, "index of the fluid above the flat interface").min(0).def(0),
             P("lower", ParamType::Integer, "index of the fluid below it").min(0).def(1),
             P("pair_distance", ParamType::Number, "largest pair distance for interface points, in dx").min(0, true).def(1.5)}};
  }
  std::vector<std::string> names() const override {
    return {"angle_lens", "angle_upper", "angle_lower", "angle_lens_exact", "angle_upper_exact", "angle_lower_exact", "angle_err_max"};
  }
  void sample(const MetricContext<D>& c) override {
    const int np = c.phases->size();
    if (D != 2 || lens_ >= np || upper_ >= np || lower_ >= np || lens_ == upper_ || lens_ == lower_ || upper_ == lower_)
      throw InputError("", "/metrics", "triple_junction in 2D with three different fluid indices below " + std::to_string(np),
                       std::to_string(lens_) + ", " + std::to_string(upper_) + ", " + std::to_string(lower_));
    if (!std::isfinite(exact_[0])) {
      const double su = c.phases->sigma_of(lens_, upper_), sl = c.phases->sigma_of(lens_, lower_), sul = c.phases->sigma_of(upper_, lower_);
      // Neumann's triangle: the angle between the interfaces of tensions s1, s2 faces the third tension,
      // s_opp^2 = s1^2 + s2^2 + 2 s1 s2 cos(angle)
      auto neumann = [](double s_opp, double s1, double s2) {
        return std::acos(std::clamp((s_opp * s_opp - s1 * s1 - s2 * s2) / (2 * s1 * s2), -1.0, 1.0)) * 180 / kPi;
      };
      exact_ = {neumann(sul, su, sl), neumann(sl, su, sul), neumann(su, sl, sul)};
    }
    ang_ = {NAN, NAN, NAN};
    const Vec<D>* x = c.vector("x");
    const int* ph = c.integer("phase");
    const Index n = c.n();
    // Lens centre (periodic-aware: minimum-image offsets from one lens particle).
    Index i0 = -1;
    for (Index i = 0; i < n && i0 < 0; ++i)
      if (ph[i] == lens_) i0 = i;
    if (i0 < 0) return;
    Vec<D> off = Vec<D>::Zero();
    long k = 0;
    for (Index i = 0; i < n; ++i)
      if (ph[i] == lens_) { off += c.domain->separation(x[i], x[i0]); ++k; }
    const Vec<D> ctr = x[i0] + off / static_cast<double>(k);
    auto local = [&](const Vec<D>& p) { const Vec<D> s = c.domain->separation(p, ctr); return P2(s[0], s[1]); };
    double half_width = 0;
    for (Index i = 0; i < n; ++i)
      if (ph[i] == lens_) half_width = std::max(half_width, std::abs(local(x[i]).x()));
    const double L = std::min(c.domain->length()[0], c.domain->length()[1]);
    std::vector<P2> up, lo, flat;
    const double rmax = pair_ * c.dx;
    for (Index i = 0; i < n && i < c.pair_rows(); ++i) {
      const int a = ph[i];
      if (a != lens_ && a != upper_) continue;
      for (const auto [j, r] : c.pairs(i)) {
        if (!(r < rmax)) continue;
        const int b = ph[j];
        const Vec<D> mid = x[i] - 0.5 * c.domain->separation(x[i], x[j]);  // midpoint of the pair (minimum image)
        const P2 m = local(mid);
        if (m.norm() > 0.25 * L + half_width) continue;  // the other interface of a periodic box
        if (a == lens_ && b == upper_) up.push_back(m);
        else if (a == lens_ && b == lower_) lo.push_back(m);
        else if (a == upper_ && b == lower_ && std::abs(m.x()) > half_width + 3 * c.h) flat.push_back(m);
      }
    }
    if (flat.size() < 4) return;
    // Line y = y0 + s x through the flat interface.
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Vector2d r = Eigen::Vector2d::Zero();
    for (const auto& p : flat) {
      A += Eigen::Vector2d(1, p.x()) * Eigen::Vector2d(1, p.x()).transpose();
      r += Eigen::Vector2d(1, p.x()) * p.y();
    }
    const Eigen::Vector2d ls = A.ldlt().solve(r);
    const double y0 = ls[0], slope = ls[1];
    auto above = [&](const P2& p) { return (p.y() - (y0 + slope * p.x())) / std::sqrt(1 + slope * slope); };
    std::vector<P2> up_f, lo_f;
    for (auto& p : up) if (above(p) > 2 * c.h) up_f.push_back(p);
    for (auto& p : lo) if (above(p) < -2 * c.h) lo_f.push_back(p);
    P2 cu, cl;
    double ru, rl;
    if (!fit_circle(up_f, cu, ru) || !fit_circle(lo_f, cl, rl)) return;
    // Intersections of the two circles.
    const P2 d = cl - cu;
    const double dd = d.norm();
    if (!(dd > 0) || dd > ru + rl || dd < std::abs(ru - rl)) return;
    const double a = (ru * ru - rl * rl + dd * dd) / (2 * dd), hgt = std::sqrt(std::max(0.0, ru * ru - a * a));
    const P2 base = cu + a * d / dd, perp(-d.y() / dd, d.x() / dd);
    const P2 up_dir(-slope, 1.0);  // normal of the flat interface, into `upper`
    std::array<double, 3> sum = {0, 0, 0};
    for (int side = 0; side < 2; ++side) {
      const P2 t = base + (side ? hgt : -hgt) * perp;
      // Tangents leaving the junction: along each circle towards its own side of the flat interface,
      // and along the flat interface away from the lens.
      P2 tu(-(t - cu).y(), (t - cu).x()), tl(-(t - cl).y(), (t - cl).x());
      if (tu.dot(up_dir) < 0) tu = -tu;
      if (tl.dot(up_dir) > 0) tl = -tl;
      P2 tf(1.0, slope);
      if (tf.x() * t.x() < 0) tf = -tf;
      sum[0] += angle_deg(tu, tl);
      sum[1] += angle_deg(tu, tf);
      sum[2] += angle_deg(tl, tf);
    }
    for (int q = 0; q < 3; ++q) ang_[q] = sum[q] / 2;
  }
  std::vector<double> values() const override {
    double err = 0;
    for (int q = 0; q < 3; ++q) err = std::max(err, std::abs(ang_[q] - exact_[q]));
    if (!std::isfinite(ang_[0])) err = NAN;
    return {ang_[0], ang_[1], ang_[2], exact_[0], exact_[1], exact_[2], err};
  }

 private:
  int lens_, upper_, lower_;
  double pair_;
  std::array<double, 3> ang_{NAN, NAN, NAN}, exact_{NAN, NAN, NAN};
};
MENISCUS_REGISTER_METRIC(TripleJunction);

}  // namespace
}  // namespace meniscus
