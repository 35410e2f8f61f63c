#include "prosperetti.hpp"

#include <meniscus/types.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <vector>

namespace meniscus {
namespace {

using C = std::complex<double>;

constexpr int kN = 40;  // terms of Weideman's expansion

struct Weideman {
  double L;
  std::vector<double> a;  // a[n-1] multiplies Z^(n-1), n = 1 .. N
  Weideman() : L(std::sqrt(kN / std::sqrt(2.0))), a(kN) {
    // a_n = (1/2M) sum_{k=-M+1}^{M-1} f(t_k) cos(pi k n / M), t_k = L tan(k pi/(2M)),
    // f(t) = exp(-t^2) (L^2 + t^2), M = 2N: Weideman 1994, eq. (3.10) and his program cef.
    const int M = 2 * kN;
    for (int n = 1; n <= kN; ++n) {
      double s = 0;
      for (int k = -M + 1; k <= M - 1; ++k) {
        const double t = L * std::tan(k * kPi / (2.0 * M));
        s += std::exp(-t * t) * (L * L + t * t) * std::cos(kPi * k * n / M);
      }
      a[n - 1] = s / (2.0 * M);
    }
  }
};

}  // namespace

C faddeeva_w(C z) {
  static const Weideman wd;
  if (z.imag() < 0) return 2.0 * std::exp(-z * z) - faddeeva_w(-z);  // w(z) = 2 exp(-z^2) - w(-z)
  const C iz(-z.imag(), z.real());                                     // i z
  const C den = wd.L - iz;
  const C Z = (wd.L + iz) / den;
  C p = 0;
  for (int n = kN - 1; n >= 0; --n) p = p * Z + wd.a[n];  // Horner: sum_n a_n Z^(n-1)
  // w(z) = 2 p(Z)/(L - i z)^2 + 1/(sqrt(pi) (L - i z))   (Weideman 1994, eq. 3.11)
  return 2.0 * p / (den * den) + 1.0 / (std::sqrt(kPi) * den);
}

C erfc_complex(C z) { return std::exp(-z * z) * faddeeva_w(C(-z.imag(), z.real())); }

ProsperettiWave::ProsperettiWave(double k, double nu, double rho1, double rho2, double sigma) {
  const double beta = rho1 * rho2 / ((rho1 + rho2) * (rho1 + rho2));
  nuk2_ = nu * k * k;
  const double w02 = sigma * k * k * k / (rho1 + rho2);
  omega0_ = std::sqrt(w02);
  const double s = std::sqrt(nuk2_);
  // Monic quartic z^4 + c3 z^3 + c2 z^2 + c1 z + c0 (coefficients in the header comment).
  const double c3 = -4 * beta * s, c2 = 2 * (1 - 6 * beta) * nuk2_, c1 = 4 * (1 - 3 * beta) * nuk2_ * s,
               c0 = (1 - 4 * beta) * nuk2_ * nuk2_ + w02;
  Eigen::Matrix4d comp = Eigen::Matrix4d::Zero();  // companion matrix: eigenvalues are the roots
  comp(0, 0) = -c3;
  comp(0, 1) = -c2;
  comp(0, 2) = -c1;
  comp(0, 3) = -c0;
  comp(1, 0) = comp(2, 1) = comp(3, 2) = 1;
  Eigen::EigenSolver<Eigen::Matrix4d> es(comp, false);
  for (int i = 0; i < 4; ++i) {
    C z = es.eigenvalues()[i];
    for (int it = 0; it < 3; ++it) {  // Newton polish
      const C f = (((z + c3) * z + c2) * z + c1) * z + c0;
      const C df = ((4.0 * z + 3 * c3) * z + 2 * c2) * z + c1;
      if (std::abs(df) > 0) z -= f / df;
    }
    z_[i] = z;
  }
  for (int i = 0; i < 4; ++i) {
    C Zi = 1;
    for (int j = 0; j < 4; ++j)
      if (j != i) Zi *= z_[j] - z_[i];                           // Z_i = prod_{j != i} (z_j - z_i)
    coef_[i] = z_[i] * w02 / (Zi * (z_[i] * z_[i] - nuk2_));  // z_i omega0^2/(Z_i (z_i^2 - nu k^2))
  }
  const double q = (1 - 4 * beta) * nuk2_ * nuk2_;
  c0_ = 4 * q / (8 * q + w02);
}

double ProsperettiWave::operator()(double t) const {
  double a = c0_ != 0 ? c0_ * std::erfc(std::sqrt(nuk2_ * t)) : 0.0;
  const double st = std::sqrt(t);
  for (int i = 0; i < 4; ++i) {
    // exp((z^2 - nu k^2) t) erfc(z sqrt t) = exp(-nu k^2 t) w(i z sqrt t): no overflow of exp(z^2 t)
    const C u = C(0, 1) * z_[i] * st;
    a += (coef_[i] * std::exp(-nuk2_ * t) * faddeeva_w(u)).real();
  }
  return a;
}

}  // namespace meniscus
