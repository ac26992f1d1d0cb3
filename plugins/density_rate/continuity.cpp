// Continuity equation in the paper's form (eq. 18):
//   d rho_i / dt = rho_i * sum_j (m_j / rho_j) v_ij . grad_i W_ij
// for every particle whose kind integrates the density (fluid; wall particles under DBC).
#include "sphlab/pair_pass.hpp"

namespace sphlab {
namespace {

class Continuity : public PairTerm {
 public:
  explicit Continuity(const Params& params, const SceneContext&) : correction_(params) {}
  std::vector<std::string> reads() const override { return correction_.reads(); }
  bool needs_relative_velocity() const override { return true; }
  std::vector<std::string> neighbour_fields() const override { return {"volume"}; }
  /// Every kind that integrates its density: the fluid, and dynamic wall particles (DBC).
  bool acts_on(Kind kind, const StateLayout& layout) const override { return layout.integrates(kind, "rho"); }
  /// v_ij . grad W_ij = F v_ij . x_ij is zero for a rigid pair (not so L_i grad W_ij).
  bool vanishes_within_rigid_bodies() const override { return !correction_.enabled; }
  void prepare(const SweepView& view) override {
    fields_ = PairFields(view.particles);
    drho_ = view.particles.field("drho");
    correction_.prepare(view.particles);
  }
  bool accumulates_pairs_once() const override { return !correction_.enabled; }
  std::vector<std::string> pairs_once_neighbour_fields() const override { return {"volume", "rho"}; }
  std::vector<std::string> shared_fields(int) const override { return {"drho"}; }
  /// j's share by symmetry (v_ji . grad_j W_ji = v_ij . grad_i W_ij).
  void accumulate_once(const PairOnceBlock& block) const override {
    const PairFields& f = fields_;
    const double *volume_i = block.at_rows(f.volume), *volume_j = block.at_neighbours(f.volume),
                 *rho_j = block.at_neighbours(f.rho), *F = block.F;
    with_dimension(block.dimension, [&](auto dim) {
      constexpr int D = decltype(dim)::value;
      add_symmetric(block, f.rho, drho_, block.shares_of(drho_), [&](std::uint32_t k) {
        const double g = pair_dot<D>(block.dv, block.dx, k) * F[k];
        return PairWeights{volume_j[k] * g, rho_j[k] * volume_i[k] * g};
      });
    });
  }
  void accumulate(const PairBlock& block) const override {
    const PairFields& f = fields_;
    const double *volume_j = block.at_neighbours(f.volume), *F = block.F;
    const auto dx = block.dx, dv = block.dv;
    for_each_particle(block, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      double sum;                 // grad_i W_ij = F x_ij
      if (correction_.enabled) {  // v_ij . L_i grad W_ij
        const Matrix<D> L = matrix_row<D>(correction_.L, i);
        sum = weighted_total(block, begin, end, [&](std::uint32_t k) {
          return volume_j[k] * row<D>(dv, k).dot(L * row<D>(dx, k)) * F[k];
        });
      } else {
        sum = weighted_total(block, begin, end,
                             [&](std::uint32_t k) { return volume_j[k] * pair_dot<D>(dv, dx, k) * F[k]; });
      }
      drho_[i] += f.rho[i] * sum;
    });
  }

 private:
  GradientCorrection correction_;
  PairFields fields_;
  double* drho_ = nullptr;
};

const Registrar<Continuity> registrar{{"density_rate",
                                       "continuity",
                                       "d rho_i/dt = rho_i sum_j (m_j/rho_j) v_ij . grad W_ij (paper eq. 18)",
                                       "Zheng & Duan, J. Marine Sci. Appl. 9 (2010) 34, eq. 18",
                                       {corrected_gradient_param()}}};

}  // namespace
}  // namespace sphlab
