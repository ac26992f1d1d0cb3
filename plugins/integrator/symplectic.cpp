// Symplectic position-Verlet scheme as in DualSPHysics (Leimkuhler et al. 1996; Crespo et al.
// 2015, eqs. 20-22), w = v + vcorr:
//   predictor  x_{n+1/2} = x_n + dt/2 w_n,  v_{n+1/2} = v_n + dt/2 a_n,  rho_{n+1/2} = rho_n + dt/2 drho_n
//   corrector  rates at n+1/2;  v_{n+1} = v_n + dt a_{n+1/2},
//              x_{n+1} = x_{n+1/2} + dt/2 (v_{n+1} + vcorr_{n+1/2}),
//              rho_{n+1} = rho_n (2 - eps) / (2 + eps),  eps = -(drho_{n+1/2} / rho_{n+1/2}) dt
// Second order, time-reversible without dissipation; two rate evaluations per step.
#include "sphlab/simulation.hpp"

namespace sphlab {
namespace {

class Symplectic : public Integrator {
 public:
  Symplectic(const Params&, const SceneContext&) {}
  std::size_t memory_bytes() const override {
    std::size_t doubles = rho_start_.capacity();
    for (const auto& v : v_start_) doubles += v.capacity();
    return doubles * sizeof(double);
  }
  void step(Simulation& simulation, double dt) override {
    ParticleSet& particles = simulation.particles();
    const std::size_t n = particles.fluid_count();
    const int D = particles.dimension();
    simulation.compute_rates();
    {
      auto x = particles.vector_field(ParticleSet::position_names());
      auto v = particles.vector_field(ParticleSet::velocity_names());
      const auto a = particles.vector_field(ParticleSet::acceleration_names());
      double* rho = particles.field("rho");
      const double* drho = particles.field("drho");
      const bool corrected = particles.has_field(ParticleSet::position_correction_names()[0]);
      std::array<double*, 3> vcorr{};
      if (corrected) vcorr = particles.vector_field(ParticleSet::position_correction_names());
      for (int d = 0; d < D; ++d) {
        v_start_[d].assign(v[d], v[d] + n);
        for (std::size_t i = 0; i < n; ++i) {
          x[d][i] += 0.5 * dt * (v[d][i] + (corrected ? vcorr[d][i] : 0.0));
          v[d][i] += 0.5 * dt * a[d][i];
        }
      }
      rho_start_.assign(rho, rho + n);
      for (std::size_t i = 0; i < n; ++i) rho[i] += 0.5 * dt * drho[i];
    }
    simulation.refresh();  // ghosts rebuilt: pointers fetched again below
    simulation.compute_rates();
    auto x = particles.vector_field(ParticleSet::position_names());
    auto v = particles.vector_field(ParticleSet::velocity_names());
    const auto a = particles.vector_field(ParticleSet::acceleration_names());
    double* rho = particles.field("rho");
    const double* drho = particles.field("drho");
    const bool corrected = particles.has_field(ParticleSet::position_correction_names()[0]);
    std::array<double*, 3> vcorr{};
    if (corrected) vcorr = particles.vector_field(ParticleSet::position_correction_names());
    for (int d = 0; d < D; ++d)
      for (std::size_t i = 0; i < n; ++i) {
        v[d][i] = v_start_[d][i] + dt * a[d][i];
        x[d][i] += 0.5 * dt * (v[d][i] + (corrected ? vcorr[d][i] : 0.0));
      }
    for (std::size_t i = 0; i < n; ++i) {
      const double eps = -drho[i] / rho[i] * dt;
      rho[i] = rho_start_[i] * (2.0 - eps) / (2.0 + eps);
    }
  }

 private:
  std::vector<double> v_start_[3], rho_start_;
};

const Registrar<Symplectic> registrar{
    {"integrator",
     "symplectic",
     "symplectic position Verlet (DualSPHysics), 2nd order, 2 evaluations/step",
     "Leimkuhler, Reich & Skeel (1996); Crespo et al., Comput. Phys. Commun. 187 (2015) 204, eqs. 20-22",
     {}}};

}  // namespace
}  // namespace sphlab
