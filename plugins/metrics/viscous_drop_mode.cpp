// Normal mode of a viscous 2D drop: velocity u = grad phi + curl(psi z) in each fluid, e^{st} in time,
// with phi = A f(r) cos(n theta) harmonic and psi = B g(r) sin(n theta), (lap - s/nu) psi = 0, so
// g = I_n(q r) inside and K_n(q r) outside, q = sqrt(s/nu), and p = -rho s phi. Four interface
// conditions at r = R: u_r, u_theta and the shear stress continuous, and the normal stress jump equal
// to sigma (n^2 - 1) a/R^2 with s a = u_r (Lamb 1932 sec. 355 for the method; Prosperetti 1980,
// J. Mec. 19:149, for the sphere).
#include "viscous_drop_mode.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <limits>

namespace meniscus {
namespace {

using cd = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;

// I_n'(z)/I_n(z) for integer n and Re z > 0, from I_n(z) = (1/pi) int_0^pi e^{z cos t} cos(n t) dt
// (a periodic integrand: the trapezoidal rule converges exponentially); e^{-z} scaling keeps it finite.
cd log_derivative_i(int n, cd z) {
  const int N = 64 + 8 * static_cast<int>(std::abs(z));
  cd i0 = 0, i1 = 0;
  for (int k = 0; k <= N; ++k) {
    const double t = kPi * k / N, w = (k == 0 || k == N) ? 0.5 : 1.0;
    const cd e = w * std::exp(z * (std::cos(t) - 1.0)) * std::cos(n * t);
    i0 += e;
    i1 += e * std::cos(t);
  }
  return i1 / i0;  // I_n' = (1/pi) int e^{z cos t} cos t cos(n t) dt
}

// K_n'(z)/K_n(z) for Re z > 0, from K_n(z) = int_0^inf e^{-z cosh t} cosh(n t) dt, scaled by e^{z}.
cd log_derivative_k(int n, cd z) {
  const double a = z.real();
  const double T = std::acosh(1.0 + 60.0 / a) + 1.0;
  const double h = std::min(0.02, 0.1 / std::sqrt(std::abs(z)));
  const int N = static_cast<int>(std::ceil(T / h));
  cd k0 = 0, k1 = 0;
  for (int k = 0; k <= N; ++k) {
    const double t = k * h, w = (k == 0) ? 0.5 : 1.0;
    const cd e = w * std::exp(-z * (std::cosh(t) - 1.0)) * std::cosh(n * t);
    k0 += e;
    k1 += e * std::cosh(t);
  }
  return -k1 / k0;  // K_n' = -int e^{-z cosh t} cosh t cosh(n t) dt
}

}  // namespace

cd viscous_drop_mode_2d_det(cd s, int n, double R, DropModeFluid in, DropModeFluid out, double sigma) {
  const double mu1 = in.rho * in.nu, mu2 = out.rho * out.nu;
  const cd q1 = std::sqrt(s / in.nu), q2 = std::sqrt(s / out.nu);
  const cd g1p = q1 * log_derivative_i(n, q1 * R), g2p = q2 * log_derivative_k(n, q2 * R);  // g'(R), g(R) = 1
  const double f1p = n / R, f2p = -n / R;                                                     // f = (r/R)^n, (R/r)^n
  const double f1pp = n * (n - 1) / (R * R), f2pp = n * (n + 1.0) / (R * R);
  // Coefficients of (A, B) in u_r, u_theta, tau_r_theta/mu and the normal stress at r = R.
  auto tau_a = [&](double fp) { return -2.0 * n * (fp - 1 / R) / R; };
  auto tau_b = [&](cd q, cd gp) { return -(q * q + 2.0 * n * n / (R * R) - 2.0 * gp / R); };
  auto nrm_a = [&](double rho, double mu, double fpp) { return rho * s + 2 * mu * fpp; };
  auto nrm_b = [&](double mu, cd gp) { return 2 * mu * n * (gp - 1 / R) / R; };
  const cd c = sigma * (n * n - 1.0) / (R * R) / s;  // Laplace jump per unit u_r
  Eigen::Matrix4cd M;
  M << f1p, n / R, -f2p, -n / R,                                                              // u_r
      -n / R, -g1p, n / R, g2p,                                                               // u_theta
      mu1 * tau_a(f1p), mu1 * tau_b(q1, g1p), -mu2 * tau_a(f2p), -mu2 * tau_b(q2, g2p),       // shear stress
      -nrm_a(in.rho, mu1, f1pp) - c * f1p, -nrm_b(mu1, g1p) - c * (n / R), nrm_a(out.rho, mu2, f2pp), nrm_b(mu2, g2p);
  return M.determinant();
}

cd viscous_drop_mode_2d(int n, double R, DropModeFluid in, DropModeFluid out, double sigma) {
  const double w0 = std::sqrt(n * (n * n - 1.0) * sigma / ((in.rho + out.rho) * R * R * R));  // Lamb
  auto f = [&](cd s) { return viscous_drop_mode_2d_det(s, n, R, in, out, sigma); };
  // Secant from just below Lamb's frequency; the viscous root lies below it and to the left.
  cd s0(-0.01 * w0, w0), s1(-0.05 * w0, 0.98 * w0);
  cd f0 = f(s0), f1 = f(s1);
  for (int it = 0; it < 200; ++it) {
    if (f1 == f0) break;
    cd s2 = s1 - f1 * (s1 - s0) / (f1 - f0);
    s0 = s1;
    f0 = f1;
    s1 = s2;
    f1 = f(s1);
    if (std::abs(s1 - s0) < 1e-13 * std::abs(s1)) return s1;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return {nan, nan};
}

}  // namespace meniscus
