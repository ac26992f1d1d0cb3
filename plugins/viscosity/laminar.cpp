// Laminar (physical) viscosity, kinematic viscosity nu, in one of two standard SPH forms, with
// x_ij . grad_i W_ij = F_ij r_ij^2 and eta^2 = 0.01 h^2:
//   morris   dv_i/dt += sum_j m_j nu (rho_i + rho_j) / (rho_i rho_j) (x_ij . grad W) / (r^2 + eta^2) v_ij
//            (Morris, Fox & Zhu 1997, eq. 8 with mu = rho nu)
//   lo_shao  dv_i/dt += sum_j m_j 4 nu / (rho_i + rho_j) (x_ij . grad W) / (r^2 + eta^2) v_ij
//            (Lo & Shao 2002; the laminar term of DualSPHysics)
#include "sphlab/pair_pass.hpp"

namespace sphlab {
namespace {

class Laminar : public PairTerm {
 public:
  Laminar(const Params& params, const SceneContext& context)
      : nu_(params.number("nu")), eta2_(0.01 * context.h * context.h), morris_(params.string("form") == "morris") {}
  bool needs_relative_velocity() const override { return true; }
  std::vector<std::string> neighbour_fields() const override { return {"mass", "rho"}; }
  void prepare(const SweepView& view) override {
    fields_ = PairFields(view.particles);
    a_ = view.particles.vector_field(ParticleSet::acceleration_names());
  }
  bool accumulates_pairs_once() const override { return true; }
  std::vector<std::string> shared_fields(int dimension) const override {
    return component_names(ParticleSet::acceleration_names(), dimension);
  }
  /// j's share by symmetry (the pair factor is symmetric, v_ji = -v_ij).
  void accumulate_once(const PairOnceBlock& block) const override {
    const double *r2 = block.r2, *F = block.F;
    const double *mass_i = block.at_rows(fields_.mass), *rho_i = block.at_rows(fields_.rho);
    const double *mass_j = block.at_neighbours(fields_.mass), *rho_j = block.at_neighbours(fields_.rho);
    const bool morris = morris_;
    const double nu = nu_, eta2 = eta2_;
    with_dimension(block.dimension, [&](auto dim) {
      add_antisymmetric<decltype(dim)::value>(block, block.dv, 1.0, a_, vector_shares(block, a_), [&](std::uint32_t k) {
        const double density = morris ? (rho_i[k] * rho_j[k]) / (rho_i[k] + rho_j[k]) : 0.25 * (rho_i[k] + rho_j[k]);
        const double g = nu * F[k] * r2[k] / ((r2[k] + eta2) * density);
        return PairWeights{mass_j[k] * g, mass_i[k] * g};
      });
    });
  }
  void accumulate(const PairBlock& block) const override {
    const double *rho_j = block.at_neighbours(fields_.rho), *mass_j = block.at_neighbours(fields_.mass), *r2 = block.r2,
                 *F = block.F;
    const bool morris = morris_;
    const double nu = nu_, eta2 = eta2_;
    for_each_particle(block, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      const double rho_i = fields_.rho[i];
      const Vector<D> sum = weighted_sum<D>(block, block.dv, begin, end, [&](std::uint32_t k) {
        const double density = morris ? (rho_i * rho_j[k]) / (rho_i + rho_j[k]) : 0.25 * (rho_i + rho_j[k]);
        return mass_j[k] * nu * F[k] * r2[k] / ((r2[k] + eta2) * density);
      });
      add_to_row<D>(a_, i, sum);
    });
  }

 private:
  double nu_, eta2_;
  bool morris_;
  PairFields fields_;
  std::array<double*, 3> a_{};
};

const Registrar<Laminar> registrar{
    {"viscosity",
     "laminar",
     "physical viscosity nu, Morris et al. (1997) or Lo & Shao (2002) form",
     "Morris, Fox & Zhu, J. Comput. Phys. 136 (1997) 214, eq. 8; Lo & Shao, Appl. Ocean Res. 24 (2002) 275",
     {ParamSpec::number("nu", 1e-6, 0.0, 1e3, "m^2/s", "kinematic viscosity (water: 1e-6)"),
      ParamSpec::choice("form", "morris", {"morris", "lo_shao"},
                        "morris: (rho_i + rho_j)/(rho_i rho_j); lo_shao: 4/(rho_i + rho_j)")}}};

}  // namespace
}  // namespace sphlab
