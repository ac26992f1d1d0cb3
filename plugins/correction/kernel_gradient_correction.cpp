// Kernel gradient correction (Bonet & Lok 1999, eq. 45-47): in a sweep before the rates,
//   M_i = sum_j V_j (x_j - x_i) (x) grad_i W_ij,   L_i = M_i^-1,
// so that sum_j V_j (f_j - f_i) L_i grad_i W_ij is exact for linear f. Terms with
// "corrected_gradient" use L_i grad_i W_ij. M_i = I for a full, uniform support; where its
// smallest eigenvalue falls below `min_eigenvalue` (the free surface, splashes) L_i = I: the
// uncorrected gradient, which is what an ill-conditioned inverse would otherwise spoil.
// The sweep sums M_i (each pair once where the scene allows: M is symmetric in the pair);
// finish_sweep inverts it.
// The smallest eigenvalue is kept in kgc_lambda (about 1 inside the fluid, below 0.5 at a
// free surface; Marrone et al. 2010 detect the surface with it).
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>

#include "sphlab/pair_pass.hpp"

namespace sphlab {
namespace {

class KernelGradientCorrection : public PairTerm {
 public:
  KernelGradientCorrection(const Params& params, const SceneContext&)
      : min_eigenvalue_(params.number("min_eigenvalue")) {}
  SweepStage stage() const override { return SweepStage::correction; }
  /// Every persistent kind a corrected term may act on (DBC walls' continuity).
  bool acts_on(Kind, const StateLayout&) const override { return true; }
  void add_fields(ParticleSet& particles) const override {
    particles.add_matrix_field("kgc_L");
    particles.add_field("kgc_lambda");
  }
  std::vector<std::string> provides() const override { return {"kgc_L", "kgc_lambda"}; }
  /// The sweep sums M_i into kgc_L's upper triangle; finish_sweep makes it L_i.
  std::vector<std::string> accumulated_fields(int dimension) const override { return upper_triangle(dimension); }
  std::vector<std::string> neighbour_fields() const override { return {"volume"}; }
  void prepare(const SweepView& view) override {
    volume_ = view.particles.field("volume");
    L_ = view.particles.matrix_field("kgc_L");
    lambda_ = view.particles.field("kgc_lambda");
  }
  void accumulate(const PairBlock& block) const override {
    const double *volume_j = block.at_neighbours(volume_), *F = block.F;
    for_each_particle(block, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      // (x_j - x_i) (x) F x_ij = -F x_ij (x) x_ij: symmetric.
      const Matrix<D> M =
          weighted_outer_sum<D>(block, block.dx, begin, end, [&](std::uint32_t k) { return -volume_j[k] * F[k]; });
      for (int a = 0; a < D; ++a)
        for (int b = a; b < D; ++b) L_[3 * a + b][i] += M(a, b);
    });
  }
  /// j's share by symmetry (x_ji (x) x_ji = x_ij (x) x_ij, F_ji = F_ij).
  bool accumulates_pairs_once() const override { return true; }
  std::vector<std::string> shared_fields(int dimension) const override { return upper_triangle(dimension); }
  void accumulate_once(const PairOnceBlock& block) const override {
    const double *volume_i = block.at_rows(volume_), *volume_j = block.at_neighbours(volume_), *F = block.F;
    const auto dx = block.dx;
    for (int a = 0; a < block.dimension; ++a)
      for (int b = a; b < block.dimension; ++b)
        add_symmetric(block, nullptr, L_[3 * a + b], block.shares_of(L_[3 * a + b]), [&](std::uint32_t k) {
          const double g = -F[k] * dx[a][k] * dx[b][k];
          return PairWeights{volume_j[k] * g, volume_i[k] * g};
        });
  }
  /// M_i (upper triangle) -> L_i = M_i^-1, or I where its smallest eigenvalue is below
  /// min_eigenvalue; the eigenvalue to kgc_lambda.
  void finish_sweep(const SweepView& view) const override {
    for_each_row(view.particles.dimension(), view.particles.persistent_count(), [&](auto dim, std::size_t i) {
      constexpr int D = decltype(dim)::value;
      Matrix<D> M;
      for (int a = 0; a < D; ++a)
        for (int b = a; b < D; ++b) M(a, b) = M(b, a) = L_[3 * a + b][i];
      const double lambda = smallest_eigenvalue(M);
      lambda_[i] = lambda;
      set_matrix_row<D>(L_, i, lambda >= min_eigenvalue_ ? Matrix<D>(M.inverse()) : Matrix<D>::Identity());
    });
  }

 private:
  /// kgc_L's components on and above the diagonal (xx, xy, yy in 2D).
  static std::vector<std::string> upper_triangle(int dimension) {
    const auto names = ParticleSet::matrix_component_names("kgc_L");
    std::vector<std::string> upper;
    for (int a = 0; a < dimension; ++a)
      for (int b = a; b < dimension; ++b) upper.push_back(names[3 * a + b]);
    return upper;
  }
  /// 2 x 2: (a + c) / 2 - sqrt(((a - c) / 2)^2 + b^2); 3 x 3: Eigen's closed form (eigenvalues
  /// in increasing order).
  template <int D>
  static double smallest_eigenvalue(const Matrix<D>& M) {
    if constexpr (D == 2) {
      const double half_difference = 0.5 * (M(0, 0) - M(1, 1));
      return 0.5 * (M(0, 0) + M(1, 1)) - std::sqrt(half_difference * half_difference + M(0, 1) * M(0, 1));
    } else {
      Eigen::SelfAdjointEigenSolver<Matrix<D>> eigen;
      return eigen.computeDirect(M, Eigen::EigenvaluesOnly).eigenvalues()[0];
    }
  }

  double min_eigenvalue_;
  const double* volume_ = nullptr;
  std::array<double*, 9> L_{};
  double* lambda_ = nullptr;
};

const Registrar<KernelGradientCorrection> registrar{
    {"correction",
     "kernel_gradient_correction",
     "L_i = (sum_j V_j x_ji (x) grad W_ij)^-1, applied to grad W by terms with corrected_gradient",
     "Bonet & Lok, Comput. Methods Appl. Mech. Eng. 180 (1999) 97, eq. 45-47",
     {ParamSpec::number("min_eigenvalue", 0.4, 0.0, 1.0, "-",
                        "L = I (uncorrected) where the smallest eigenvalue of M_i is below this (free surface)")}}};

}  // namespace
}  // namespace sphlab
