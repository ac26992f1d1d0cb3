// Continuity equation in the paper's form (eq. 18):
//   d rho_i / dt = rho_i * sum_j (m_j / rho_j) v_ij . grad_i W_ij
#include "sphlab/pair_pass.hpp"

namespace sphlab {
namespace {

class Continuity : public PairTerm {
 public:
  Continuity(const Params&, const SceneContext&) {}
  void accumulate(Simulation& simulation) const override {
    const PairFields f(simulation.particles());
    double* drho = simulation.particles().field("drho");
    const NeighbourList& list = simulation.neighbours();
    for_each_fluid_particle(simulation, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      double sum = 0;
      for (std::uint32_t k = begin; k < end; ++k) {
        const std::uint32_t j = list.index[k];
        double v_dot_x = 0;  // v_ij . x_ij; grad_i W_ij = F x_ij
        for (int d = 0; d < D; ++d) v_dot_x += (f.v[d][i] - f.v[d][j]) * (f.x[d][i] - f.x[d][j]);
        sum += f.mass[j] / f.rho[j] * v_dot_x * list.F[k];
      }
      drho[i] += f.rho[i] * sum;
    });
  }
};

const Registrar<Continuity> registrar{{"density_rate",
                                       "continuity",
                                       "d rho_i/dt = rho_i sum_j (m_j/rho_j) v_ij . grad W_ij (paper eq. 18)",
                                       "Zheng & Duan, J. Marine Sci. Appl. 9 (2010) 34, eq. 18",
                                       {}}};

}  // namespace
}  // namespace sphlab
