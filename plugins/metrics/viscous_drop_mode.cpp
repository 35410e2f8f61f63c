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

// Modified spherical Bessel functions from their finite sums (DLMF 10.49.8, 10.49.12), with
// a_k = (n+k)!/(k! (n-k)! 2^k): k_n(z) = (pi/2) e^{-z}/z sum_k a_k z^{-k} and
// i_n(z) = (1/(2z)) (e^{z} sum_k (-1)^k a_k z^{-k} - (-1)^n e^{-z} sum_k a_k z^{-k}); returned scaled by
// e^{-z} (i_n) and e^{z} (k_n), which cancels in the log derivatives for Re z > 0.
cd sph_sum(int n, cd z, bool alternate) {
  cd sum = 0, zk = 1;
  double a = 1;  // a_0
  for (int k = 0; k <= n; ++k) {
    sum += ((alternate && (k % 2)) ? -a : a) * zk;
    a *= static_cast<double>((n + k + 1) * (n - k)) / (2.0 * (k + 1));
    zk /= z;
  }
  return sum;
}
cd scaled_i(int n, cd z) { return (sph_sum(n, z, true) - (n % 2 ? -1.0 : 1.0) * std::exp(-2.0 * z) * sph_sum(n, z, false)) / (2.0 * z); }
cd scaled_k(int n, cd z) { return 0.5 * kPi * sph_sum(n, z, false) / z; }
// i_n' = i_{n-1} - (n+1) i_n/z, k_n' = -k_{n-1} - (n+1) k_n/z (DLMF 10.51.5-6), n >= 1.
cd log_derivative_sph_i(int n, cd z) { return scaled_i(n - 1, z) / scaled_i(n, z) - (n + 1.0) / z; }
cd log_derivative_sph_k(int n, cd z) { return -scaled_k(n - 1, z) / scaled_k(n, z) - (n + 1.0) / z; }

// The root of det(s) near Lamb's frequency w0 by the secant method (the viscous root lies below it and to the left).
template <class F>
cd secant_root(F f, double w0) {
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
  return secant_root([&](cd s) { return viscous_drop_mode_2d_det(s, n, R, in, out, sigma); }, w0);
}

// Sphere: u = grad phi + curl curl(x psi) in each fluid, phi = A f(r) P_n(cos theta) with f = (r/R)^n inside
// and (R/r)^(n+1) outside, psi = B g(r) P_n with g = i_n(q r)/i_n(q R) inside and k_n(q r)/k_n(q R) outside
// ((lap - s/nu) psi = 0), p = -rho s phi. Per unit P_n (u_r, normal stress) or dP_n/dtheta (u_theta,
// shear stress) at r = R: potential u_r = f', u_theta = f/R, tau/mu = 2 f'/R - 2/R^2, normal rho s + 2 mu f'';
// rotational u_r = n(n+1)/R, u_theta = 1/R + g', tau/mu = q^2 + 2(n(n+1) - 1)/R^2 - 2 g'/R (with the Bessel
// equation for g''), normal 2 mu n(n+1)(g' - 1/R)/R. The normal stress jumps by sigma (n-1)(n+2) a/R^2.
cd viscous_drop_mode_3d_det(cd s, int n, double R, DropModeFluid in, DropModeFluid out, double sigma) {
  const double mu1 = in.rho * in.nu, mu2 = out.rho * out.nu, L = n * (n + 1.0);
  const cd q1 = std::sqrt(s / in.nu), q2 = std::sqrt(s / out.nu);
  const cd g1p = q1 * log_derivative_sph_i(n, q1 * R), g2p = q2 * log_derivative_sph_k(n, q2 * R);
  const double f1p = n / R, f2p = -(n + 1.0) / R;
  const double f1pp = n * (n - 1.0) / (R * R), f2pp = (n + 1.0) * (n + 2.0) / (R * R);
  auto tau_a = [&](double fp) { return 2.0 * fp / R - 2.0 / (R * R); };
  auto tau_b = [&](cd q, cd gp) { return q * q + 2.0 * (L - 1.0) / (R * R) - 2.0 * gp / R; };
  auto nrm_a = [&](double rho, double mu, double fpp) { return rho * s + 2 * mu * fpp; };
  auto nrm_b = [&](double mu, cd gp) { return 2 * mu * L * (gp - 1 / R) / R; };
  const cd c = sigma * (n - 1.0) * (n + 2.0) / (R * R) / s;  // Laplace jump per unit u_r
  Eigen::Matrix4cd M;
  M << f1p, L / R, -f2p, -L / R,                                                              // u_r
      1 / R, 1 / R + g1p, -1 / R, -(1 / R + g2p),                                             // u_theta
      mu1 * tau_a(f1p), mu1 * tau_b(q1, g1p), -mu2 * tau_a(f2p), -mu2 * tau_b(q2, g2p),       // shear stress
      -nrm_a(in.rho, mu1, f1pp) - c * f1p, -nrm_b(mu1, g1p) - c * (L / R), nrm_a(out.rho, mu2, f2pp), nrm_b(mu2, g2p);
  return M.determinant();
}

cd viscous_drop_mode_3d(int n, double R, DropModeFluid in, DropModeFluid out, double sigma) {
  const double w0 = std::sqrt(n * (n - 1.0) * (n + 1.0) * (n + 2.0) * sigma / (R * R * R * ((n + 1) * in.rho + n * out.rho)));  // Lamb
  return secant_root([&](cd s) { return viscous_drop_mode_3d_det(s, n, R, in, out, sigma); }, w0);
}

}  // namespace meniscus
