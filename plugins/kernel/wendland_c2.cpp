// Wendland C2 kernel (Wendland 1995; Dehnen & Aly 2012 for its use in SPH): support 2h,
//   W = sigma_D / h^D (1 - q/2)^4 (2q + 1),  sigma_2D = 7 / (4 pi), sigma_3D = 21 / (16 pi).
// Positive Fourier transform: no pairing instability at large neighbour numbers.
#include <algorithm>
#include <cmath>

#include "sphlab/radial_kernel.hpp"

namespace sphlab {
namespace {

struct WendlandC2Shape {
  static constexpr double kSupport = 2.0;
  static double shape(double q) {
    const double a = std::max(1.0 - 0.5 * q, 0.0);
    return a * a * a * a * (2.0 * q + 1.0);
  }
  static double derivative(double q) {  // d/dq: -5 q (1 - q/2)^3
    const double a = std::max(1.0 - 0.5 * q, 0.0);
    return -5.0 * q * a * a * a;
  }
  static double normalisation(int dimension) { return dimension == 2 ? 7.0 / (4.0 * M_PI) : 21.0 / (16.0 * M_PI); }
};

const Registrar<RadialKernel<WendlandC2Shape>> registrar{
    {"kernel",
     "wendland_c2",
     "Wendland C2, support 2h (no pairing instability)",
     "Wendland, Adv. Comput. Math. 4 (1995) 389; Dehnen & Aly, MNRAS 425 (2012) 1068, table 1",
     {kernel_h_factor_param()}}};

}  // namespace
}  // namespace sphlab
