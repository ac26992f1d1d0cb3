// Laminar viscosity of Morris, Fox & Zhu (1997), J. Comput. Phys. 136, 214, eq. (8), with
// mu = rho nu:  dv_i/dt += sum_j m_j nu (rho_i + rho_j) / (rho_i rho_j)
//                          * (x_ij . grad_i W_ij) / (r_ij^2 + 0.01 h^2) * v_ij
// A hot pair term outside the framework: it runs in the solver's neighbour sweep like built-in ones.
#include "sphlab/pair_pass.hpp"

namespace example {

using namespace sphlab;

class MorrisLaminar : public PairTerm {
 public:
  MorrisLaminar(const Params& params, const SceneContext& context) : nu_(params.number("nu")), h_(context.h) {}
  bool needs_relative_velocity() const override { return true; }
  void prepare(const SweepView& view) override {
    fields_ = PairFields(view.particles);
    a_ = view.particles.vector_field(ParticleSet::acceleration_names());
  }
  void accumulate(const PairBlock& block) const override {
    const PairFields& f = fields_;
    const double eta2 = 0.01 * h_ * h_;
    for_each_particle(block, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      double sum[3] = {0, 0, 0};
      for (std::uint32_t k = begin; k < end; ++k) {
        const std::uint32_t j = block.j[k];
        // x_ij . grad_i W_ij = F r^2
        const double s = f.mass[j] * nu_ * (f.rho[i] + f.rho[j]) / (f.rho[i] * f.rho[j]) * block.F[k] * block.r2[k] /
                         (block.r2[k] + eta2);
        for (int d = 0; d < D; ++d) sum[d] += s * block.dv[d][k];
      }
      for (int d = 0; d < D; ++d) a_[d][i] += sum[d];
    });
  }

 private:
  double nu_, h_;
  PairFields fields_;
  std::array<double*, 3> a_{};
};

const Registrar<MorrisLaminar> registrar{
    {"viscosity",
     "example_morris_laminar",
     "laminar viscosity nu (Morris et al. 1997), from an external library",
     "Morris, Fox & Zhu, J. Comput. Phys. 136 (1997) 214, eq. 8",
     {ParamSpec::number("nu", 1e-6, 0.0, 1e3, "m^2/s", "kinematic viscosity (water: 1e-6)")}}};

}  // namespace example
