#pragma once
// Cell-linked neighbour search and the per-step neighbour list (CSR) that every pass reuses.
#include <meniscus/kernel.hpp>
#include <meniscus/types.hpp>

#include <vector>

namespace meniscus {

// Pair data for every i and each neighbour j with |x_i - x_j| < radius (self included, first).
// Row i is [offsets[i], ends[i]); rows are contiguous within each span and spans cover every row
// (a list from select() leaves unused room between spans). For each smoothing-length class c:
// w[c][k] = W(r_k, h_c), f[c][k] = (dW/dr)/r so that grad_i W_ij = f * rij.
// With several classes of different supports, select_classes() orders each row by support band
// (the pairs inside the narrowest support first, each band by increasing index) and gives every
// narrower class its own row ends: a pass of class c walks [offsets[i], end(i, c)) only, and class
// c's w and f are defined there only. A pass with the narrow kernel then pays for its own pairs, not
// for those of the widest kernel in the scheme.
// rij = x_i - x_j (minimum image) is not stored but recomputed from the positions the pairs were
// found at: a gather of x_j from cache costs less than streaming D doubles per pair through every
// pass (the passes are memory-bound), and it is bit-identical to what the search computed.
template <int D>
struct NeighbourList {
  std::vector<Index> offsets;  // size n+1: row starts (offsets[n]: the room of the arrays)
  std::vector<Index> ends;     // size n: row ends
  std::vector<Index> j;
  std::vector<double> r;
  const Vec<D>* x = nullptr;        // the positions the pairs were found at (valid until they move)
  Domain<D> domain;                 // for the minimum image
  // Per row, the axes (bit k: axis k) across whose periodic faces the row may reach an image, 0 for
  // most rows: a particle farther than the list radius from both faces of an axis has every pair
  // within half a box on it, where the minimum image changes nothing.
  std::vector<unsigned char> wrap;
  struct Span {
    std::size_t b, e;  // pair range [b, e) holding whole consecutive rows
  };
  std::vector<Span> spans;
  struct Class {
    double h = 0, support = 0;
    std::vector<double> w, f;
    std::vector<Index> ends;  // size n when narrower than the list (see partition_classes), else empty
  };
  std::vector<Class> classes;

  Index particles() const { return offsets.empty() ? 0 : static_cast<Index>(offsets.size() - 1); }
  Index begin(Index i) const { return offsets[i]; }
  Index end(Index i) const { return ends[i]; }
  Index end(Index i, const Class& c) const { return c.ends.empty() ? ends[i] : c.ends[i]; }  // row end for class c
  Index end(Index i, std::size_t c) const { return end(i, classes[c]); }
  std::size_t pairs() const { return j.size(); }  // the room, including unused entries between spans
  std::size_t active_pairs() const {                // the pairs in rows
    std::size_t s = 0;
    for (const auto& sp : spans) s += sp.e - sp.b;
    return s;
  }
  std::size_t bytes() const;
  // x_i - x_j as the search computed it: the minimum image only in rows that may reach one.
  Vec<D> separation(bool wrap_row, const Vec<D>& xi, const Vec<D>& xj) const {
    return wrap_row ? domain.separation(xi, xj) : Vec<D>(xi - xj);
  }
  Vec<D> rij(Index i, Index k) const { return separation(wrap[i] != 0, x[i], x[j[k]]); }
};

template <int D>
class NeighbourSearch {
 public:
  // Cells are at least `radius` (and `min_cell`) wide; `radius` must not exceed half a periodic box
  // length. Cells as wide as another search's give its grid exactly (same domain): particles in
  // that search's Morton order then fill each cell with consecutive indices, and build() finds the
  // rows already sorted.
  NeighbourSearch(const Domain<D>& domain, double radius, double min_cell = 0);
  // A new radius (cell grid) for the same domain; the work buffers are kept, so a retuned Verlet
  // skin does not reallocate (and page-fault) everything the build uses.
  void set_radius(double radius, double min_cell = 0);

  // Fills offsets, j, r (and x, domain, wrap) of `out` for pairs closer than the radius. Each particle's row is the
  // particle itself, then its neighbours by increasing index (independent of threads and cells).
  // pair_data false: offsets, ends and j only (a Verlet list for select()). `x` must outlive the
  // use of the list's rij.
  void build(const Vec<D>* x, Index n, NeighbourList<D>& out, bool pair_data = true);

  // The pairs of `verlet` (a list built with a larger radius) closer than `radius` at positions x,
  // with r (rij from x), in the same row order; each row keeps its particle first. Rows are written in
  // fixed chunks of particles (one span each), so the result does not depend on the thread count.
  void select(const Vec<D>* x, Index n, const NeighbourList<D>& verlet, double radius, NeighbourList<D>& out) const;

  // select() with the rows split by the support bands of out.classes (see partition_classes): the
  // list radius is the widest support. With two supports the split is done while selecting.
  // With a kernel, also fills w and f of every class c with fill[c] set (as fill_kernel_class does,
  // bit for bit). A class that spans whole rows (one or two supports) is filled chunk by chunk right
  // after the chunk's rows are selected, while their r is still in cache (the separate fill read r
  // back from memory, and was bound by that stream), as long as a chunk's candidates fit in the
  // cache: in 2D, not in 3D at the usual h. Returns the seconds spent evaluating the kernel
  // (in the fused fill, thread 0's: the threads share the chunks evenly), so that the caller can
  // time the search and the kernel apart.
  double select_classes(const Vec<D>* x, Index n, const NeighbourList<D>& verlet, double radius, NeighbourList<D>& out,
                        const Kernel* kernel = nullptr, const std::vector<bool>& fill = {}) const;

  // A permutation that sorts particles along the Morton (Z-order) curve of their cells.
  std::vector<Index> morton_order(const Vec<D>* x, Index n) const;
  // How far the particles are from that order, in runs: the maximal runs of consecutive particles
  // in one cell, less the cells they occupy. 0 when every cell's particles are consecutive (right
  // after morton_order), and a particle that has moved into a neighbouring cell adds about two.
  Index extra_cell_runs(const Vec<D>* x, Index n) const;

  double radius() const { return radius_; }
  const std::array<int, D>& cells() const { return nc_; }

 private:
  std::array<int, D> cell_of(const Vec<D>& x) const;
  std::uint64_t morton_key(const Vec<D>& x) const;
  // The periodic axes (bit k: axis k) across whose faces a particle at x may have a neighbour
  // (within the list radius). A closed axis is never set, not even for a NaN position.
  unsigned char wrap_axes(const Vec<D>& x) const {
    unsigned m = 0;
    if (any_periodic_)
      for (int k = 0; k < D; ++k)
        m |= static_cast<unsigned>(domain_.periodic[k] && !(x[k] >= inner_lo_[k] && x[k] <= inner_hi_[k])) << k;
    return static_cast<unsigned char>(m);
  }
  // out's x, domain and room for one wrap flag per row; the flags too with wrap_flags (select()
  // sets them itself, row by row, where it loads x_i anyway).
  void set_geometry(const Vec<D>* x, Index n, NeighbourList<D>& out, bool wrap_flags = true) const;
  Domain<D> domain_;
  double radius_;
  std::array<int, D> nc_{};
  Vec<D> cell_size_;
  Vec<D> inner_lo_, inner_hi_;  // the box of particles farther than the radius from every periodic face
  bool any_periodic_ = false;
  std::vector<Index> cell_start_, cell_items_, particle_cell_, fill_;
  struct Buf {
    std::vector<Index> j;
    std::vector<double> r;
    Index begin = 0, end = 0, count = 0;
  };
  std::vector<Buf> bufs_;
  // The cells around one cell, each with the periodic image shift of its particles, ordered by first particle.
  struct CellBlock {
    std::array<int, 27> cells;
    std::array<Vec<D>, 27> shifts;
    int count = 0;
    std::size_t candidates = 0;  // particles in them
  };
  // build()'s parts: particles sorted into cells (returns the strides of the linear cell index), the
  // block around a particle's cell, and the threads' rows gathered into `out`.
  std::array<long, D> sort_into_cells(const Vec<D>* x, Index n);
  void cells_around(const Vec<D>& xi, const std::array<long, D>& stride, bool small_periodic, CellBlock& block) const;
  void gather_rows(NeighbourList<D>& out, Index n, int nt, bool pair_data);
  mutable std::vector<Buf> band_bufs_;  // select_classes: one row's outer band per thread
  // A class whose kernel select_impl evaluates after each chunk.
  struct Fused {
    double h;
    double *w, *f;
  };
  mutable std::vector<Fused> fused_;
  // The kernel step of select_classes: W and f of every fused class over the pairs b..e of one
  // chunk, right after the chunk's rows (its r still in cache); seconds added to *kernel_s.
  void fill_fused(const Kernel& kernel, const double* r, std::size_t b, std::size_t e, double* kernel_s) const;
  template <bool Banded>
  void select_impl(const Vec<D>* x, Index n, const NeighbourList<D>& verlet, double radius, NeighbourList<D>& out,
                   double inner_radius, Index* inner_ends, const Kernel* kernel = nullptr, double* kernel_s = nullptr) const;
  std::vector<Vec<D>> sorted_x_;
};

// Orders each row of `nl` (from select()) by the support bands of its classes and sets the row ends
// of every class narrower than the widest (Class::ends; cleared for the widest). Stable within a
// band, so a narrow class's pairs keep their order and its sums their round-off; the widest class
// sees its outer pairs after the inner ones. Nothing to do (and no cost) with one support.
template <int D>
void partition_classes(NeighbourList<D>& nl);

// Evaluates `kernel` for class `c` over its pairs (parallel, one virtual call per chunk of the list,
// or per row for a class narrower than the list).
template <int D>
void fill_kernel_class(NeighbourList<D>& nl, std::size_t c, const Kernel& kernel);

}  // namespace meniscus
