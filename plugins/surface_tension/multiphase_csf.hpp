#pragma once
// The phase-wise decomposition of pairwise surface tensions used by multiphase_csf_force: find one
// coefficient sigma_i per phase with sigma_ij = sigma_i + sigma_j for every pair i != j.
//   N = 1: sigma_0 = 0 (no interface).
//   N = 2: one equation for two unknowns; the tension is split equally, sigma_0 = sigma_1 = sigma_01/2.
//   N = 3: the unique solution sigma_i = (sigma_ij + sigma_ik - sigma_jk)/2.
//   N >= 4: N(N-1)/2 equations for N unknowns: the least-squares solution, accepted only when it
//          reproduces every pair to 1e-9 of the largest sigma (otherwise no decomposition exists).
// A negative sigma_k (for three phases: sigma_ij > sigma_ik + sigma_jk, Neumann's triangle does not
// close and phase k spreads as a film between i and j) is refused: the phase-wise force of phase k
// would then be anti-diffusive (it rewards growing k's boundary), an ill-posed model (Boyer &
// Lapuerta 2006, M2AN 40:653, "total spreading"). Pairs absent from the scene have sigma = 0 and
// take part like any other (an unlisted pair of a three-phase scene usually makes some sigma_k < 0).
//   [K05] J. Kim, A continuous surface tension force formulation for diffuse-interface models,
//         J. Comput. Phys. 204 (2005) 784-804 (phase-wise decomposition of pairwise tensions);
//   [BL06] F. Boyer, C. Lapuerta, Study of a three component Cahn-Hilliard flow model,
//          ESAIM: M2AN 40 (2006) 653-687 (sigma_i = (sigma_ij + sigma_ik - sigma_jk)/2, spreading).
#include <meniscus/error.hpp>
#include <meniscus/phases.hpp>
#include <meniscus/types.hpp>  // before Eigen: see there

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace meniscus::st {

// sigma_i with sigma_ij = sigma_i + sigma_j (see above). Throws InputError (pointer /surface_tension)
// when no such decomposition exists or one sigma_i is negative.
inline std::vector<double> phase_sigmas(const PhaseTable& ph) {
  const int n = ph.size();
  std::vector<double> s(static_cast<std::size_t>(std::max(n, 0)), 0.0);
  if (n <= 1) return s;
  auto name = [&](int i) { return "'" + ph.names[static_cast<std::size_t>(i)] + "'"; };
  if (n == 2) {
    s[0] = s[1] = 0.5 * ph.sigma_of(0, 1);
  } else if (n == 3) {
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3, k = (i + 2) % 3;
      s[static_cast<std::size_t>(i)] = 0.5 * (ph.sigma_of(i, j) + ph.sigma_of(i, k) - ph.sigma_of(j, k));
    }
  } else {
    // Rows: one per pair (i < j), x_i + x_j = sigma_ij (full column rank for n >= 3).
    const int pairs = n * (n - 1) / 2;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(pairs, n);
    Eigen::VectorXd b(pairs);
    int r = 0;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j, ++r) {
        A(r, i) = A(r, j) = 1.0;
        b[r] = ph.sigma_of(i, j);
      }
    const Eigen::VectorXd x = A.colPivHouseholderQr().solve(b);
    const double scale = std::max(ph.max_sigma(), 1e-300);
    r = 0;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j, ++r)
        if (std::abs(x[i] + x[j] - b[r]) > 1e-9 * scale)
          throw InputError("", "/surface_tension",
                           "pairwise surface tensions that split into phase tensions, sigma_ij = sigma_i + sigma_j for every "
                           "pair (always possible for 2 or 3 fluids; for " + std::to_string(n) +
                               " fluids the pairs must be consistent) for multiphase_csf_force",
                           "sigma(" + name(i) + ", " + name(j) + ") = " + std::to_string(b[r]) +
                               " but the best split gives " + std::to_string(x[i] + x[j]));
    for (int i = 0; i < n; ++i) s[static_cast<std::size_t>(i)] = x[i];
  }
  for (int k = 0; k < n; ++k) {
    if (s[static_cast<std::size_t>(k)] < -1e-12 * std::max(ph.max_sigma(), 1e-300))
      throw InputError("", "/surface_tension",
                       "phase tensions sigma_i >= 0 for multiphase_csf_force (for three fluids: sigma_ij <= sigma_ik + "
                       "sigma_jk for every k, Neumann's triangle closes)",
                       "sigma_" + name(k) + " = " + std::to_string(s[static_cast<std::size_t>(k)]) + " < 0: fluid " +
                           name(k) + " would spread between the others (total spreading); an unlisted pair has sigma 0");
    s[static_cast<std::size_t>(k)] = std::max(0.0, s[static_cast<std::size_t>(k)]);
  }
  return s;
}

}  // namespace meniscus::st
