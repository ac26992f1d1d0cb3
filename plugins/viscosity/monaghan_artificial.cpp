// Monaghan artificial viscosity (paper eq. 22, with Monaghan's optional beta term):
//   Pi_ij = (-alpha cbar_ij phi_ij + beta phi_ij^2) / rhobar_ij   if v_ij . x_ij < 0, else 0
//   phi_ij = h v_ij . x_ij / (|x_ij|^2 + 0.01 h^2);  dv_i/dt -= sum_j m_j Pi_ij grad_i W_ij
// cbar uses each particle's sound speed from the EOS (c = c0 at rho0).
#include "sphlab/pair_pass.hpp"

namespace sphlab {
namespace {

class MonaghanArtificial : public PairTerm {
 public:
  MonaghanArtificial(const Params& params, const SceneContext& context)
      : alpha_(params.number("alpha")), beta_(params.number("beta")), h_(context.h) {}
  bool needs_sound_speed() const override { return true; }
  void accumulate(Simulation& simulation) const override {
    ParticleSet& particles = simulation.particles();
    const PairFields f(particles);
    const double* c = particles.field("c");
    const auto a = particles.vector_field(ParticleSet::acceleration_names());
    const NeighbourList& list = simulation.neighbours();
    const double eta2 = 0.01 * h_ * h_;
    for_each_fluid_particle(simulation, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      double sum[3] = {0, 0, 0};
      for (std::uint32_t k = begin; k < end; ++k) {
        const std::uint32_t j = list.index[k];
        double xij[3], v_dot_x = 0, r2 = 0;
        for (int d = 0; d < D; ++d) {
          xij[d] = f.x[d][i] - f.x[d][j];
          v_dot_x += (f.v[d][i] - f.v[d][j]) * xij[d];
          r2 += xij[d] * xij[d];
        }
        if (v_dot_x >= 0) continue;  // only approaching pairs
        const double phi = h_ * v_dot_x / (r2 + eta2);
        const double pi_ij = (-alpha_ * 0.5 * (c[i] + c[j]) * phi + beta_ * phi * phi) / (0.5 * (f.rho[i] + f.rho[j]));
        const double s = f.mass[j] * pi_ij * list.F[k];
        for (int d = 0; d < D; ++d) sum[d] += s * xij[d];
      }
      for (int d = 0; d < D; ++d) a[d][i] -= sum[d];
    });
  }

 private:
  double alpha_, beta_, h_;
};

const Registrar<MonaghanArtificial> registrar{
    {"viscosity",
     "monaghan_artificial",
     "Monaghan artificial viscosity for approaching pairs (paper eq. 22; beta term optional)",
     "Monaghan, Annu. Rev. Astron. Astrophys. 30 (1992) 543; Zheng & Duan (2010) eq. 22",
     {ParamSpec::number("alpha", 0.06, 0.0, 10.0, "-", "linear coefficient (paper: 0.01 unstable, 0.06 stable)"),
      ParamSpec::number("beta", 0.0, 0.0, 10.0, "-", "quadratic coefficient (paper: 0)")}}};

}  // namespace
}  // namespace sphlab
