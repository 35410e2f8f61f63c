#pragma once
// Basic types shared by the core and every plugin.
#include <Eigen/Core>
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

  // Separation a - b, wrapped to the nearest periodic image. Positions on periodic axes are kept
  // inside [lo, hi), so a single conditional shift suffices.
  Vec<D> separation(const Vec<D>& a, const Vec<D>& b) const {
    Vec<D> d = a - b;
    for (int k = 0; k < D; ++k)
      if (periodic[k]) d[k] = nearest_image(d[k], hi[k] - lo[k]);
    return d;
  }
  // One component of a separation wrapped on a periodic axis of length L.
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
};

}  // namespace meniscus
