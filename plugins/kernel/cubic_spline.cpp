// Cubic spline kernel (Monaghan 1994; paper section 2): support 2h.
#include <algorithm>
#include <cmath>

#include "sphlab/radial_kernel.hpp"

namespace sphlab {
namespace {

struct CubicSplineShape {
  static constexpr double kSupport = 2.0;
  // Branch-free forms (they vectorise): with a = max(2 - q, 0), b = max(1 - q, 0),
  // 0.25 a^3 - b^3 is 1 - 1.5 q^2 + 0.75 q^3 on [0, 1) and 0.25 (2 - q)^3 on [1, 2).
  static double shape(double q) {
    const double a = std::max(2.0 - q, 0.0), b = std::max(1.0 - q, 0.0);
    return 0.25 * a * a * a - b * b * b;
  }
  static double derivative(double q) {
    const double a = std::max(2.0 - q, 0.0), b = std::max(1.0 - q, 0.0);
    return -0.75 * a * a + 3.0 * b * b;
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
