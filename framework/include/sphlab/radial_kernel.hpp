#pragma once
// Kernels W(r, h) = sigma_D / h^D * shape(r / h): a kernel file supplies only the shape, its
// derivative and the normalisation; this template supplies the pair pass.
#include <cmath>

#include "sphlab/dimension.hpp"
#include "sphlab/interfaces.hpp"

namespace sphlab {

/// Shape requirements: static constexpr double kSupport (kappa); static double shape(q),
/// static double derivative(q) (d shape / dq), static double normalisation(int dimension).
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

  void evaluate(const ParticleSet& particles, NeighbourList& list) const override {
    const auto x = particles.vector_field(ParticleSet::position_names());
    const double inv_h = 1.0 / h_;
    with_dimension(particles.dimension(), [&](auto dim) {
      constexpr int D = decltype(dim)::value;
      const auto n = static_cast<std::ptrdiff_t>(list.owner_count());
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t i = 0; i < n; ++i) {
        for (std::uint32_t k = list.offsets[i]; k < list.offsets[i + 1]; ++k) {
          const std::uint32_t j = list.index[k];
          double r2 = 0;
          for (int d = 0; d < D; ++d) {
            const double dx = x[d][i] - x[d][j];
            r2 += dx * dx;
          }
          const double r = std::sqrt(r2);
          const double q = r * inv_h;
          list.W[k] = sigma_ * Shape::shape(q);
          list.F[k] = r > 0 ? sigma_ * Shape::derivative(q) * inv_h / r : 0.0;
        }
      }
    });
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
