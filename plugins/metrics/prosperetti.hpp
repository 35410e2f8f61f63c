// Prosperetti's (1981) exact linear solution for a small-amplitude capillary wave between two fluids
// of equal kinematic viscosity started from rest, and the complex error function it needs.
#pragma once

#include <array>
#include <complex>

namespace meniscus {

// Faddeeva function w(z) = exp(-z^2) erfc(-i z), by Weideman's rational expansion (SIAM J. Numer.
// Anal. 31 (1994) 1497, eq. (3.10) with N = 40 terms; ~1e-14 relative in the upper half plane) and
// the reflection w(z) = 2 exp(-z^2) - w(-z) below it.
std::complex<double> faddeeva_w(std::complex<double> z);

// erfc(z) = exp(-z^2) w(i z) for complex z.
std::complex<double> erfc_complex(std::complex<double> z);

// a(t)/a0 of the interface y = a(t) cos(k x) between two fluids of densities rho1, rho2 and the same
// kinematic viscosity nu, at rest at t = 0, surface tension sigma (Prosperetti 1981, Phys. Fluids
// 24:1217, eq. 20/21; the form of the benchmark reference):
//   beta = rho1 rho2/(rho1 + rho2)^2, omega0^2 = sigma k^3/(rho1 + rho2), z_i the 4 roots of
//   z^4 - 4 beta sqrt(nu k^2) z^3 + 2 (1 - 6 beta) nu k^2 z^2 + 4 (1 - 3 beta) (nu k^2)^(3/2) z
//     + (1 - 4 beta) nu^2 k^4 + omega0^2 = 0,
//   a/a0 = 4 (1 - 4 beta) nu^2 k^4/(8 (1 - 4 beta) nu^2 k^4 + omega0^2) erfc(sqrt(nu k^2 t))
//        + sum_i z_i omega0^2/(Z_i (z_i^2 - nu k^2)) exp((z_i^2 - nu k^2) t) erfc(z_i sqrt(t)),
//   Z_i = prod_{j != i} (z_j - z_i).
class ProsperettiWave {
 public:
  ProsperettiWave(double k, double nu, double rho1, double rho2, double sigma);
  double operator()(double t) const;  // a(t)/a0
  double omega0() const { return omega0_; }
  const std::array<std::complex<double>, 4>& roots() const { return z_; }

 private:
  double nuk2_, omega0_, c0_ = 0;
  std::array<std::complex<double>, 4> z_, coef_;
};

}  // namespace meniscus
