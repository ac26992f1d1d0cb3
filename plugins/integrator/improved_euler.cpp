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
#include "integrator/integrated_fields.hpp"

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
    simulation.compute_rates();
    const IntegratedFields start(simulation.particles());
    const auto count = static_cast<std::ptrdiff_t>(start.n);
    for (int d = 0; d < start.D; ++d) {
      x_half_[d].resize(start.n);
      v_half_[d].resize(start.n);
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t i = 0; i < count; ++i) {
        const double w = start.w(d, i);
        x_half_[d][i] = start.x[d][i] + 0.5 * dt * w;
        v_half_[d][i] = start.v[d][i] + 0.5 * dt * start.a[d][i];
        start.x[d][i] += dt * w + 0.5 * dt * dt * start.a[d][i];
        start.v[d][i] += dt * start.a[d][i];
      }
    }
    rho_half_.resize(start.n);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t i = 0; i < count; ++i) {
      rho_half_[i] = start.rho[i] + 0.5 * dt * start.drho[i];
      start.rho[i] += dt * start.drho[i];
    }

    simulation.refresh();  // rebuilds ghosts: field pointers must be fetched again
    simulation.compute_rates();
    const IntegratedFields star(simulation.particles());
    for (int d = 0; d < star.D; ++d)
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t i = 0; i < count; ++i) {
        star.x[d][i] = x_half_[d][i] + 0.5 * dt * star.w(d, i);
        star.v[d][i] = v_half_[d][i] + 0.5 * dt * star.a[d][i];
      }
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t i = 0; i < count; ++i) star.rho[i] = rho_half_[i] + 0.5 * dt * star.drho[i];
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
