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
  void prepare(const SweepView& view) override {
    fields_ = PairFields(view.particles);
    a_ = view.particles.vector_field(ParticleSet::acceleration_names());
  }
  void accumulate(const PairBlock& block) const override {
    const double *rho = fields_.rho, *mass = fields_.mass, *r2 = block.r2, *F = block.F;
    const std::uint32_t* jj = block.j;
    for_each_particle(block, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      const double rhoi = rho[i];
      const Vector<D> sum = weighted_sum<D>(block, block.dv, begin, end, [&](std::uint32_t k) {
        const std::uint32_t j = jj[k];
        const double density = morris_ ? (rhoi * rho[j]) / (rhoi + rho[j]) : 0.25 * (rhoi + rho[j]);
        return mass[j] * nu_ * F[k] * r2[k] / ((r2[k] + eta2_) * density);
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
