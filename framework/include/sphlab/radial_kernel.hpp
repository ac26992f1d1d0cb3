#pragma once
// Kernels W(r, h) = sigma_D / h^D * shape(r / h): a kernel file supplies only the shape, its
// derivative and the normalisation; this template supplies the pair pass.
#include <algorithm>
#include <cmath>

#include "sphlab/interfaces.hpp"

namespace sphlab {

/// Shape requirements: static constexpr double kSupport (kappa); static double shape(q),
/// static double derivative(q) (d shape / dq), static double normalisation(int dimension).
/// shape and derivative should be branch-free (min/max, not if) so that evaluate() vectorises.
template <class Shape>
class RadialKernel : public Kernel {
 public:
  RadialKernel(const Params& params, const SceneContext& context) : h_(context.h) {
    (void)params;
    sigma_ = Shape::normalisation(context.dimension) / std::pow(h_, context.dimension);
  }
  double support_factor() const override { return Shape::kSupport; }
  double value(double r) const override { return sigma_ * Shape::shape(r / h_); }
  double gradient_factor(double r) const override {
    return r > 0 ? sigma_ * Shape::derivative(r / h_) / (h_ * r) : 0.0;
  }

  void evaluate(const double* r2, double* W, double* F, std::size_t n) const override {
    const double inv_h = 1.0 / h_, sigma = sigma_;
#pragma omp simd
    for (std::size_t k = 0; k < n; ++k) {
      const double r = std::sqrt(r2[k]);
      const double q = r * inv_h;
      W[k] = sigma * Shape::shape(q);
      const double f = sigma * Shape::derivative(q) * inv_h / std::max(r, 1e-300);  // no branch: vectorises
      F[k] = r > 0 ? f : 0.0;
    }
  }

 private:
  double h_;
  double sigma_;
};

/// The smoothing-length parameter every kernel declares.
inline ParamSpec kernel_h_factor_param() {
  ParamSpec s =
      ParamSpec::number("h_factor", 1.3, 0.5, 4.0, "-", "smoothing length over particle spacing, h = h_factor dx");
  return s;
}

}  // namespace sphlab
