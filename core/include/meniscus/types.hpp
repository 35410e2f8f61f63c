#pragma once
// Basic types shared by the core and every plugin.
// GCC 12 warns that the undefined pass-through operand of its own AVX-512 intrinsics "may be used
// uninitialized" wherever Eigen's vector reductions and products are inlined (GCC bug 105593, fixed
// in GCC 13; about 50 warnings in a native build on an AVX-512 machine). Eigen, which includes the
// intrinsics' headers, is included here with those warnings off, so only the warnings located in
// those headers are silenced. (A file that includes Eigen itself includes this header first.)
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <Eigen/Core>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#include <array>
#include <cstdint>
#include <limits>

namespace meniscus {

using Index = std::int32_t;
template <int D>
using Vec = Eigen::Matrix<double, D, 1>;

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kPi = 3.14159265358979323846;

// Axis-aligned simulation box; periodic axes wrap with the minimum-image convention.
template <int D>
struct Domain {
  Vec<D> lo = Vec<D>::Zero();
  Vec<D> hi = Vec<D>::Ones();
  std::array<bool, D> periodic{};

  Vec<D> length() const { return hi - lo; }

  // The minimum image: per axis d - L where d > L/2, d + L where d < -L/2, with L/2 = inf on an
  // axis that is not periodic. Built once (per row of a pair loop), applied per pair. In 2D Eigen
  // holds d in one SSE register and select() is a compare and a blend, with no branch (writing the
  // components one at a time cost a store and a reload through the stack per pair). A Vec3 is three
  // scalars, where select() compiled to branches and stack traffic, so 3D subtracts the shift
  // L [d > L/2] - L [d < -L/2] (exact: L or 0 each) from each component instead. (That form in 2D
  // changed how the compiler fused the pair loops' accumulation, and so their bits, in two of the
  // id-check runs.) Both give nearest_image's bits (tests: Domain.ImageAgreesWithNearestImage2D/3D).
  struct Image {
    Vec<D> L = Vec<D>::Zero(), half = Vec<D>::Constant(kInf);
    Vec<D> apply(const Vec<D>& d) const {
      if constexpr (D == 2) {
        return (d.array() > half.array()).select(d - L, (d.array() < -half.array()).select(d + L, d));
      } else {
        return apply(d, (1u << D) - 1u);  // a closed axis's shift is 0 * 0 - 0 * 0
      }
    }
    // apply() on the axes in the bit mask `axes` only (bit k: axis k), the others left as they are,
    // which is what apply() does to them whenever |d_k| <= L_k/2 (NeighbourList::wrap: a row whose
    // particle is out of reach of an axis's faces has every pair within half a box on that axis).
    // In 3D a row near one face pays for one axis instead of three; 2D keeps the blend over both axes,
    // one compare and one blend whatever the mask (docs/performance-notes.md).
    Vec<D> apply(const Vec<D>& d, unsigned axes) const {
      if constexpr (D == 2) {
        return apply(d);
      } else {
        // The components as scalars, kept in registers, then one Vec3 built from them.
        double c[D];
        for (int k = 0; k < D; ++k) {
          c[k] = d[k];
          if (axes >> k & 1u)
            c[k] = c[k] - (L[k] * static_cast<double>(c[k] > half[k]) - L[k] * static_cast<double>(c[k] < -half[k]));
        }
        return Vec<D>(c[0], c[1], c[2]);
      }
    }
  };
  Image image() const {
    Image im;
    for (int k = 0; k < D; ++k)
      if (periodic[k]) {
        im.L[k] = hi[k] - lo[k];
        im.half[k] = 0.5 * im.L[k];
      }
    return im;
  }

  // Separation a - b, wrapped to the nearest periodic image. Positions on periodic axes are kept
  // inside [lo, hi), so a single conditional shift suffices.
  Vec<D> separation(const Vec<D>& a, const Vec<D>& b) const { return image().apply(a - b); }
  // One component of a separation wrapped on a periodic axis of length L (for loops that vectorise
  // over pairs one axis at a time).
  static double nearest_image(double d, double L) {
    if (d > 0.5 * L) return d - L;
    if (d < -0.5 * L) return d + L;
    return d;
  }

  void wrap(Vec<D>& x) const {
    for (int k = 0; k < D; ++k) {
      if (!periodic[k]) continue;
      const double L = hi[k] - lo[k];
      if (x[k] >= hi[k] || x[k] < lo[k]) {
        x[k] -= L * std::floor((x[k] - lo[k]) / L);
        if (x[k] >= hi[k]) x[k] = lo[k];  // guard against round-off landing exactly on hi
      }
    }
  }
  // wrap() for every position, in parallel.
  void wrap(Vec<D>* x, Index n) const {
    const Domain dom = *this;  // a local copy: the outlined loop would reload the members per particle
#pragma omp parallel for schedule(static)
    for (Index i = 0; i < n; ++i) dom.wrap(x[i]);
  }
};

}  // namespace meniscus
