// Explicit Euler exactly as the paper writes eqs. 24-30 (one rate evaluation per step):
//   v_{n+1}   = v_n + a_n dt                                   (24)
//   rho_{n+1} = rho_n + drho_n dt                              (25), P_{n+1} = EOS (27)
//   x_{n+1}   = x_n + (v_{n+1} + vcorr_n) dt + 0.5 a_n dt^2   (29)
// Note: with v_{n+1} in (29) the displacement holds 1.5 a dt^2, not 0.5; the scheme is first
// order. Kept literal so the paper's scheme can be compared with improved_euler.
#include "sphlab/simulation.hpp"

namespace sphlab {
namespace {

class Euler : public Integrator {
 public:
  Euler(const Params&, const SceneContext&) {}
  void step(Simulation& simulation, double dt) override {
    ParticleSet& particles = simulation.particles();
    const std::size_t n = particles.fluid_count();
    const int D = particles.dimension();
    simulation.compute_rates();
    auto x = particles.vector_field(ParticleSet::position_names());
    auto v = particles.vector_field(ParticleSet::velocity_names());
    const auto a = particles.vector_field(ParticleSet::acceleration_names());
    const bool corrected = particles.has_field(ParticleSet::position_correction_names()[0]);
    std::array<double*, 3> vcorr{};
    if (corrected) vcorr = particles.vector_field(ParticleSet::position_correction_names());
    for (int d = 0; d < D; ++d)
      for (std::size_t i = 0; i < n; ++i) {
        v[d][i] += a[d][i] * dt;
        x[d][i] += (v[d][i] + (corrected ? vcorr[d][i] : 0.0)) * dt + 0.5 * a[d][i] * dt * dt;
      }
    double* rho = particles.field("rho");
    const double* drho = particles.field("drho");
    for (std::size_t i = 0; i < n; ++i) rho[i] += drho[i] * dt;
  }
};

const Registrar<Euler> registrar{{"integrator",
                                  "euler",
                                  "explicit Euler as written in eqs. 24-30 (first order, 1 evaluation/step)",
                                  "Zheng & Duan (2010) eqs. 24-30",
                                  {}}};

}  // namespace
}  // namespace sphlab
