// Kernel gradient correction (Bonet & Lok 1999, eq. 45-47): in a sweep before the rates,
//   M_i = sum_j V_j (x_j - x_i) (x) grad_i W_ij,   L_i = M_i^-1,
// so that sum_j V_j (f_j - f_i) L_i grad_i W_ij is exact for linear f. Terms with
// "corrected_gradient" use L_i grad_i W_ij. M_i = I for a full, uniform support; where its
// smallest eigenvalue falls below `min_eigenvalue` (the free surface, splashes) L_i = I: the
// uncorrected gradient, which is what an ill-conditioned inverse would otherwise spoil.
// The smallest eigenvalue is kept in kgc_lambda (about 1 inside the fluid, below 0.5 at a
// free surface; Marrone et al. 2010 detect the surface with it).
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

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
  void prepare(const SweepView& view) override {
    volume_ = view.particles.field("volume");
    L_ = view.particles.matrix_field("kgc_L");
    lambda_ = view.particles.field("kgc_lambda");
  }
  void accumulate(const PairBlock& block) const override {
    const double *volume = volume_, *F = block.F;
    const std::uint32_t* jj = block.j;
    for_each_particle(block, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      // (x_j - x_i) (x) F x_ij = -F x_ij (x) x_ij: symmetric.
      Matrix<D> M = Matrix<D>::Zero();
      for (std::uint32_t k = begin; k < end; ++k) {
        const Vector<D> x_ij = row<D>(block.dx, k);
        M.noalias() -= (volume[jj[k]] * F[k]) * (x_ij * x_ij.transpose());
      }
      // Closed form for 2x2 and 3x3 (eigenvalues in increasing order).
      Eigen::SelfAdjointEigenSolver<Matrix<D>> eigen;
      const double lambda = eigen.computeDirect(M, Eigen::EigenvaluesOnly).eigenvalues()[0];
      lambda_[i] = lambda;
      set_matrix_row<D>(L_, i, lambda >= min_eigenvalue_ ? Matrix<D>(M.inverse()) : Matrix<D>::Identity());
    });
  }

 private:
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
