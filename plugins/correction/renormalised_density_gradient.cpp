// Renormalised density gradient (Antuono et al. 2010, eq. 8), in the sweep after the kernel
// gradient correction:
//   <grad rho>_i = L_i sum_j (rho_j - rho_i) grad_i W_ij V_j   (field grad_rho),
// exact for a linear density field. Read by delta_sph with form "antuono". The sweep sums
// without L_i (each pair once where the scene allows: (rho_j - rho_i) x_ij is the same seen
// from both particles); finish_sweep applies it.
#include "sphlab/pair_pass.hpp"

namespace sphlab {
namespace {

class RenormalisedDensityGradient : public PairTerm {
 public:
  RenormalisedDensityGradient(const Params&, const SceneContext&) {}
  SweepStage stage() const override { return SweepStage::gradient; }
  /// Every persistent kind: the diffusion reads the gradient of every neighbour (wall
  /// particles' density is set by then, from the fluid or integrated).
  bool acts_on(Kind, const StateLayout&) const override { return true; }
  void add_fields(ParticleSet& particles) const override { particles.add_vector_field("grad_rho"); }
  std::vector<std::string> provides() const override { return {"grad_rho"}; }
  std::vector<std::string> reads() const override { return {"kgc_L"}; }
  std::vector<std::string> neighbour_fields() const override { return {"rho", "volume"}; }
  /// The sweep sums S_i = sum_j (rho_j - rho_i) grad_i W_ij V_j into grad_rho; finish_sweep
  /// makes it L_i S_i.
  std::vector<std::string> accumulated_fields(int dimension) const override {
    return component_names(ParticleSet::vector_component_names("grad_rho"), dimension);
  }
  void prepare(const SweepView& view) override {
    const ParticleSet& p = view.particles;
    rho_ = p.field("rho");
    volume_ = p.field("volume");
    L_ = p.matrix_field("kgc_L");
    gradient_ = view.particles.vector_field(ParticleSet::vector_component_names("grad_rho"));
  }
  void accumulate(const PairBlock& block) const override {
    const double *rho_j = block.at_neighbours(rho_), *volume_j = block.at_neighbours(volume_), *F = block.F;
    for_each_particle(block, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      const double rho_i = rho_[i];
      add_to_row<D>(gradient_, i, weighted_sum<D>(block, block.dx, begin, end, [&](std::uint32_t k) {
                      return (rho_j[k] - rho_i) * volume_j[k] * F[k];
                    }));
    });
  }
  /// Each pair once: (rho_j - rho_i) x_ij is the same seen from j, so j's share is i's with V_i.
  bool accumulates_pairs_once() const override { return true; }
  std::vector<std::string> shared_fields(int dimension) const override { return accumulated_fields(dimension); }
  void accumulate_once(const PairOnceBlock& block) const override {
    const double *rho_i = block.at_rows(rho_), *rho_j = block.at_neighbours(rho_), *volume_i = block.at_rows(volume_),
                 *volume_j = block.at_neighbours(volume_), *F = block.F;
    with_dimension(block.dimension, [&](auto dim) {
      add_antisymmetric<decltype(dim)::value>(block, block.dx, 1.0, gradient_, vector_shares(block, gradient_),
                                              [&](std::uint32_t k) {
                                                const double g = (rho_j[k] - rho_i[k]) * F[k];
                                                return PairWeights{volume_j[k] * g, -volume_i[k] * g};
                                              });
    });
  }
  void finish_sweep(const SweepView& view) const override {
    for_each_row(view.particles.dimension(), view.particles.persistent_count(), [&](auto dim, std::size_t i) {
      constexpr int D = decltype(dim)::value;
      const Vector<D> gradient = matrix_row<D>(L_, i) * row<D>(gradient_, i);
      for (int d = 0; d < D; ++d) gradient_[d][i] = gradient[d];
    });
  }

 private:
  const double *rho_ = nullptr, *volume_ = nullptr;
  std::array<const double*, 9> L_{};
  std::array<double*, 3> gradient_{};
};

const Registrar<RenormalisedDensityGradient> registrar{
    {"correction",
     "renormalised_density_gradient",
     "<grad rho>_i = L_i sum_j (rho_j - rho_i) grad W_ij V_j (for delta_sph form antuono; needs "
     "kernel_gradient_correction)",
     "Antuono, Colagrossi, Marrone & Molteni, Comput. Phys. Commun. 181 (2010) 532, eq. 8",
     {}}};

}  // namespace
}  // namespace sphlab
