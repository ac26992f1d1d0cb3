// Symmetric pressure gradient (paper eq. 21; body force eq. 23 is added by the solver):
//   dv_i/dt = - sum_j m_j (P_i / rho_i^2 + P_j / rho_j^2) grad_i W_ij
#include "sphlab/pair_pass.hpp"

namespace sphlab {
namespace {

class SymmetricPressureGradient : public PairTerm {
 public:
  SymmetricPressureGradient(const Params&, const SceneContext&) {}
  void accumulate(Simulation& simulation) const override {
    ParticleSet& particles = simulation.particles();
    const PairFields f(particles);
    const auto a = particles.vector_field(ParticleSet::acceleration_names());
    const NeighbourList& list = simulation.neighbours();
    for_each_fluid_particle(simulation, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      const double pi_term = f.p[i] / (f.rho[i] * f.rho[i]);
      double sum[3] = {0, 0, 0};
      for (std::uint32_t k = begin; k < end; ++k) {
        const std::uint32_t j = list.index[k];
        const double s = f.mass[j] * (pi_term + f.p[j] / (f.rho[j] * f.rho[j])) * list.F[k];
        for (int d = 0; d < D; ++d) sum[d] += s * (f.x[d][i] - f.x[d][j]);
      }
      for (int d = 0; d < D; ++d) a[d][i] -= sum[d];
    });
  }
};

const Registrar<SymmetricPressureGradient> registrar{
    {"pressure_gradient",
     "symmetric",
     "-sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) grad W_ij (paper eq. 21)",
     "Monaghan, Annu. Rev. Astron. Astrophys. 30 (1992) 543; Zheng & Duan (2010) eq. 21",
     {}}};

}  // namespace
}  // namespace sphlab
