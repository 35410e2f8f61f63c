// The cell-list neighbour search against brute force O(N^2), exactly.
#include <meniscus/equation.hpp>
#include <meniscus/neighbours.hpp>
#include <meniscus/registry.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <limits>
#include <set>

using namespace meniscus;

namespace {

template <int D>
void compare_with_brute_force(const Domain<D>& dom, double radius, std::vector<Vec<D>> x, double min_cell = 0) {
  for (auto& p : x) dom.wrap(p);
  const Index n = static_cast<Index>(x.size());
  NeighbourSearch<D> ns(dom, radius, min_cell);
  NeighbourList<D> nl;
  ns.build(x.data(), n, nl);
  // The j-only build (a Verlet list) has the same rows.
  NeighbourList<D> verlet;
  ns.build(x.data(), n, verlet, false);
  EXPECT_EQ(verlet.offsets, nl.offsets);
  EXPECT_EQ(verlet.j, nl.j);
  ASSERT_EQ(nl.particles(), n);
  std::size_t brute_pairs = 0;
  for (Index i = 0; i < n; ++i) {
    std::set<Index> expect;
    for (Index j = 0; j < n; ++j)
      if (dom.separation(x[i], x[j]).norm() < radius) expect.insert(j);
    brute_pairs += expect.size();
    std::set<Index> got;
    ASSERT_EQ(nl.j[nl.offsets[i]], i) << "self first";
    for (Index k = nl.offsets[i] + 2; k < nl.ends[i]; ++k) ASSERT_LT(nl.j[k - 1], nl.j[k]) << "rows sorted by index";
    for (Index k = nl.offsets[i]; k < nl.ends[i]; ++k) {
      const Index j = nl.j[k];
      EXPECT_TRUE(got.insert(j).second) << "duplicate neighbour " << j << " of " << i;
      const Vec<D> d = dom.separation(x[i], x[j]);
      EXPECT_EQ((nl.rij(i, k) - d).norm(), 0.0);
      EXPECT_DOUBLE_EQ(nl.r[k], d.norm());
    }
    EXPECT_EQ(got, expect) << "particle " << i;
  }
  EXPECT_EQ(nl.pairs(), brute_pairs);
}

template <int D>
std::vector<Vec<D>> random_points(const Domain<D>& dom, int n, unsigned seed, double cell = 0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec<D>> x(n);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < D; ++k) {
      double v = dom.lo[k] + u(rng) * (dom.hi[k] - dom.lo[k]);
      // A share of the points sit exactly on cell edges (and on the box faces).
      if (cell > 0 && i % 5 == 0) v = dom.lo[k] + cell * std::floor((v - dom.lo[k]) / cell);
      x[i][k] = v;
    }
  return x;
}

struct Case {
  bool periodic;
  double radius;
  double box;  // box edge length
};

class NeighbourSearchBruteForce : public ::testing::TestWithParam<Case> {};

TEST_P(NeighbourSearchBruteForce, TwoD) {
  const Case c = GetParam();
  Domain<2> dom;
  dom.lo = Vec<2>(-0.3, 0.1);
  dom.hi = dom.lo + Vec<2>(c.box, 0.7 * c.box);
  dom.periodic = {c.periodic, c.periodic};
  const double cell = 0.7 * c.box / std::max(1.0, std::floor(0.7 * c.box / c.radius));
  compare_with_brute_force<2>(dom, c.radius, random_points<2>(dom, 700, 11, cell));
}

TEST_P(NeighbourSearchBruteForce, ThreeD) {
  const Case c = GetParam();
  Domain<3> dom;
  dom.lo = Vec<3>(0, 0, 0);
  dom.hi = Vec<3>(c.box, 0.7 * c.box, 0.5 * c.box);
  dom.periodic = {c.periodic, false, c.periodic};
  compare_with_brute_force<3>(dom, c.radius, random_points<3>(dom, 900, 7, c.radius));
}

// Radii from many cells per axis down to boxes only two or three cells wide (radius = box/2).
INSTANTIATE_TEST_SUITE_P(Radii, NeighbourSearchBruteForce,
                         ::testing::Values(Case{true, 0.05, 1.0}, Case{false, 0.05, 1.0}, Case{true, 0.13, 1.0},
                                           Case{false, 0.13, 1.0}, Case{true, 0.25, 1.0}, Case{true, 0.34, 1.4},
                                           Case{false, 0.6, 1.0}, Case{true, 0.5 * 0.5, 1.0}));

TEST(NeighbourSearch, LatticeAtCellEdgesAndMixedPeriodicity) {
  // Points exactly on a lattice whose spacing equals the cell size: every distance is a lattice
  // distance, the worst case for the strict "r < radius" test.
  Domain<2> dom;
  dom.lo = Vec<2>(0, 0);
  dom.hi = Vec<2>(1, 1);
  dom.periodic = {true, false};
  std::vector<Vec<2>> x;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) x.push_back(Vec<2>(i * 0.05, j * 0.05));
  compare_with_brute_force<2>(dom, 0.1, x);
  compare_with_brute_force<2>(dom, 0.1000001, x);
}

TEST(NeighbourSearch, ParticlesOutsideAnOpenBox) {
  Domain<2> dom;
  dom.periodic = {false, false};
  auto x = random_points<2>(dom, 300, 3);
  for (int i = 0; i < 30; ++i) x[i] += Vec<2>(1.5, -0.7);  // clamped into the edge cells
  compare_with_brute_force<2>(dom, 0.15, x);
}

TEST(NeighbourSearch, MortonOrderIsAPermutationAndGroupsCells) {
  Domain<2> dom;
  dom.periodic = {true, true};
  auto x = random_points<2>(dom, 2000, 5);
  NeighbourSearch<2> ns(dom, 0.1);
  auto perm = ns.morton_order(x.data(), static_cast<Index>(x.size()));
  auto sorted = perm;
  std::sort(sorted.begin(), sorted.end());
  for (Index i = 0; i < static_cast<Index>(sorted.size()); ++i) ASSERT_EQ(sorted[i], i);
  // After reordering, consecutive particles are close: the mean gap is far below a random order's.
  double gap_sorted = 0, gap_random = 0;
  for (std::size_t i = 1; i < x.size(); ++i) {
    gap_sorted += dom.separation(x[perm[i]], x[perm[i - 1]]).norm();
    gap_random += dom.separation(x[i], x[i - 1]).norm();
  }
  EXPECT_LT(gap_sorted, 0.25 * gap_random);
}

// extra_cell_runs against a count by brute force: the runs of consecutive particles in one cell
// (cells of 0.1 by floor, as the search bins them) less the distinct cells; 0 in Morton order, about
// n for a random order, and exactly 2 for one particle moved into another cell in mid-block.
TEST(NeighbourSearch, ExtraCellRunsCountTheParticlesOutOfTheirCellsRun) {
  Domain<2> dom;
  dom.periodic = {true, true};
  NeighbourSearch<2> ns(dom, 0.1);  // 10 x 10 cells of 0.1
  auto x = random_points<2>(dom, 2000, 9);
  const Index n = static_cast<Index>(x.size());
  auto brute = [&](const std::vector<Vec<2>>& p) {
    auto cell = [](const Vec<2>& q) { return std::make_pair(static_cast<int>(std::floor(q[0] / 0.1)), static_cast<int>(std::floor(q[1] / 0.1))); };
    std::set<std::pair<int, int>> cells;
    Index runs = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      cells.insert(cell(p[i]));
      runs += i == 0 || cell(p[i]) != cell(p[i - 1]);
    }
    return runs - static_cast<Index>(cells.size());
  };
  const Index random_order = ns.extra_cell_runs(x.data(), n);
  EXPECT_EQ(random_order, brute(x));
  EXPECT_GT(random_order, n / 2);
  const auto perm = ns.morton_order(x.data(), n);
  std::vector<Vec<2>> xs(x.size());
  for (Index i = 0; i < n; ++i) xs[i] = x[perm[i]];
  EXPECT_EQ(ns.extra_cell_runs(xs.data(), n), 0);
  // A particle in the middle of its cell's run, moved one cell over along x (it stays clear of the
  // run's ends, so its old run splits in two and it makes a run of its own).
  Index mid = -1;
  for (Index i = 1; i + 1 < n && mid < 0; ++i)
    if (ns.extra_cell_runs(&xs[i - 1], 3) == 0 && xs[i][0] < 0.85) mid = i;  // i - 1, i, i + 1 in one cell
  ASSERT_GE(mid, 0);
  xs[mid][0] += 0.1;
  EXPECT_EQ(ns.extra_cell_runs(xs.data(), n), 2);
  EXPECT_EQ(brute(xs), 2);
}

// A run builds its Verlet list on the Morton reordering's grid (cells wider than the list radius):
// particles in that grid's order give rows sorted with no sort, and particles moved since (a few, or
// all by more than a cell) must be sorted back. Each case against brute force.
template <int D>
void reordering_grid_matches_brute_force(std::array<bool, D> periodic, int n, unsigned seed) {
  Domain<D> dom;
  dom.periodic = periodic;
  const double radius = 0.1, cell = 0.13;
  auto x = random_points<D>(dom, n, seed);
  const NeighbourSearch<D> ordering(dom, cell);
  const auto perm = ordering.morton_order(x.data(), static_cast<Index>(n));
  std::vector<Vec<D>> xs(n);
  for (int i = 0; i < n; ++i) xs[i] = x[perm[i]];
  std::mt19937 rng(seed + 1);
  for (double move : {0.0, 0.02, 0.3}) {
    SCOPED_TRACE(::testing::Message() << "moved by up to " << move);
    std::uniform_real_distribution<double> u(-move, move);
    auto y = xs;
    for (auto& p : y)
      for (int k = 0; k < D; ++k) p[k] += u(rng);
    compare_with_brute_force<D>(dom, radius, y, cell);
  }
}

TEST(NeighbourSearch, BuildOnTheReorderingGridMatchesBruteForce2D) { reordering_grid_matches_brute_force<2>({true, false}, 900, 41); }
TEST(NeighbourSearch, BuildOnTheReorderingGridMatchesBruteForce3D) { reordering_grid_matches_brute_force<3>({true, true, false}, 1500, 42); }

TEST(NeighbourSearch, RadiusAboveHalfPeriodicBoxIsRefused) {
  Domain<2> dom;
  dom.periodic = {true, true};
  EXPECT_THROW(NeighbourSearch<2>(dom, 0.51), std::invalid_argument);
}

// The pair loops wrap a separation with Domain::Image (whole vectors, no branch) and the vectorised
// selection with the scalar Domain::nearest_image: the two must give the same bits, on the half box
// exactly, next to it, and at random (the last axis not periodic: never wrapped).
template <int D>
void image_agrees_with_nearest_image() {
  Domain<D> dom;
  for (int k = 0; k < D; ++k) {
    dom.lo[k] = -0.3 + 0.4 * k;
    dom.hi[k] = dom.lo[k] + 1.0 + 0.7 * k;
    dom.periodic[k] = k + 1 < D;
  }
  const auto im = dom.image();
  std::vector<double> probe;
  for (int k = 0; k < D; ++k) {
    const double L = dom.hi[k] - dom.lo[k], h = 0.5 * L;
    for (double v : {h, -h, L, -L, 0.0})
      for (double s : {v, std::nextafter(v, kInf), std::nextafter(v, -kInf)}) probe.push_back(s);
  }
  std::mt19937 rng(7 + D);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int q = 0; q < 3000; ++q) probe.push_back(u(rng));
  std::size_t wrapped = 0;
  for (std::size_t q = 0; q + D <= probe.size(); ++q) {
    Vec<D> d;
    for (int k = 0; k < D; ++k) d[k] = probe[q + k];
    const Vec<D> got = im.apply(d);
    for (int k = 0; k < D; ++k) {
      const double want = dom.periodic[k] ? Domain<D>::nearest_image(d[k], dom.hi[k] - dom.lo[k]) : d[k];
      EXPECT_EQ(std::memcmp(&got[k], &want, sizeof(double)), 0) << "axis " << k << ", d = " << d[k];
      wrapped += want != d[k];
    }
    EXPECT_EQ(dom.separation(d, Vec<D>::Zero()), got);
    // With a mask of axes: those as above; the others as they are wherever the minimum image
    // would not move them, |d_k| <= L_k/2 (the rows of a list; 2D applies every axis regardless).
    for (unsigned axes = 0; axes < (1u << D); ++axes) {
      const Vec<D> part = im.apply(d, axes);
      for (int k = 0; k < D; ++k) {
        if (!(axes >> k & 1u) && got[k] != d[k]) continue;
        EXPECT_EQ(std::memcmp(&part[k], &got[k], sizeof(double)), 0) << "axis " << k << ", mask " << axes << ", d = " << d[k];
      }
    }
  }
  EXPECT_GT(wrapped, 1000u);  // the probes do reach the images
}

TEST(Domain, ImageAgreesWithNearestImage2D) { image_agrees_with_nearest_image<2>(); }
TEST(Domain, ImageAgreesWithNearestImage3D) { image_agrees_with_nearest_image<3>(); }

}  // namespace

namespace {

// What every step uses: a Verlet list of j only (built at a radius with skin) from which the pairs
// inside the true radius are selected at moved positions. The selection must be exactly brute force
// (same rows, self first then increasing index, rij bit for bit the minimum image), in 2D and 3D
// with periodic axes (rows near a periodic face take the minimum image, interior rows do not).
// r is sqrt(d0^2 + d1^2 + d2^2) summed without FMA (neighbours.cpp is built so); this file's own
// d.norm() may be fused by the compiler, so r is held to 2 ulp of it, not to the bit.
template <int D>
void select_matches_brute_force(std::array<bool, D> periodic, unsigned seed) {
  Domain<D> dom;
  dom.periodic = periodic;
  auto x = random_points<D>(dom, D == 2 ? 900 : 1500, seed);
  const double radius = D == 2 ? 0.08 : 0.15, skin = 0.2;
  NeighbourSearch<D> ns(dom, radius * (1 + skin));
  NeighbourList<D> verlet, nl;
  ns.build(x.data(), static_cast<Index>(x.size()), verlet, false);
  EXPECT_TRUE(verlet.r.empty());
  std::mt19937 rng(seed + 1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto& p : x) {
    Vec<D> d;
    for (int k = 0; k < D; ++k) d[k] = u(rng);
    p += 0.49 * skin * radius * d.normalized() * std::abs(u(rng));
    dom.wrap(p);
  }
  ns.select(x.data(), static_cast<Index>(x.size()), verlet, radius, nl);
  std::size_t total = 0;
  for (Index i = 0; i < static_cast<Index>(x.size()); ++i) {
    std::vector<Index> expect;
    for (Index j = 0; j < static_cast<Index>(x.size()); ++j)
      if (j != i && dom.separation(x[i], x[j]).squaredNorm() < radius * radius) expect.push_back(j);
    ASSERT_EQ(nl.j[nl.begin(i)], i) << "self first";
    std::vector<Index> got;
    for (Index k = nl.begin(i) + 1; k < nl.end(i); ++k) {
      const Vec<D> d = dom.separation(x[i], x[nl.j[k]]);
      EXPECT_EQ((nl.rij(i, k) - d).norm(), 0.0);
      EXPECT_NEAR(nl.r[k], d.norm(), 4 * std::numeric_limits<double>::epsilon() * d.norm());
      got.push_back(nl.j[k]);
    }
    EXPECT_EQ(got, expect) << "particle " << i;
    total += got.size() + 1;
  }
  EXPECT_EQ(nl.active_pairs(), total);
  // The pair loops' rij (NeighbourRange: the minimum image on the row's wrap axes only) is the
  // minimum image bit for bit, in rows near no face, near one, and near an edge of two.
  typename NeighbourList<D>::Class cl;
  cl.w.assign(nl.pairs(), 0.0);
  cl.f.assign(nl.pairs(), 0.0);
  int periodic_axes = 0;
  for (int k = 0; k < D; ++k) periodic_axes += periodic[k];
  std::vector<std::size_t> rows_by_axes(D + 1, 0);
  for (Index i = 0; i < static_cast<Index>(x.size()); ++i) {
    const unsigned axes = nl.wrap[i];
    for (int k = 0; k < D; ++k)
      if (!periodic[k]) { EXPECT_EQ(axes >> k & 1u, 0u) << "a closed axis never wraps"; }
    ++rows_by_axes[static_cast<std::size_t>(__builtin_popcount(axes))];
    for (const auto q : NeighbourRange<D>(nl, cl, i)) {
      const Vec<D> d = dom.separation(x[i], x[q.j]);
      EXPECT_EQ(std::memcmp(q.rij.data(), d.data(), sizeof(d)), 0) << "particle " << i << ", neighbour " << q.j;
    }
  }
  for (int a = 0; a <= periodic_axes; ++a) EXPECT_GT(rows_by_axes[static_cast<std::size_t>(a)], 0u) << a << " wrap axes";
}

// select_classes splits every row by the supports of the list's classes: the pairs of each band
// are those of the plain selection in that distance range, in the same order, with the same r (the
// narrow band of a row is exactly what a selection at the narrow radius gives). Two supports take
// the split inside the selection, three a separate pass; both must agree with the plain rows.
template <int D>
void banded_select_matches_plain(std::array<bool, D> periodic, unsigned seed, std::vector<double> supports) {
  Domain<D> dom;
  dom.periodic = periodic;
  auto x = random_points<D>(dom, D == 2 ? 900 : 1500, seed);
  const double radius = *std::max_element(supports.begin(), supports.end()), skin = 0.2;
  NeighbourSearch<D> ns(dom, radius * (1 + skin));
  NeighbourList<D> verlet, plain, banded;
  const Index n = static_cast<Index>(x.size());
  ns.build(x.data(), n, verlet, false);
  for (double s : supports) banded.classes.push_back({s / 2, s, {}, {}, {}});
  ns.select(x.data(), n, verlet, radius, plain);
  ns.select_classes(x.data(), n, verlet, radius, banded);
  std::vector<double> sorted = supports;
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  for (std::size_t c = 0; c < supports.size(); ++c) EXPECT_EQ(banded.classes[c].ends.empty(), supports[c] == radius) << c;
  for (Index i = 0; i < n; ++i) {
    ASSERT_EQ(banded.end(i) - banded.begin(i), plain.end(i) - plain.begin(i)) << i;
    ASSERT_EQ(banded.j[banded.begin(i)], i) << "self first";
    // The plain row regrouped band by band (stable), as the banded row must be.
    std::vector<std::pair<Index, double>> expect;
    for (std::size_t q = 0; q < sorted.size(); ++q)
      for (Index k = plain.begin(i); k < plain.end(i); ++k) {
        const double r = plain.r[k];
        if (r < sorted[q] && (q == 0 || r >= sorted[q - 1])) expect.emplace_back(plain.j[k], r);
      }
    std::vector<std::pair<Index, double>> got;
    for (Index k = banded.begin(i); k < banded.end(i); ++k) got.emplace_back(banded.j[k], banded.r[k]);
    ASSERT_EQ(got, expect) << "particle " << i;
    for (std::size_t c = 0; c < supports.size(); ++c) {
      Index inside = 0;
      for (Index k = plain.begin(i); k < plain.end(i); ++k) inside += plain.r[k] < supports[c];
      ASSERT_EQ(banded.end(i, c) - banded.begin(i), inside) << "particle " << i << " class " << c;
    }
  }
}

TEST(NeighbourSearch, SelectSplitsRowsByKernelSupport2D) { banded_select_matches_plain<2>({true, true}, 31, {0.05, 0.08}); }
TEST(NeighbourSearch, SelectSplitsRowsByKernelSupport3D) { banded_select_matches_plain<3>({true, false, true}, 32, {0.15, 0.1, 0.15}); }
TEST(NeighbourSearch, SelectSplitsRowsByThreeKernelSupports) { banded_select_matches_plain<2>({true, false}, 33, {0.08, 0.03, 0.05, 0.03}); }

// select_classes with a kernel fills w and f while it selects (whole-row classes chunk by chunk, the
// others after the split): the values must be those of fill_kernel_class on the finished list, bit
// for bit, for the classes asked for, and no others filled.
template <int D>
void fused_kernel_fill_matches_separate(std::vector<double> supports, std::vector<bool> fill) {
  Domain<D> dom;
  dom.periodic.fill(true);
  auto x = random_points<D>(dom, D == 2 ? 900 : 1500, 41);
  const double radius = *std::max_element(supports.begin(), supports.end());
  NeighbourSearch<D> ns(dom, radius * 1.2);
  NeighbourList<D> verlet, fused, separate;
  const Index n = static_cast<Index>(x.size());
  ns.build(x.data(), n, verlet, false);
  auto& ke = Registry::instance().get(PluginKind::Kernel, "quintic_spline", "", "");
  const auto kernel = ke.kernel(D, validate_params(ke.info.params, json::object(), "", ""));
  for (double s : supports) {
    fused.classes.push_back({s / kernel->support_factor(), s, {}, {}, {}});
    separate.classes.push_back(fused.classes.back());
  }
  EXPECT_EQ(ns.select_classes(x.data(), n, verlet, radius, separate), 0.0) << "no kernel, no kernel time";
  for (std::size_t c = 0; c < supports.size(); ++c)
    if (fill[c]) fill_kernel_class(separate, c, *kernel);
  EXPECT_GT(ns.select_classes(x.data(), n, verlet, radius, fused, kernel.get(), fill), 0.0);
  for (std::size_t c = 0; c < supports.size(); ++c) {
    if (!fill[c]) {
      EXPECT_TRUE(fused.classes[c].w.empty() && fused.classes[c].f.empty()) << "class " << c << " was not asked for";
      continue;
    }
    const auto &a = fused.classes[c], &b = separate.classes[c];
    ASSERT_EQ(a.w.size(), fused.pairs()) << "class " << c << " was asked for";
    ASSERT_EQ(a.f.size(), fused.pairs()) << "class " << c << " was asked for";
    std::size_t nonzero = 0;
    for (Index i = 0; i < n; ++i) {
      ASSERT_EQ(fused.end(i, c), separate.end(i, c)) << i;
      for (Index k = fused.begin(i); k < fused.end(i, c); ++k) {
        ASSERT_EQ(std::memcmp(&a.w[k], &b.w[k], sizeof(double)), 0) << "class " << c << " particle " << i << " pair " << k;
        ASSERT_EQ(std::memcmp(&a.f[k], &b.f[k], sizeof(double)), 0) << "class " << c << " particle " << i << " pair " << k;
        nonzero += a.w[k] != 0;
      }
    }
    EXPECT_GT(nonzero, static_cast<std::size_t>(n)) << "class " << c << " has kernel values beyond the self pairs";
  }
}

TEST(NeighbourSearch, KernelFilledWithTheSelectMatchesASeparateFill2D) { fused_kernel_fill_matches_separate<2>({0.06}, {true}); }
TEST(NeighbourSearch, KernelFilledWithTheSelectMatchesASeparateFill3D) { fused_kernel_fill_matches_separate<3>({0.15}, {true}); }
TEST(NeighbourSearch, KernelFilledWithTheSelectMatchesASeparateFillTwoSupports) {
  fused_kernel_fill_matches_separate<2>({0.08, 0.05}, {true, true});
  fused_kernel_fill_matches_separate<3>({0.12, 0.15}, {false, true});
}
TEST(NeighbourSearch, KernelFilledWithTheSelectMatchesASeparateFillThreeSupports) {
  fused_kernel_fill_matches_separate<2>({0.08, 0.03, 0.05}, {true, false, true});
}

TEST(NeighbourSearch, SelectFromAVerletListMatchesBruteForce2D) { select_matches_brute_force<2>({true, false}, 21); }
TEST(NeighbourSearch, SelectFromAVerletListMatchesBruteForce2DFullyPeriodic) { select_matches_brute_force<2>({true, true}, 22); }
TEST(NeighbourSearch, SelectFromAVerletListMatchesBruteForce3D) { select_matches_brute_force<3>({true, true, false}, 23); }

}  // namespace
