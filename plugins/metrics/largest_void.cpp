// The largest empty circle (3D: sphere) among the particles: a hole in the particle arrangement that a
// regularisation should close, measured in dx. A square lattice has dx/sqrt(2) = 0.707 dx.
#include <meniscus/registry.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace meniscus {
namespace {

using T = ParamType;

template <int D>
class LargestVoid : public Metric<D> {
 public:
  explicit LargestVoid(const Params& p) : every_(p.num("every")), probes_(p.integer("probes_per_dx")) {}
  static PluginInfo info() {
    return {PluginKind::Metric, "largest_void",
            "largest_void = the radius, in dx, of the largest circle (3D: sphere) that holds no particle: the largest "
            "distance from a point of the box to its nearest particle (any phase, walls included), points closer than dx to "
            "a closed (non-periodic) side left out. Found on a probe lattice of probes_per_dx points per dx and axis, then "
            "refined by a pattern search (axis and diagonal moves) from the 8 best probes (to 1e-3 dx). A square lattice of spacing dx gives "
            "1/sqrt(2) = 0.707; a hole left by one missing particle 1.0; the void criterion of the stability study is "
            "largest_void <= 0.9. Computed every `every` seconds of simulated time and at the run's last sample; the "
            "value in between is the last one computed.",
            "Largest empty circle (Toussaint 1983, Computing largest empty circles with location constraints, Int. J. "
            "Comput. Inf. Sci. 12:347); the void check asked for in the scheme-fidelity study",
            {P("every", T::Number, "simulated time between evaluations (0: every sample)").unit("s").min(0).def(0.1),
             P("probes_per_dx", T::Integer, "probe lattice points per dx and axis before the refinement").min(1).max(16).def(4)}};
  }
  bool uses_neighbours() const override { return false; }
  std::vector<std::string> names() const override { return {"largest_void"}; }
  void sample(const MetricContext<D>& c) override {
    const double eps_t = 1e-9 * std::max(1.0, c.tf);
    if (!(c.t >= next_ - eps_t || c.t >= c.tf - eps_t)) return;
    next_ = c.t + every_;
    value_ = compute(c) / c.dx;
  }
  std::vector<double> values() const override { return {value_}; }

 private:
  using Cell = std::array<long, D>;

  double compute(const MetricContext<D>& c) {
    const Domain<D>& dom = *c.domain;
    const Vec<D>* x = c.vector("x");
    const Index n = c.n();
    const Vec<D> L = dom.length();
    // Cells of about dx: a particle's nearest neighbour lies within a few cells.
    for (int k = 0; k < D; ++k) {
      nc_[k] = std::max<long>(1, static_cast<long>(L[k] / c.dx));
      cs_[k] = L[k] / static_cast<double>(nc_[k]);
    }
    long total = 1;
    for (int k = 0; k < D; ++k) total *= nc_[k];
    start_.assign(static_cast<std::size_t>(total) + 1, 0);
    std::vector<long> cell_of(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) {
      cell_of[i] = linear(cell(x[i], dom));
      ++start_[static_cast<std::size_t>(cell_of[i]) + 1];
    }
    for (std::size_t q = 1; q < start_.size(); ++q) start_[q] += start_[q - 1];
    std::vector<long> fill(start_.begin(), start_.end() - 1);
    pts_.resize(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) pts_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of[i])]++)] = x[i];

    // Probe lattice.
    const double g = c.dx / probes_;
    std::array<long, D> np{};
    long nprobe = 1;
    for (int k = 0; k < D; ++k) {
      np[k] = std::max<long>(1, static_cast<long>(std::floor(L[k] / g)));
      nprobe *= np[k];
    }
    std::vector<std::pair<double, long>> best(static_cast<std::size_t>(nprobe));
#pragma omp parallel for schedule(static)
    for (long q = 0; q < nprobe; ++q) {
      const Vec<D> y = probe(q, np, g, dom);
      best[static_cast<std::size_t>(q)] = {inside(y, dom, c.dx) ? nearest(y, dom) : -1.0, q};
    }
    const std::size_t keep = std::min<std::size_t>(8, best.size());
    std::partial_sort(best.begin(), best.begin() + static_cast<std::ptrdiff_t>(keep), best.end(),
                      [](const auto& a, const auto& b) { return a.first > b.first; });
    double out = 0;
    for (std::size_t r = 0; r < keep; ++r) {
      if (best[r].first < 0) continue;
      Vec<D> y = probe(best[r].second, np, g, dom);
      double d = best[r].first;
      // Pattern search over the 3^D - 1 moves of +-step (diagonals too: the distance to the nearest
      // particle has ridges that no move along one axis climbs) while the nearest distance grows.
      int moves = 1;
      for (int k = 0; k < D; ++k) moves *= 3;
      for (double step = 0.5 * g; step > 1e-3 * c.dx; step *= 0.5) {
        bool moved = true;
        while (moved) {
          moved = false;
          for (int q = 0; q < moves; ++q) {
            Vec<D> z = y;
            for (int k = 0, r = q; k < D; ++k, r /= 3) z[k] += (r % 3 - 1) * step;
            if (z == y || !inside(z, dom, c.dx)) continue;
            dom.wrap(z);
            const double dz = nearest(z, dom);
            if (dz > d) { d = dz; y = z; moved = true; }
          }
        }
      }
      out = std::max(out, d);
    }
    return out;
  }

  Vec<D> probe(long q, const std::array<long, D>& np, double g, const Domain<D>& dom) const {
    Vec<D> y;
    for (int k = 0; k < D; ++k) {
      y[k] = dom.lo[k] + (static_cast<double>(q % np[k]) + 0.5) * g;
      q /= np[k];
    }
    return y;
  }
  static bool inside(const Vec<D>& y, const Domain<D>& dom, double dx) {
    for (int k = 0; k < D; ++k)
      if (!dom.periodic[k] && (y[k] < dom.lo[k] + dx || y[k] > dom.hi[k] - dx)) return false;
    return true;
  }
  Cell cell(const Vec<D>& y, const Domain<D>& dom) const {
    Cell cl;
    for (int k = 0; k < D; ++k)
      cl[k] = std::clamp(static_cast<long>(std::floor((y[k] - dom.lo[k]) / cs_[k])), 0L, nc_[k] - 1);
    return cl;
  }
  long linear(const Cell& cl) const {
    long q = 0;
    for (int k = D - 1; k >= 0; --k) q = q * nc_[k] + cl[k];
    return q;
  }
  // Distance from y to its nearest particle: cells in growing shells until the shell lies farther
  // than the best distance found.
  double nearest(const Vec<D>& y, const Domain<D>& dom) const {
    const Cell c0 = cell(y, dom);
    double best2 = kInf;
    long maxring = 0;
    for (int k = 0; k < D; ++k) maxring = std::max(maxring, nc_[k]);
    double cmin = cs_[0];
    for (int k = 1; k < D; ++k) cmin = std::min(cmin, cs_[k]);
    for (long ring = 0; ring <= maxring; ++ring) {
      Cell off;
      off.fill(-ring);
      while (true) {
        bool shell = false;
        for (int k = 0; k < D; ++k) shell = shell || std::labs(off[k]) == ring;
        if (shell) visit(c0, off, y, dom, best2);
        int k = 0;
        while (k < D && ++off[k] > ring) off[k++] = -ring;
        if (k == D) break;
      }
      const double reach = static_cast<double>(ring) * cmin;  // every point within reach has been seen
      if (best2 <= reach * reach) break;
    }
    return std::sqrt(best2);
  }
  void visit(const Cell& c0, const Cell& off, const Vec<D>& y, const Domain<D>& dom, double& best2) const {
    Cell cl;
    for (int k = 0; k < D; ++k) {
      long v = c0[k] + off[k];
      if (dom.periodic[k]) {
        if (std::labs(off[k]) * 2 > nc_[k]) return;  // the same cell again, the other way round
        v = ((v % nc_[k]) + nc_[k]) % nc_[k];
      } else if (v < 0 || v >= nc_[k]) {
        return;
      }
      cl[k] = v;
    }
    const long q = linear(cl);
    for (long a = start_[static_cast<std::size_t>(q)]; a < start_[static_cast<std::size_t>(q) + 1]; ++a)
      best2 = std::min(best2, dom.separation(y, pts_[static_cast<std::size_t>(a)]).squaredNorm());
  }

  double every_;
  long probes_;
  double next_ = -kInf, value_ = NAN;
  std::array<long, D> nc_{};
  std::array<double, D> cs_{};
  std::vector<long> start_;
  std::vector<Vec<D>> pts_;
};
MENISCUS_REGISTER_METRIC(LargestVoid);

}  // namespace
}  // namespace meniscus
