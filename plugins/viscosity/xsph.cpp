// XSPH position correction (paper eq. 29): particles move with
//   v_i - epsilon sum_j (m_j / rho_j) v_ij W_ij
// (Monaghan 1989/1994 writes the pair mean rhobar_ij for rho_j: option "density").
// The correction enters the position update only, through the vcorr_* fields.
#include "sphlab/pair_pass.hpp"

namespace sphlab {
namespace {

class Xsph : public PositionCorrectionTerm {
 public:
  Xsph(const Params& params, const SceneContext&)
      : epsilon_(params.number("epsilon")), pair_mean_(params.string("density") == "pair_mean") {}
  bool needs_relative_velocity() const override { return true; }
  std::vector<std::string> neighbour_fields() const override {
    return pair_mean_ ? std::vector<std::string>{"mass", "rho"} : std::vector<std::string>{"volume"};
  }
  void prepare(const SweepView& view) override {
    fields_ = PairFields(view.particles);
    correction_ = view.particles.vector_field(ParticleSet::position_correction_names());
  }
  bool accumulates_pairs_once() const override { return true; }
  std::vector<std::string> shared_fields(int dimension) const override { return accumulated_fields(dimension); }
  /// j's share by symmetry (v_ji = -v_ij, W_ji = W_ij).
  void accumulate_once(const PairOnceBlock& block) const override {
    const PairFields& f = fields_;
    const double* W = block.W;
    const std::array<double*, 3> shares = vector_shares(block, correction_);
    with_dimension(block.dimension, [&](auto dim) {
      constexpr int D = decltype(dim)::value;
      if (pair_mean_) {
        const double *mass_i = block.at_rows(f.mass), *rho_i = block.at_rows(f.rho);
        const double *mass_j = block.at_neighbours(f.mass), *rho_j = block.at_neighbours(f.rho);
        add_antisymmetric<D>(block, block.dv, -epsilon_, correction_, shares, [&](std::uint32_t k) {
          const double g = W[k] / (0.5 * (rho_i[k] + rho_j[k]));
          return PairWeights{mass_j[k] * g, mass_i[k] * g};
        });
      } else {
        const double *volume_i = block.at_rows(f.volume), *volume_j = block.at_neighbours(f.volume);
        add_antisymmetric<D>(block, block.dv, -epsilon_, correction_, shares, [&](std::uint32_t k) {
          return PairWeights{volume_j[k] * W[k], volume_i[k] * W[k]};
        });
      }
    });
  }
  void accumulate(const PairBlock& block) const override {
    const PairFields& f = fields_;
    const bool pair_mean = pair_mean_;
    const double *rho = f.rho, *W = block.W;
    const double *mass_j = pair_mean ? block.at_neighbours(f.mass) : nullptr,
                 *rho_j = pair_mean ? block.at_neighbours(f.rho) : nullptr,
                 *volume_j = pair_mean ? nullptr : block.at_neighbours(f.volume);
    for_each_particle(block, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      const double rhoi = rho[i];
      const Vector<D> sum =
          pair_mean ? weighted_sum<D>(block, block.dv, begin, end,
                                      [&](std::uint32_t k) { return mass_j[k] / (0.5 * (rhoi + rho_j[k])) * W[k]; })
                    : weighted_sum<D>(block, block.dv, begin, end, [&](std::uint32_t k) { return volume_j[k] * W[k]; });
      add_to_row<D>(correction_, i, -epsilon_ * sum);
    });
  }

 private:
  double epsilon_;
  bool pair_mean_;
  PairFields fields_;
  std::array<double*, 3> correction_{};
};

const Registrar<Xsph> registrar{
    {"viscosity",
     "xsph",
     "XSPH position correction, v_i - eps sum_j (m_j/rho_j) v_ij W_ij (paper eq. 29)",
     "Monaghan, J. Comput. Phys. 82 (1989) 1; Zheng & Duan (2010) eq. 29",
     {ParamSpec::number("epsilon", 0.03, 0.0, 1.0, "-", "correction strength (paper: 0.03)"),
      ParamSpec::choice("density", "neighbour", {"neighbour", "pair_mean"},
                        "rho_j as in the paper, or the pair mean (rho_i + rho_j)/2 as in Monaghan 1994")}}};

}  // namespace
}  // namespace sphlab
