#include <meniscus/neighbours.hpp>

#include "neighbours_avx512.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <type_traits>

namespace meniscus {

template <int D>
std::size_t NeighbourList<D>::bytes() const {
  std::size_t b = offsets.capacity() * sizeof(Index) + ends.capacity() * sizeof(Index) + j.capacity() * sizeof(Index) +
                  r.capacity() * sizeof(double) + wrap.capacity();
  for (auto& c : classes) b += (c.w.capacity() + c.f.capacity()) * sizeof(double) + c.ends.capacity() * sizeof(Index);
  return b;
}

template <int D>
NeighbourSearch<D>::NeighbourSearch(const Domain<D>& domain, double radius, double min_cell) : domain_(domain) {
  set_radius(radius, min_cell);
}

template <int D>
void NeighbourSearch<D>::set_radius(double radius, double min_cell) {
  if (!(radius > 0)) throw std::invalid_argument("neighbour radius must be positive");
  radius_ = radius;
  const double cell = std::max(radius, min_cell);
  const Domain<D>& domain = domain_;
  any_periodic_ = false;
  const Vec<D> L = domain.length();
  for (int k = 0; k < D; ++k) {
    if (domain.periodic[k] && radius > 0.5 * L[k] * (1 + 1e-12))
      throw std::invalid_argument("neighbour radius exceeds half the periodic box length");
    nc_[k] = std::max(1, static_cast<int>(std::floor(L[k] / cell)));
    // Keep the grid bounded for huge open domains: cells only grow, which stays exact.
    nc_[k] = std::min(nc_[k], 1 << 20);
    cell_size_[k] = L[k] / nc_[k];
  }
  inner_lo_ = domain.lo;
  inner_hi_ = domain.hi;
  for (int k = 0; k < D; ++k) {
    if (!domain.periodic[k]) {
      inner_lo_[k] = -kInf;
      inner_hi_[k] = kInf;
    } else {
      // A margin over the radius: a pair found through an image at exactly the radius (lattice
      // points on the face) has its shifted separation rounded below it.
      any_periodic_ = true;
      const double reach = radius + 1e-9 * L[k];
      inner_lo_[k] += reach;
      inner_hi_[k] -= reach;
    }
  }
}

template <int D>
void NeighbourSearch<D>::set_geometry(const Vec<D>* x, Index n, NeighbourList<D>& out, bool wrap_flags) const {
  out.x = x;
  out.domain = domain_;
  out.wrap.resize(n);
  if (!wrap_flags) return;
#pragma omp parallel for schedule(static)
  for (Index i = 0; i < n; ++i) out.wrap[i] = wrap_axes(x[i]);
}

template <int D>
std::array<int, D> NeighbourSearch<D>::cell_of(const Vec<D>& x) const {
  std::array<int, D> c;
  for (int k = 0; k < D; ++k) {
    // Clamped in floating point before the cast: a particle thrown far away (or NaN) must not
    // overflow int (found by the fuzzer). Clamping is monotone, so adjacent cells stay adjacent.
    const double ck = std::floor((x[k] - domain_.lo[k]) / cell_size_[k]);
    c[k] = ck >= 0 ? (ck < nc_[k] ? static_cast<int>(ck) : nc_[k] - 1) : 0;
  }
  return c;
}


// Sorts a[0..n) by insertion while it takes at most `budget` moves, and says whether it finished:
// linear for a row that is sorted but for the few particles that changed cells since the last
// reorder. (A row far from sorted is left permuted, for std::sort.)
static bool insertion_sort_bounded(Index* a, Index n, Index budget) {
  for (Index k = 1; k < n; ++k) {
    const Index v = a[k];
    Index p = k;
    for (; p > 0 && a[p - 1] > v; --p) a[p] = a[p - 1];
    a[p] = v;
    budget -= k - p;
    if (budget < 0) return false;
  }
  return true;
}

// Orders a row's neighbours (after self, at bj[before]) by index, r with them when given: the sums then
// do not depend on the cell grid, so a larger h_factor elsewhere in the scheme leaves other equations
// bit-identical. With the cells visited by first index, a row is out of order only where particles
// changed cells since the last reorder, or where this grid is not the reordering's.
static void sort_row(Index* bj, double* br, Index before, Index w, std::vector<Index>& order, std::vector<Index>& tj,
                     std::vector<double>& tr) {
  const Index cnt = w - before;
  if (cnt <= 2 || std::is_sorted(bj + before + 1, bj + w)) return;
  if (!br) {
    if (!insertion_sort_bounded(bj + before + 1, cnt - 1, 2 * cnt)) std::sort(bj + before + 1, bj + w);
    return;
  }
  order.resize(cnt - 1);
  for (Index q = 0; q < cnt - 1; ++q) order[q] = before + 1 + q;
  std::sort(order.begin(), order.end(), [&](Index a, Index c) { return bj[a] < bj[c]; });
  tj.clear();
  tr.clear();
  for (Index q : order) {
    tj.push_back(bj[q]);
    tr.push_back(br[q]);
  }
  std::copy(tj.begin(), tj.end(), bj + before + 1);
  std::copy(tr.begin(), tr.end(), br + before + 1);
}

template <int D>
std::array<long, D> NeighbourSearch<D>::sort_into_cells(const Vec<D>* x, Index n) {
  std::array<long, D> stride;
  long ncells = 1;
  for (int k = 0; k < D; ++k) {
    stride[k] = ncells;
    ncells *= nc_[k];
  }
  particle_cell_.resize(n);
#pragma omp parallel for schedule(static)
  for (Index i = 0; i < n; ++i) {
    auto c = cell_of(x[i]);
    long lin = 0;
    for (int k = 0; k < D; ++k) lin += c[k] * stride[k];
    particle_cell_[i] = static_cast<Index>(lin);
  }
  // Counting sort of particles by cell; within a cell, increasing index (deterministic).
  cell_start_.assign(ncells + 1, 0);
  for (Index i = 0; i < n; ++i) ++cell_start_[particle_cell_[i] + 1];
  for (long c = 0; c < ncells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_items_.resize(n);
  fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (Index i = 0; i < n; ++i) cell_items_[fill_[particle_cell_[i]]++] = i;
  // Positions in cell order: the candidate loop then streams contiguous memory.
  sorted_x_.resize(n);
#pragma omp parallel for schedule(static)
  for (Index s = 0; s < n; ++s) sorted_x_[s] = x[cell_items_[s]];
  return stride;
}

// Neighbouring cells with the periodic image shift of each, so the inner loop needs no minimum-image
// branches. Axes with fewer than 3 periodic cells would visit a cell twice: there the cells are
// deduplicated and the minimum image is taken per pair instead.
template <int D>
void NeighbourSearch<D>::cells_around(const Vec<D>& xi, const std::array<long, D>& stride, bool small_periodic, CellBlock& block) const {
  const Vec<D> L = domain_.length();
  const auto ci = cell_of(xi);
  auto& cells = block.cells;
  auto& shifts = block.shifts;
  int ncell = 0;
  int total = 1;
  for (int k = 0; k < D; ++k) total *= 3;
  block.candidates = 0;
  for (int o = 0; o < total; ++o) {
    int rem = o;
    long lin = 0;
    bool ok = true;
    Vec<D> shift = Vec<D>::Zero();
    for (int k = 0; k < D; ++k) {
      int ck = ci[k] + (rem % 3) - 1;
      rem /= 3;
      if (ck < 0 || ck >= nc_[k]) {
        if (!domain_.periodic[k]) { ok = false; break; }
        shift[k] = ck < 0 ? -L[k] : L[k];
        ck = (ck + nc_[k]) % nc_[k];
      }
      lin += ck * stride[k];
    }
    if (!ok) continue;
    const int c = static_cast<int>(lin);
    if (small_periodic && std::find(cells.begin(), cells.begin() + ncell, c) != cells.begin() + ncell) continue;
    cells[ncell] = c;
    shifts[ncell++] = shift;
    block.candidates += static_cast<std::size_t>(cell_start_[c + 1] - cell_start_[c]);
  }
  // Cells by their first particle: in Morton order of this grid each cell's particles are a run of
  // consecutive indices, so the row comes out sorted and needs no sort.
  auto first_item = [&](int c) {
    return cell_start_[c + 1] > cell_start_[c] ? cell_items_[cell_start_[c]] : std::numeric_limits<Index>::max();
  };
  for (int q = 1; q < ncell; ++q) {
    const int c = cells[q];
    const Vec<D> sh = shifts[q];
    const Index key = first_item(c);
    int p = q;
    for (; p > 0 && first_item(cells[p - 1]) > key; --p) {
      cells[p] = cells[p - 1];
      shifts[p] = shifts[p - 1];
    }
    cells[p] = c;
    shifts[p] = sh;
  }
  block.count = ncell;
}

template <int D>
void NeighbourSearch<D>::gather_rows(NeighbourList<D>& out, Index n, int nt, bool pair_data) {
  for (Index i = 0; i < n; ++i) out.offsets[i + 1] += out.offsets[i];
  const std::size_t total = static_cast<std::size_t>(out.offsets[n]);
  out.j.resize(total);
  out.r.resize(pair_data ? total : 0);
  auto& bufs = bufs_;
#pragma omp parallel for schedule(static, 1) num_threads(nt)
  for (int t = 0; t < nt; ++t) {
    const Buf& b = bufs[t];
    if (b.begin >= b.end) continue;
    const std::size_t o = out.offsets[b.begin];
    std::copy(b.j.begin(), b.j.begin() + b.count, out.j.begin() + o);
    if (pair_data) std::copy(b.r.begin(), b.r.begin() + b.count, out.r.begin() + o);
  }
  out.ends.assign(out.offsets.begin() + 1, out.offsets.end());
  out.spans.assign(1, {0, total});
}

template <int D>
void NeighbourSearch<D>::build(const Vec<D>* x, Index n, NeighbourList<D>& out, bool pair_data) {
  const std::array<long, D> stride = sort_into_cells(x, n);
  bool small_periodic = false;
  for (int k = 0; k < D; ++k) small_periodic |= domain_.periodic[k] && nc_[k] < 3;
  const auto image = domain_.image();  // Domain::separation's constants, once per build, not per candidate

  const double R2 = radius_ * radius_;
  out.offsets.assign(n + 1, 0);
  const int nt = omp_get_max_threads();
  // Thread buffers persist between builds: fresh allocations would page-fault on every step.
  if (static_cast<int>(bufs_.size()) < nt) bufs_.resize(nt);
  auto& bufs = bufs_;
#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num(), tn = omp_get_num_threads();
    Buf& b = bufs[t];
    b.begin = static_cast<Index>((long long)n * t / tn);
    b.end = static_cast<Index>((long long)n * (t + 1) / tn);
    // b.j/b.r grow only (never shrink between builds), filled to bw: resizing them per row would
    // zero-fill the room again and again.
    Index bw = 0;
    CellBlock block;
    std::vector<Index> order, tj;
    std::vector<double> tr;
    // The neighbouring cells of the previous particle's cell: particles in Morton order come a
    // cell at a time, so most rows reuse them.
    Index last_cell = -1;
    for (Index i = b.begin; i < b.end; ++i) {
      const Index before = bw;
      if (particle_cell_[i] != last_cell) {
        last_cell = particle_cell_[i];
        cells_around(x[i], stride, small_periodic, block);
      }
      // Room for self plus every candidate, so the candidate loop writes without a capacity check.
      // (+8: the vector loop stores eight slots at a time.)
      const std::size_t need = static_cast<std::size_t>(bw) + 1 + block.candidates + 8;
      if (b.j.size() < need) b.j.resize(std::max(need, 2 * b.j.size()));
      if (pair_data && b.r.size() < b.j.size()) b.r.resize(b.j.size());
      Index* const bj = b.j.data();
      double* const br = pair_data ? b.r.data() : nullptr;
      bj[bw] = i;
      if (pair_data) br[bw] = 0.0;
      Index w = bw + 1;
      const Vec<D> xi = x[i];
      for (int q = 0; q < block.count; ++q) {
        const int c = block.cells[q];
        const Vec<D> sh = block.shifts[q];
        const Index s1 = cell_start_[c + 1];
        if (avx512::kAvailable && !small_periodic) {
          w = avx512::build_cell<D>(sorted_x_.data(), cell_items_.data(), cell_start_[c], s1, xi, sh, R2, i, bj, br, w);
          continue;
        }
        for (Index s = cell_start_[c]; s < s1; ++s) {
          const Vec<D> d = small_periodic ? image.apply(xi - sorted_x_[s]) : Vec<D>((xi - sorted_x_[s]) - sh);
          const double r2 = d.squaredNorm();
          const Index jj = cell_items_[s];
          // Written always, kept by advancing w (as in select): about a third of the candidates
          // are inside the radius, a branch there mispredicts often.
          bj[w] = jj;
          if (pair_data) br[w] = r2;
          w += static_cast<Index>((r2 < R2) & (jj != i));
        }
      }
      if (pair_data)
        for (Index k = bw + 1; k < w; ++k) br[k] = std::sqrt(br[k]);
      sort_row(bj, br, before, w, order, tj, tr);
      bw = w;
      out.offsets[i + 1] = w - before;
    }
    b.count = bw;
  }
  gather_rows(out, n, nt, pair_data);
  if (pair_data) set_geometry(x, n, out);
  else out.x = nullptr;
}

template <int D>
void NeighbourSearch<D>::select(const Vec<D>* x, Index n, const NeighbourList<D>& verlet, double radius,
                                NeighbourList<D>& out) const {
  select_impl<false>(x, n, verlet, radius, out, 0, nullptr);
}

// One row of select() without vector intrinsics: the candidates kb..ke of the Verlet row of a
// particle at xi, kept by r^2 < r2_max (Banded: the inner band r^2 < r2_in to the row at w, the
// outer to bj, br at *o), each stored as r^2 (the caller takes the square roots per chunk).
template <int D, bool Banded>
[[gnu::always_inline]] static inline Index select_row_scalar(const Vec<D>* x, const Vec<D>& xi, const Index* vj, Index kb, Index ke,
                                                             unsigned wrap_axes, const Domain<D>& dom, double r2_max,
                                                             [[maybe_unused]] double R2_in, Index* oj, double* orr, Index w,
                                                             [[maybe_unused]] Index* bj, [[maybe_unused]] double* br,
                                                             [[maybe_unused]] Index* o) {
  // The Verlet list streams from L3 or memory (the passes between two selects evict it), and
  // waiting on it was a third of the loop: fetch 1 kB ahead.
  for (Index k = kb; k < ke; k += 16) __builtin_prefetch(vj + k + 256);
  Index ob = 0;  // the outer band's count, in a local: through o it might alias the stores
  // Two loops, with and without the minimum image, and the positions read as plain doubles:
  // a branch on the row's wrap inside the loop made GCC spill d to the stack and reload it per
  // candidate.
  auto candidates = [&](auto wrapped) {
    constexpr bool kWrap = decltype(wrapped)::value;
    const double* const xb = x[0].data();
    double xiq[D], Lq[D];
    bool pq[D];
    for (int q = 0; q < D; ++q) {
      xiq[q] = xi[q];
      Lq[q] = dom.hi[q] - dom.lo[q];
      pq[q] = (wrap_axes >> q & 1u) != 0;  // the axes this row may wrap on (NeighbourList::wrap)
    }
    for (Index k = kb; k < ke; ++k) {
      const Index jj = vj[k];
      const double* const xj = xb + static_cast<std::ptrdiff_t>(D) * jj;
      double r2 = 0;
      for (int q = 0; q < D; ++q) {
        double d = xiq[q] - xj[q];
        if constexpr (kWrap) {
          if (pq[q]) d = Domain<D>::nearest_image(d, Lq[q]);
        }
        r2 = q == 0 ? d * d : r2 + d * d;
      }
      // Written always, kept by advancing w: no branch to mispredict on a disordered particle
      // set (twice as fast there as a branch); the slot past a row's last pair lies in its
      // Verlet room and is overwritten by the next row or left unused.
      oj[w] = jj;
      orr[w] = r2;  // r once the chunk is done
      if constexpr (Banded) {
        bj[ob] = jj;
        br[ob] = r2;
        ob += r2 < r2_max && !(r2 < R2_in);
        w += r2 < R2_in;
      } else {
        w += r2 < r2_max;
      }
    }
  };
  if (wrap_axes != 0) candidates(std::true_type{});
  else candidates(std::false_type{});
  if constexpr (Banded) *o += ob;
  return w;
}

// Particles per chunk of select(): one span each, and the unit of the fused kernel fill.
static constexpr Index kSelectChunk = 256;
// The fused fill pays while a chunk's candidates (j and r written, r read back) stay in L2: in 2D
// (about 50-65 per particle) it cut neighbours + kernel by a tenth, in 3D (about 380, a chunk's
// r alone 0.5 MB) the fill's stores slowed the select as much as the fill gained.
static constexpr std::size_t kFusedChunkCandidates = 32768;

template <int D>
template <bool Banded>
void NeighbourSearch<D>::select_impl(const Vec<D>* x, Index n, const NeighbourList<D>& verlet, double radius,
                                     NeighbourList<D>& out, double inner_radius, Index* inner_ends, const Kernel* kernel,
                                     double* kernel_s) const {
  // Chunks of rows, each written from the start of its rows' room in the Verlet list: active rows are
  // never longer than their Verlet rows, so a chunk's pairs fit, contiguous, without a prefix sum.
  constexpr Index kChunk = kSelectChunk;
  const Index nchunks = (n + kChunk - 1) / kChunk;
  const std::size_t room = verlet.j.size();
  out.offsets.resize(n + 1);
  out.ends.resize(n);
  out.j.resize(room);
  out.r.resize(room);
  out.spans.resize(nchunks);
  out.offsets[n] = static_cast<Index>(room);
  set_geometry(x, n, out, false);  // each row's wrap flag is set below
  const double R2 = radius * radius;
  [[maybe_unused]] const double R2_in = inner_radius * inner_radius;
  const Domain<D> dom = domain_;
  if constexpr (Banded) {
    // One buffer per thread for the outer band of a row, grown by its thread to the row at hand.
    const int nt = omp_get_max_threads();
    if (static_cast<int>(band_bufs_.size()) < nt) band_bufs_.resize(nt);
  }
#pragma omp parallel for schedule(static)
  for (Index c = 0; c < nchunks; ++c) {
    // Local copies: the outlined OpenMP body would otherwise reload the shared pointers after every
    // store (they might alias), which cost more than the distance test.
    const Index* const vj = verlet.j.data();
    const Index* const voff = verlet.offsets.data();
    const Index* const vend = verlet.ends.data();
    unsigned char* const wrap = out.wrap.data();
    Index* const oj = out.j.data();
    double* const orr = out.r.data();
    Index* const ooff = out.offsets.data();
    Index* const oend = out.ends.data();
    [[maybe_unused]] Buf* const band = Banded ? &band_bufs_[omp_get_thread_num()] : nullptr;
    const double r2_max = R2;
    const Index ib = c * kChunk, ie = std::min(n, ib + kChunk);
    Index w = voff[ib];
    const Index w0 = w;
    // The end of this chunk's room: the rows of the next chunk start there (another thread's).
    [[maybe_unused]] const Index limit = ie < n ? voff[ie] : static_cast<Index>(room);
    [[maybe_unused]] const Index vtotal = static_cast<Index>(room);
    const avx512::SelectConsts<D> cs(dom, r2_max, R2_in);
    for (Index i = ib; i < ie; ++i) {
      const Vec<D> xi = x[i];
      wrap[i] = wrap_axes(xi);
      ooff[i] = w;
      oj[w] = i;
      orr[w] = 0.0;
      ++w;
      const Index kb = voff[i] + 1, ke = vend[i];  // the first entry is i itself
      // The pairs inside the radius, in Verlet order, r^2 = |x_i - x_j|^2 with the minimum image
      // in rows that may reach one (as NeighbourList::rij recomputes x_i - x_j).
      [[maybe_unused]] Index o = 0;  // pairs of the outer band, in the buffer
      [[maybe_unused]] Index* bj = nullptr;
      [[maybe_unused]] double* br = nullptr;
      if constexpr (Banded) {
        // Room for every candidate of the row, plus the 8 slots a full-width store may write past.
        const std::size_t need = static_cast<std::size_t>(ke - kb) + 8;
        if (band->j.size() < need) {
          band->j.resize(need);
          band->r.resize(need);
        }
        bj = band->j.data();
        br = band->r.data();
      }
      if constexpr (avx512::kAvailable) w = avx512::select_row<D, Banded>(x, xi, vj, kb, ke, wrap[i], cs, oj, orr, w, limit, vtotal, bj, br, &o);
      else w = select_row_scalar<D, Banded>(x, xi, vj, kb, ke, wrap[i], dom, r2_max, R2_in, oj, orr, w, bj, br, &o);
      if constexpr (Banded) {
        // The inner band ends here; the outer follows it, each in Verlet order.
        inner_ends[i] = w;
        std::copy_n(bj, o, oj + w);
        std::copy_n(br, o, orr + w);
        w += o;
      }
      oend[i] = w;
    }
    // The scalar rows leave r^2: the square roots in one contiguous, vectorised sweep (one per pair
    // in the row loop, each of ~20 cycles' latency, took half of this function's time).
    if constexpr (!avx512::kAvailable) {
#pragma omp simd
      for (Index k = w0; k < w; ++k) orr[k] = std::sqrt(orr[k]);
    }
    out.spans[c] = {static_cast<std::size_t>(w0), static_cast<std::size_t>(w)};
    // The chunk's r is still in cache: W and dW/dr/r now, not in a pass of their own.
    if (kernel && w > w0) fill_fused(*kernel, orr, static_cast<std::size_t>(w0), static_cast<std::size_t>(w), kernel_s);
  }
}

template <int D>
void NeighbourSearch<D>::fill_fused(const Kernel& kernel, const double* r, std::size_t b, std::size_t e, double* kernel_s) const {
  // Timed on the first thread only: its share of the fill stands for the wall time of all of them.
  const bool timed = omp_get_thread_num() == 0;
  const auto t0 = timed ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};
  for (const Fused& fc : fused_) kernel.evaluate(r + b, e - b, fc.h, fc.w + b, fc.f + b);
  if (timed) *kernel_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The distinct supports of nl's classes narrower than the widest, ascending (the band edges). The
// narrower classes get row ends sized to the list, the widest none; band_ends[q] is the ends array of
// the first class of band q's support, which the split fills.
template <int D>
static std::vector<double> support_bands(NeighbourList<D>& nl, std::vector<Index*>& band_ends) {
  double widest = 0;
  for (const auto& c : nl.classes) widest = std::max(widest, c.support);
  std::vector<double> bands;
  for (const auto& c : nl.classes)
    if (c.support < widest) bands.push_back(c.support);
  std::sort(bands.begin(), bands.end());
  bands.erase(std::unique(bands.begin(), bands.end()), bands.end());
  band_ends.assign(bands.size(), nullptr);
  for (auto& c : nl.classes) {
    if (!(c.support < widest)) {
      c.ends.clear();
      continue;
    }
    const auto q = std::lower_bound(bands.begin(), bands.end(), c.support) - bands.begin();
    c.ends.resize(static_cast<std::size_t>(nl.particles()));
    if (!band_ends[q]) band_ends[q] = c.ends.data();
  }
  return bands;
}

// Gives every other class of a band's support the row ends the split wrote for the first.
template <int D>
static void share_band_ends(NeighbourList<D>& nl, const std::vector<double>& bands, const std::vector<Index*>& band_ends) {
  for (auto& c : nl.classes)
    if (!c.ends.empty()) {
      const auto q = std::lower_bound(bands.begin(), bands.end(), c.support) - bands.begin();
      if (band_ends[q] != c.ends.data()) std::copy_n(band_ends[q], c.ends.size(), c.ends.data());
    }
}

template <int D>
static void partition_rows(NeighbourList<D>& nl, const std::vector<double>& bands, const std::vector<Index*>& band_ends);

template <int D>
double NeighbourSearch<D>::select_classes(const Vec<D>* x, Index n, const NeighbourList<D>& verlet, double radius,
                                          NeighbourList<D>& out, const Kernel* kernel, const std::vector<bool>& fill) const {
  out.offsets.resize(n + 1);  // particles() sizes the class ends
  std::vector<Index*> band_ends;
  const std::vector<double> bands = support_bands(out, band_ends);
  auto wanted = [&](std::size_t c) { return kernel && c < fill.size() && fill[c]; };
  // Whole-row classes are filled inside the select unless a later pass reorders the rows (three or
  // more supports) or the chunks outgrow the cache.
  const bool small_chunks = n <= 0 || verlet.j.size() / static_cast<std::size_t>(n) * kSelectChunk <= kFusedChunkCandidates;
  auto in_select = [&](std::size_t c) { return wanted(c) && small_chunks && bands.size() <= 1 && out.classes[c].ends.empty(); };
  fused_.clear();
  for (std::size_t c = 0; c < out.classes.size(); ++c)
    if (in_select(c)) {
      auto& cl = out.classes[c];
      cl.w.resize(verlet.j.size());  // the room select() gives the list
      cl.f.resize(verlet.j.size());
      fused_.push_back({cl.h, cl.w.data(), cl.f.data()});
    }
  const Kernel* const fk = fused_.empty() ? nullptr : kernel;
  double kernel_s = 0;
  if (bands.size() == 1) {
    // Two supports: the rows are split while they are selected (no second pass over the pairs).
    select_impl<true>(x, n, verlet, radius, out, bands[0], band_ends[0], fk, &kernel_s);
  } else {
    select_impl<false>(x, n, verlet, radius, out, 0, nullptr, fk, &kernel_s);
    // Three or more supports: a separate pass sorts the rows by band.
    if (!bands.empty()) partition_rows(out, bands, band_ends);
  }
  share_band_ends(out, bands, band_ends);
  const auto t0 = std::chrono::steady_clock::now();
  bool separate = false;
  for (std::size_t c = 0; c < out.classes.size(); ++c)
    if (wanted(c) && !in_select(c)) {
      fill_kernel_class(out, c, *kernel);
      separate = true;
    }
  if (separate) kernel_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return kernel_s;
}

static inline std::uint64_t spread_bits(std::uint64_t v, int dims) {
  std::uint64_t out = 0;
  for (int b = 0; b < 64 / dims; ++b) out |= ((v >> b) & 1ull) << (b * dims);
  return out;
}

template <int D>
std::uint64_t NeighbourSearch<D>::morton_key(const Vec<D>& x) const {
  const auto c = cell_of(x);
  std::uint64_t key = 0;
  for (int k = 0; k < D; ++k) key |= spread_bits(static_cast<std::uint64_t>(c[k]), D) << k;
  return key;
}

template <int D>
std::vector<Index> NeighbourSearch<D>::morton_order(const Vec<D>* x, Index n) const {
  std::vector<std::pair<std::uint64_t, Index>> keys(n);
#pragma omp parallel for schedule(static)
  for (Index i = 0; i < n; ++i) keys[i] = {morton_key(x[i]), i};
  std::sort(keys.begin(), keys.end());
  std::vector<Index> perm(n);
  for (Index i = 0; i < n; ++i) perm[i] = keys[i].second;
  return perm;
}

template <int D>
Index NeighbourSearch<D>::extra_cell_runs(const Vec<D>* x, Index n) const {
  // The key of each run's first particle, per thread, then the distinct keys among them: a few per
  // cell once the particles are in order, so the sort is short.
  std::vector<std::vector<std::uint64_t>> heads(omp_get_max_threads());
#pragma omp parallel
  {
    auto& mine = heads[omp_get_thread_num()];
#pragma omp for schedule(static)
    for (Index i = 0; i < n; ++i)
      if (i == 0 || cell_of(x[i]) != cell_of(x[i - 1])) mine.push_back(morton_key(x[i]));
  }
  std::vector<std::uint64_t> keys;
  for (auto& h : heads) keys.insert(keys.end(), h.begin(), h.end());
  const auto runs = static_cast<Index>(keys.size());
  std::sort(keys.begin(), keys.end());
  return runs - static_cast<Index>(std::unique(keys.begin(), keys.end()) - keys.begin());
}

template <int D>
void partition_classes(NeighbourList<D>& nl) {
  std::vector<Index*> band_ends;
  const std::vector<double> bands = support_bands(nl, band_ends);
  if (!bands.empty()) partition_rows(nl, bands, band_ends);
  share_band_ends(nl, bands, band_ends);
}

// band q of a pair is the number of band edges its r reaches (band 0: inside the narrowest).
template <int D>
static void partition_rows(NeighbourList<D>& nl, const std::vector<double>& bands, const std::vector<Index*>& band_ends) {
  const Index n = nl.particles();
  const int m = static_cast<int>(bands.size());
#pragma omp parallel
  {
    // A counting sort of each row by band, stable: the row is copied aside (it fits in L1), its
    // bands counted, and every pair scattered to the next slot of its band. Rows are disjoint, so
    // each is reordered by the thread that owns it.
    std::vector<Index> tj;
    std::vector<double> tr;
    std::vector<Index> pos(static_cast<std::size_t>(m) + 1);
    Index* const jj = nl.j.data();
    double* const rr = nl.r.data();
    const Index* const off = nl.offsets.data();
    const Index* const end = nl.ends.data();
    const double* const bd = bands.data();
#pragma omp for schedule(static)
    for (Index i = 0; i < n; ++i) {
      const Index b = off[i], e = end[i], len = e - b;
      std::fill(pos.begin(), pos.end(), 0);
      for (Index k = b; k < e; ++k) {
        int band = 0;
        for (int q = 0; q < m; ++q) band += rr[k] >= bd[q];
        ++pos[band];
      }
      // pos[q]: the start of band q; band_ends[q][i] its end (= the start of q + 1).
      Index start = b;
      for (int q = 0; q <= m; ++q) {
        const Index c = pos[q];
        pos[q] = start;
        start += c;
        if (q < m) band_ends[q][i] = start;
      }
      if (pos[1] == e) continue;  // every pair in band 0: nothing moves
      tj.assign(jj + b, jj + e);
      tr.assign(rr + b, rr + e);
      for (Index t = 0; t < len; ++t) {
        int band = 0;
        for (int q = 0; q < m; ++q) band += tr[t] >= bd[q];
        const Index d = pos[band]++;
        jj[d] = tj[t];
        rr[d] = tr[t];
      }
    }
  }
}

template <int D>
void fill_kernel_class(NeighbourList<D>& nl, std::size_t c, const Kernel& kernel) {
  auto& cl = nl.classes[c];
  const std::size_t np = nl.pairs();
  cl.w.resize(np);
  cl.f.resize(np);
  if (!cl.ends.empty()) {
    // A narrower class: its band of each row only (one virtual call per row, a few dozen pairs).
    const Index n = nl.particles();
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i) {
      const Index b = nl.offsets[i], e = cl.ends[i];
      if (e > b) kernel.evaluate(nl.r.data() + b, static_cast<std::size_t>(e - b), cl.h, cl.w.data() + b, cl.f.data() + b);
    }
    return;
  }
  // Over the spans only (a selected list has unused room between them); one virtual call per span.
  const long ns = static_cast<long>(nl.spans.size());
#pragma omp parallel for schedule(static)
  for (long q = 0; q < ns; ++q) {
    const std::size_t b = nl.spans[q].b, e = nl.spans[q].e;
    if (e > b) kernel.evaluate(nl.r.data() + b, e - b, cl.h, cl.w.data() + b, cl.f.data() + b);
  }
}

template struct NeighbourList<2>;
template struct NeighbourList<3>;
template class NeighbourSearch<2>;
template class NeighbourSearch<3>;
template void partition_classes<2>(NeighbourList<2>&);
template void partition_classes<3>(NeighbourList<3>&);
template void fill_kernel_class<2>(NeighbourList<2>&, std::size_t, const Kernel&);
template void fill_kernel_class<3>(NeighbourList<3>&, std::size_t, const Kernel&);

}  // namespace meniscus
