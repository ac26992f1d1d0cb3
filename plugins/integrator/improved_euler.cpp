// Improved Euler (Heun predictor-corrector) around the paper's updates, eqs. 24-30.
// With w = v + vcorr (the XSPH position velocity, eq. 29) and rates a, drho:
//   predictor  v* = v_n + dt a_n,   rho* = rho_n + dt drho_n,
//              x* = x_n + dt w_n + 0.5 dt^2 a_n            (the paper's 0.5 a dt^2 term)
//   corrector  rates at (x*, v*, rho*), P* = EOS(rho*), ghosts rebuilt;
//              v = v_n + dt/2 (a_n + a*),  rho = rho_n + dt/2 (drho_n + drho*),
//              x = x_n + dt/2 (w_n + w*)   (w* contains v* = v_n + dt a_n, so the 0.5 a dt^2
//              term is carried by the average).
// Second order in dt; two rate evaluations per step.
#include "integrator/state_arrays.hpp"

namespace sphlab {
namespace {

class ImprovedEuler : public Integrator {
 public:
  ImprovedEuler(const Params&, const SceneContext&) {}
  void step(Simulation& simulation, double dt) override {
    ParticleSet& particles = simulation.particles();
    const std::size_t n = particles.fluid_count();
    const int D = particles.dimension();
    simulation.compute_rates();
    start_.save(particles);
    auto x = particles.vector_field(ParticleSet::position_names());
    auto v = particles.vector_field(ParticleSet::velocity_names());
    double* rho = particles.field("rho");
    for (int d = 0; d < D; ++d)
      for (std::size_t i = 0; i < n; ++i) {
        x[d][i] = start_.x[d][i] + dt * start_.w[d][i] + 0.5 * dt * dt * start_.a[d][i];
        v[d][i] = start_.v[d][i] + dt * start_.a[d][i];
      }
    for (std::size_t i = 0; i < n; ++i) rho[i] = start_.rho[i] + dt * start_.drho[i];

    simulation.refresh();  // rebuilds ghosts: field pointers must be fetched again
    simulation.compute_rates();
    x = particles.vector_field(ParticleSet::position_names());
    v = particles.vector_field(ParticleSet::velocity_names());
    rho = particles.field("rho");
    const auto a = particles.vector_field(ParticleSet::acceleration_names());
    const double* drho = particles.field("drho");
    const bool corrected = particles.has_field(ParticleSet::position_correction_names()[0]);
    std::array<double*, 3> vcorr{};
    if (corrected) vcorr = particles.vector_field(ParticleSet::position_correction_names());
    for (int d = 0; d < D; ++d)
      for (std::size_t i = 0; i < n; ++i) {
        const double w_star = v[d][i] + (corrected ? vcorr[d][i] : 0.0);
        x[d][i] = start_.x[d][i] + 0.5 * dt * (start_.w[d][i] + w_star);
        v[d][i] = start_.v[d][i] + 0.5 * dt * (start_.a[d][i] + a[d][i]);
      }
    for (std::size_t i = 0; i < n; ++i) rho[i] = start_.rho[i] + 0.5 * dt * (start_.drho[i] + drho[i]);
  }

 private:
  SavedState start_;
};

const Registrar<ImprovedEuler> registrar{
    {"integrator",
     "improved_euler",
     "Heun predictor-corrector around eqs. 24-30 (0.5 a dt^2 in the predictor), 2nd order, 2 evaluations/step",
     "Zheng & Duan (2010) section 2.5 ('improved Euler'); Heun's method",
     {}}};

}  // namespace
}  // namespace sphlab
