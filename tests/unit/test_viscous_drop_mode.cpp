// The viscous normal mode of a 2D drop that the oscillation_period metric compares a run against
// (period_viscous): checked against its two independent limits.
#include "../../plugins/metrics/viscous_drop_mode.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

using meniscus::viscous_drop_mode_2d;

namespace {
constexpr double kPi = 3.14159265358979323846;
double lamb_omega(int n, double R, double rho1, double rho2, double sigma) {
  return std::sqrt(n * (n * n - 1.0) * sigma / ((rho1 + rho2) * R * R * R));  // Lamb 1932 sec. 275
}
}  // namespace

// nu -> 0: Lamb's inviscid frequency, approached as sqrt(nu) (the interfacial boundary layer has
// thickness sqrt(nu/omega)): the shift at nu = 1e-3 is sqrt(100) = 10 times that at nu = 1e-5, to 10%.
TEST(ViscousDropMode, InviscidLimitIsLambWithABoundaryLayerShift) {
  const double w0 = lamb_omega(2, 0.2, 1, 1, 1);
  const auto s6 = viscous_drop_mode_2d(2, 0.2, {1, 1e-6}, {1, 1e-6}, 1);
  EXPECT_NEAR(s6.imag() / w0, 1.0, 2e-3);
  EXPECT_LT(s6.real(), 0);
  const double d5 = 1 - viscous_drop_mode_2d(2, 0.2, {1, 1e-5}, {1, 1e-5}, 1).imag() / w0;
  const double d3 = 1 - viscous_drop_mode_2d(2, 0.2, {1, 1e-3}, {1, 1e-3}, 1).imag() / w0;
  EXPECT_GT(d5, 0);
  EXPECT_NEAR(d3 / d5, 10.0, 1.0);
}

// Large n at fixed k = n/R: the planar interface between two equal fluids, whose normal modes are the
// roots of Prosperetti's (Phys. Fluids 24 (1981) 1217) quartic for beta = rho1 rho2/(rho1 + rho2)^2 = 1/4,
// z^4 - q z^3 - q^2 z^2 + q^3 z + omega0^2 = 0 with q = sqrt(nu) k, growth rate z^2 - nu k^2. The
// curvature correction falls as 1/n^2: within 0.2% at n = 40 (measured 0.03%).
TEST(ViscousDropMode, LargeModeNumberIsProsperettisPlanarWave) {
  const double k = 10, nu = 0.005, sigma = 1;
  const double w0 = std::sqrt(sigma * k * k * k / 2), q = std::sqrt(nu) * k;
  // Newton on the quartic from the inviscid root z = sqrt(i w0 + nu k^2), the decaying branch.
  std::complex<double> z = std::sqrt(std::complex<double>(nu * k * k, w0)) * std::complex<double>(-1, 0);
  for (int it = 0; it < 100; ++it) {
    const auto p = z * z * z * z - q * z * z * z - q * q * z * z + q * q * q * z + w0 * w0;
    const auto dp = 4.0 * z * z * z - 3.0 * q * z * z - 2.0 * q * q * z + q * q * q;
    z -= p / dp;
  }
  std::complex<double> planar = z * z - nu * k * k;
  if (planar.imag() < 0) planar = std::conj(planar);
  ASSERT_LT(planar.real(), 0) << planar;
  const int n = 40;
  const auto s = viscous_drop_mode_2d(n, n / k, {1, nu}, {1, nu}, sigma);
  EXPECT_LT(std::abs(s - planar) / std::abs(planar), 2e-3) << s << " vs " << planar;
}

// The oscillating-droplet benchmark (R = 0.2, rho = 1 both, sigma = 1, nu = 0.005): the damping lies
// between the potential-flow value 2 n^2 nu/R^2 = 1 1/s and twice it (the boundary layer adds to it), and
// the period 3-9% above Lamb's (the planar estimate of Prosperetti's quartic at k = n/R gives 6%).
TEST(ViscousDropMode, OscillatingDropletBenchmarkPeriodIsAboveLamb) {
  const auto s = viscous_drop_mode_2d(2, 0.2, {1, 0.005}, {1, 0.005}, 1);
  const double T = 2 * kPi / s.imag(), T0 = 2 * kPi / lamb_omega(2, 0.2, 1, 1, 1);
  EXPECT_GT(T / T0, 1.03);
  EXPECT_LT(T / T0, 1.09);
  EXPECT_GT(-s.real(), 1.0);  // at least the potential-flow damping
  EXPECT_LT(-s.real(), 2.0);
}

namespace {
double lamb_omega_3d(int n, double R, double rho_in, double rho_out, double sigma) {
  return std::sqrt(n * (n - 1.0) * (n + 1.0) * (n + 2.0) * sigma / (R * R * R * ((n + 1) * rho_in + n * rho_out)));  // Lamb sec. 275
}
}  // namespace

// Sphere, nu -> 0: Lamb's 3D frequency, approached as sqrt(nu) as in 2D (shift ratio 10 between nu = 1e-3
// and 1e-5, to 10%), for mode 2 and 3 and unequal densities.
TEST(ViscousDropMode, SphereInviscidLimitIsLamb3D) {
  for (int n : {2, 3}) {
    const double w0 = lamb_omega_3d(n, 0.2, 1, 0.5, 1);
    const auto s6 = meniscus::viscous_drop_mode_3d(n, 0.2, {1, 1e-6}, {0.5, 1e-6}, 1);
    EXPECT_NEAR(s6.imag() / w0, 1.0, 2e-3) << n;
    EXPECT_LT(s6.real(), 0);
    const double d5 = 1 - meniscus::viscous_drop_mode_3d(n, 0.2, {1, 1e-5}, {0.5, 1e-5}, 1).imag() / w0;
    const double d3 = 1 - meniscus::viscous_drop_mode_3d(n, 0.2, {1, 1e-3}, {0.5, 1e-3}, 1).imag() / w0;
    EXPECT_GT(d5, 0) << n;
    EXPECT_NEAR(d3 / d5, 10.0, 1.0) << n;
  }
}

// A free drop (the outer fluid 1e-8 as dense): Lamb's (1932 sec. 355) low-viscosity damping of a drop
// with a free surface, gamma = (n-1)(2n+1) nu/R^2, with no boundary-layer term (no no-slip partner):
// within 3% at nu = 1e-4 (the next term is O(nu^1.5)).
TEST(ViscousDropMode, FreeSphereDampsAtLambsRate) {
  const double nu = 1e-4, R = 0.2;
  for (int n : {2, 3}) {
    const auto s = meniscus::viscous_drop_mode_3d(n, R, {1, nu}, {1e-8, nu}, 1);
    const double gamma = (n - 1.0) * (2 * n + 1.0) * nu / (R * R);
    EXPECT_NEAR(-s.real() / gamma, 1.0, 0.03) << n << ": " << s;
    EXPECT_NEAR(s.imag() / lamb_omega_3d(n, R, 1, 0, 1), 1.0, 1e-3) << n;
  }
}

// Large n at fixed k = n/R: the sphere's mode tends to the planar interface wave of Prosperetti's quartic
// like the cylinder's (second test above, there within 0.2%); the 3D curvature terms fall as 1/n.
TEST(ViscousDropMode, SphereLargeModeNumberTendsToTheCylinders) {
  const double k = 10, nu = 0.005;
  const int n = 80;
  const auto s3 = meniscus::viscous_drop_mode_3d(n, n / k, {1, nu}, {1, nu}, 1);
  const auto s2 = viscous_drop_mode_2d(n, n / k, {1, nu}, {1, nu}, 1);
  EXPECT_LT(std::abs(s3 - s2) / std::abs(s2), 2e-2) << s3 << " vs " << s2;
}

// The 3D benchmark (oscillating_droplet_3d.json: R = 0.2, rho = 1 both, sigma = 1, nu = 0.002): the
// period a few per cent above Lamb's 0.2565 (the sqrt(nu) boundary-layer shift, smaller than 2D's 6% at
// nu = 0.005 by about sqrt(2.5) and the larger omega).
TEST(ViscousDropMode, Sphere3DBenchmarkPeriodIsAboveLamb) {
  const auto s = meniscus::viscous_drop_mode_3d(2, 0.2, {1, 0.002}, {1, 0.002}, 1);
  const double T = 2 * kPi / s.imag(), T0 = 2 * kPi / lamb_omega_3d(2, 0.2, 1, 1, 1);
  EXPECT_GT(T / T0, 1.01);
  EXPECT_LT(T / T0, 1.06);
}
