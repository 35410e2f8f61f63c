// Linear normal modes of a viscous 2D drop (a liquid cylinder) in another viscous fluid: the complex
// growth rate s = -gamma + i omega of the shape mode n, with no-slip, continuous tangential stress and
// the Laplace jump on the perturbed interface. Lamb's inviscid frequency is its nu -> 0 limit; the
// interfacial boundary layer lowers omega by O(sqrt(nu/(omega R^2))), e.g. by 5.7% for the oscillating
// droplet benchmark at nu = 0.005 (period 0.344 instead of 0.3245).
#pragma once

#include <complex>

namespace meniscus {

struct DropModeFluid {
  double rho, nu;
};

// Returns s with Im s > 0 (NaN + NaN i when the secant search does not converge, e.g. an overdamped
// mode). inner, outer: the drop's and the surrounding fluid; sigma the surface tension.
std::complex<double> viscous_drop_mode_2d(int n, double R, DropModeFluid inner, DropModeFluid outer, double sigma);

// The determinant whose root viscous_drop_mode_2d finds (exposed for tests).
std::complex<double> viscous_drop_mode_2d_det(std::complex<double> s, int n, double R, DropModeFluid inner, DropModeFluid outer,
                                              double sigma);

// The same for a sphere (Prosperetti 1980, J. Mec. 19:149): the axisymmetric shape mode n of a viscous
// drop in another viscous fluid, whose nu -> 0 limit is Lamb's 3D frequency
// omega^2 = n(n-1)(n+1)(n+2) sigma/(R^3 ((n+1) rho_in + n rho_out)). Requires n >= 2.
std::complex<double> viscous_drop_mode_3d(int n, double R, DropModeFluid inner, DropModeFluid outer, double sigma);
std::complex<double> viscous_drop_mode_3d_det(std::complex<double> s, int n, double R, DropModeFluid inner, DropModeFluid outer,
                                              double sigma);

}  // namespace meniscus
