// Improved Euler (Heun predictor-corrector) around the paper's updates, eqs. 24-30.
// With w = v + vcorr (the XSPH position velocity, eq. 29) and rates a, drho:
//   predictor  v* = v_n + dt a_n,   rho* = rho_n + dt drho_n,
//              x* = x_n + dt w_n + 0.5 dt^2 a_n            (the paper's 0.5 a dt^2 term)
//   corrector  rates at (x*, v*, rho*), P* = EOS(rho*), ghosts rebuilt;
//              v = v_n + dt/2 (a_n + a*),  rho = rho_n + dt/2 (drho_n + drho*),
//              x = x_n + dt/2 (w_n + w*)   (w* contains v* = v_n + dt a_n, so the 0.5 a dt^2
//              term is carried by the average).
// Second order in dt; two rate evaluations per step. Between the stages only the partial
// sums x_n + dt/2 w_n, v_n + dt/2 a_n and rho_n + dt/2 drho_n are kept (D + D + 1 arrays).
#include "sphlab/simulation.hpp"

namespace sphlab {
namespace {

class ImprovedEuler : public Integrator {
 public:
  ImprovedEuler(const Params&, const SceneContext&) {}
  std::size_t memory_bytes() const override {
    std::size_t doubles = rho_half_.capacity();
    for (int d = 0; d < 3; ++d) doubles += x_half_[d].capacity() + v_half_[d].capacity();
    return doubles * sizeof(double);
  }
  void step(Simulation& simulation, double dt) override {
    ParticleSet& particles = simulation.particles();
    const std::size_t n = particles.fluid_count();
    const int D = particles.dimension();
    simulation.compute_rates();
    auto x = particles.vector_field(ParticleSet::position_names());
    auto v = particles.vector_field(ParticleSet::velocity_names());
    auto a = particles.vector_field(ParticleSet::acceleration_names());
    double* rho = particles.field("rho");
    double* drho = particles.field("drho");
    const bool corrected = particles.has_field(ParticleSet::position_correction_names()[0]);
    std::array<double*, 3> vcorr{};
    if (corrected) vcorr = particles.vector_field(ParticleSet::position_correction_names());
    const auto count = static_cast<std::ptrdiff_t>(n);
    for (int d = 0; d < D; ++d) {
      x_half_[d].resize(n);
      v_half_[d].resize(n);
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t i = 0; i < count; ++i) {
        const double w = v[d][i] + (corrected ? vcorr[d][i] : 0.0);
        x_half_[d][i] = x[d][i] + 0.5 * dt * w;
        v_half_[d][i] = v[d][i] + 0.5 * dt * a[d][i];
        x[d][i] += dt * w + 0.5 * dt * dt * a[d][i];
        v[d][i] += dt * a[d][i];
      }
    }
    rho_half_.resize(n);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t i = 0; i < count; ++i) {
      rho_half_[i] = rho[i] + 0.5 * dt * drho[i];
      rho[i] += dt * drho[i];
    }

    simulation.refresh();  // rebuilds ghosts: field pointers must be fetched again
    simulation.compute_rates();
    x = particles.vector_field(ParticleSet::position_names());
    v = particles.vector_field(ParticleSet::velocity_names());
    a = particles.vector_field(ParticleSet::acceleration_names());
    rho = particles.field("rho");
    drho = particles.field("drho");
    if (corrected) vcorr = particles.vector_field(ParticleSet::position_correction_names());
    for (int d = 0; d < D; ++d)
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t i = 0; i < count; ++i) {
        const double w_star = v[d][i] + (corrected ? vcorr[d][i] : 0.0);
        x[d][i] = x_half_[d][i] + 0.5 * dt * w_star;
        v[d][i] = v_half_[d][i] + 0.5 * dt * a[d][i];
      }
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t i = 0; i < count; ++i) rho[i] = rho_half_[i] + 0.5 * dt * drho[i];
  }

 private:
  std::vector<double> x_half_[3], v_half_[3], rho_half_;  ///< the step's start terms of the averages
};

const Registrar<ImprovedEuler> registrar{
    {"integrator",
     "improved_euler",
     "Heun predictor-corrector around eqs. 24-30 (0.5 a dt^2 in the predictor), 2nd order, 2 evaluations/step",
     "Zheng & Duan (2010) section 2.5 ('improved Euler'); Heun's method",
     {}}};

}  // namespace
}  // namespace sphlab
