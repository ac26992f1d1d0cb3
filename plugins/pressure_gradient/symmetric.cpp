// Symmetric pressure gradient (paper eq. 21; body force eq. 23 is added by the solver):
//   dv_i/dt = - sum_j m_j (P_i / rho_i^2 + P_j / rho_j^2) grad_i W_ij
// With corrected_gradient, L_i grad_i W_ij: L_i times the whole sum, applied after the sweep
// (so each pair once serves it too).
#include "sphlab/pair_pass.hpp"

namespace sphlab {
namespace {

class SymmetricPressureGradient : public PairTerm {
 public:
  SymmetricPressureGradient(const Params& params, const SceneContext&) : correction_(params) {}
  std::vector<std::string> reads() const override { return correction_.reads(); }
  void add_fields(ParticleSet& particles) const override {
    particles.add_field("p_over_rho2");
    if (correction_.enabled) particles.add_vector_field(kSum);
  }
  /// Corrected: the sweep sums S_i = sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) grad_i W_ij into
  /// pressure_gradient_sum, and finish_sweep adds -L_i S_i to the acceleration.
  std::vector<std::string> accumulated_fields(int dimension) const override {
    return correction_.enabled ? component_names(ParticleSet::vector_component_names(kSum), dimension)
                               : std::vector<std::string>{};
  }
  std::vector<std::string> neighbour_fields() const override { return {"mass", "p_over_rho2"}; }
  void prepare(const SweepView& view) override {
    ParticleSet& particles = view.particles;
    const double* p = particles.field("p");
    const double* rho = particles.field("rho");
    double* p_over_rho2 = particles.field("p_over_rho2");
    p_over_rho2_ = p_over_rho2;
    for_each_row_in_parallel(particles, [&](std::size_t i) { p_over_rho2[i] = p[i] / (rho[i] * rho[i]); });
    mass_ = particles.field("mass");
    a_ = particles.vector_field(ParticleSet::acceleration_names());
    target_ = correction_.enabled ? particles.vector_field(ParticleSet::vector_component_names(kSum)) : a_;
    correction_.prepare(particles);
  }
  /// Corrected too: L_i applies to i's whole sum, after the sweep.
  bool accumulates_pairs_once() const override { return true; }
  std::vector<std::string> shared_fields(int dimension) const override {
    return component_names(
        correction_.enabled ? ParticleSet::vector_component_names(kSum) : ParticleSet::acceleration_names(), dimension);
  }
  /// j's share by Newton's third law (grad_j W_ji = -grad_i W_ij).
  void accumulate_once(const PairOnceBlock& block) const override {
    const double *mass_i = block.at_rows(mass_), *p_over_rho2_i = block.at_rows(p_over_rho2_);
    const double *mass_j = block.at_neighbours(mass_), *p_over_rho2_j = block.at_neighbours(p_over_rho2_), *F = block.F;
    const double scale = correction_.enabled ? 1.0 : -1.0;  // S_i, or -S_i straight to the acceleration
    with_dimension(block.dimension, [&](auto dim) {
      add_antisymmetric<decltype(dim)::value>(block, block.dx, scale, target_, vector_shares(block, target_),
                                              [&](std::uint32_t k) {
                                                const double g = (p_over_rho2_i[k] + p_over_rho2_j[k]) * F[k];
                                                return PairWeights{mass_j[k] * g, mass_i[k] * g};
                                              });
    });
  }
  void accumulate(const PairBlock& block) const override {
    const double *p_over_rho2 = p_over_rho2_, *F = block.F;
    const double *mass_j = block.at_neighbours(mass_), *p_over_rho2_j = block.at_neighbours(p_over_rho2_);
    const double scale = correction_.enabled ? 1.0 : -1.0;
    for_each_particle(block, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      const double pi_term = p_over_rho2[i];
      const Vector<D> sum = weighted_sum<D>(block, block.dx, begin, end, [&](std::uint32_t k) {
        return mass_j[k] * (pi_term + p_over_rho2_j[k]) * F[k];
      });
      add_to_row<D>(target_, i, scale * sum);
    });
  }
  void finish_sweep(const SweepView& view) const override {
    if (!correction_.enabled) return;
    for_each_row(view.particles.dimension(), view.particles.fluid_count(), [&](auto dim, std::size_t i) {
      constexpr int D = decltype(dim)::value;
      add_to_row<D>(a_, i, -correction_.apply<D>(i, row<D>(target_, i)));
    });
  }

 private:
  static constexpr const char* kSum = "pressure_gradient_sum";
  GradientCorrection correction_;
  double* p_over_rho2_ = nullptr;
  const double* mass_ = nullptr;
  std::array<double*, 3> a_{}, target_{};
};

const Registrar<SymmetricPressureGradient> registrar{
    {"pressure_gradient",
     "symmetric",
     "-sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) grad W_ij (paper eq. 21)",
     "Monaghan, Annu. Rev. Astron. Astrophys. 30 (1992) 543; Zheng & Duan (2010) eq. 21",
     {corrected_gradient_param()}}};

}  // namespace
}  // namespace sphlab
