// Cubic spline kernel (Monaghan 1994; paper section 2): support 2h.
#include <cmath>

#include "sphlab/radial_kernel.hpp"

namespace sphlab {
namespace {

struct CubicSplineShape {
  static constexpr double kSupport = 2.0;
  static double shape(double q) {
    if (q < 1.0) return 1.0 - 1.5 * q * q + 0.75 * q * q * q;
    if (q < 2.0) return 0.25 * (2.0 - q) * (2.0 - q) * (2.0 - q);
    return 0.0;
  }
  static double derivative(double q) {
    if (q < 1.0) return -3.0 * q + 2.25 * q * q;
    if (q < 2.0) return -0.75 * (2.0 - q) * (2.0 - q);
    return 0.0;
  }
  static double normalisation(int dimension) {
    return dimension == 2 ? 10.0 / (7.0 * M_PI) : 1.0 / M_PI;  // 2D, 3D
  }
};

const Registrar<RadialKernel<CubicSplineShape>> registrar{
    {"kernel",
     "cubic_spline",
     "cubic B-spline, support 2h (paper eq. 3)",
     "Monaghan, J. Comput. Phys. 110 (1994) 399; Monaghan & Lattanzio, A&A 149 (1985) 135",
     {kernel_h_factor_param()}}};

}  // namespace
}  // namespace sphlab
