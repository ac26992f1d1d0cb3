// Quintic spline kernel (Morris 1996; Morris, Fox & Zhu 1997): support 3h,
//   W = sigma_D / h^D [(3-q)_+^5 - 6 (2-q)_+^5 + 15 (1-q)_+^5],
//   sigma_2D = 7 / (478 pi), sigma_3D = 1 / (120 pi)   ((x)_+ = max(x, 0)).
#include <algorithm>
#include <cmath>

#include "sphlab/radial_kernel.hpp"

namespace sphlab {
namespace {

struct QuinticSplineShape {
  static constexpr double kSupport = 3.0;
  static double power5(double x) { return x * x * x * x * x; }
  static double power4(double x) { return x * x * x * x; }
  static double shape(double q) {
    const double a = std::max(3.0 - q, 0.0), b = std::max(2.0 - q, 0.0), c = std::max(1.0 - q, 0.0);
    return power5(a) - 6.0 * power5(b) + 15.0 * power5(c);
  }
  static double derivative(double q) {
    const double a = std::max(3.0 - q, 0.0), b = std::max(2.0 - q, 0.0), c = std::max(1.0 - q, 0.0);
    return -5.0 * (power4(a) - 6.0 * power4(b) + 15.0 * power4(c));
  }
  static double normalisation(int dimension) { return dimension == 2 ? 7.0 / (478.0 * M_PI) : 1.0 / (120.0 * M_PI); }
};

const Registrar<RadialKernel<QuinticSplineShape>> registrar{
    {"kernel",
     "quintic_spline",
     "quintic B-spline, support 3h",
     "Morris, PhD thesis, Monash (1996); Morris, Fox & Zhu, J. Comput. Phys. 136 (1997) 214",
     {kernel_h_factor_param()}}};

}  // namespace
}  // namespace sphlab
