// Improved Euler (Heun predictor-corrector) around the paper's updates, eqs. 24-30.
// With w = v + vcorr (the XSPH position velocity, eq. 29) and rates a, drho:
//   predictor  v* = v_n + dt a_n,   rho* = rho_n + dt drho_n,
//              x* = x_n + dt w_n + 0.5 dt^2 a_n            (the paper's 0.5 a dt^2 term)
//   corrector  rates at (x*, v*, rho*), P* = EOS(rho*), ghosts rebuilt;
//              v = v_n + dt/2 (a_n + a*),  rho = rho_n + dt/2 (drho_n + drho*),
//              x = x_n + dt/2 (w_n + w*)   (w* contains v* = v_n + dt a_n, so the 0.5 a dt^2
//              term is carried by the average).
// Every scalar the kinds integrate (rho here) is updated as rho is. Second order in dt; two
// rate evaluations per step. Between the stages only the partial sums x_n + dt/2 w_n,
// v_n + dt/2 a_n and s_n + dt/2 ds_n are kept (D + D + 1 arrays per group).
#include <omp.h>

#include "sphlab/simulation.hpp"

namespace sphlab {
namespace {

class ImprovedEuler : public Integrator {
 public:
  ImprovedEuler(const Params&, const SceneContext&) {}
  std::size_t memory_bytes() const override {
    std::size_t doubles = 0;
    for (const auto& group : half_) doubles += group.capacity();
    return doubles * sizeof(double);
  }
  void step(Stepper& stepper, double dt) override {
    const IntegratedState start = stepper.rates();
    const int D = start.dimension;
    half_.resize(2 * D * start.motions.size() + start.scalars.size());
    std::size_t slot = 0;
    for (const MotionState& m : start.motions)
      for (int d = 0; d < D; ++d) {
        std::vector<double>& x_half = half_[slot++];
        std::vector<double>& v_half = half_[slot++];
        x_half.resize(m.count);
        v_half.resize(m.count);
        const auto count = static_cast<std::ptrdiff_t>(m.count);
#pragma omp parallel for schedule(static)
        for (std::ptrdiff_t k = 0; k < count; ++k) {
          const std::size_t i = m.first + static_cast<std::size_t>(k);
          const double w = m.w(d, i);
          x_half[k] = m.x[d][i] + 0.5 * dt * w;
          v_half[k] = m.v[d][i] + 0.5 * dt * m.a[d][i];
          m.x[d][i] += dt * w + 0.5 * dt * dt * m.a[d][i];
          m.v[d][i] += dt * m.a[d][i];
        }
      }
    for (const ScalarState& s : start.scalars) {
      std::vector<double>& s_half = half_[slot++];
      s_half.resize(s.count);
      const auto count = static_cast<std::ptrdiff_t>(s.count);
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t k = 0; k < count; ++k) {
        const std::size_t i = s.first + static_cast<std::size_t>(k);
        s_half[k] = s.value[i] + 0.5 * dt * s.rate[i];
        s.value[i] += dt * s.rate[i];
      }
    }

    const IntegratedState star = stepper.rates();  // at the predicted state, refreshed first
    slot = 0;
    for (const MotionState& m : star.motions)
      for (int d = 0; d < D; ++d) {
        const std::vector<double>& x_half = half_[slot++];
        const std::vector<double>& v_half = half_[slot++];
        const auto count = static_cast<std::ptrdiff_t>(m.count);
#pragma omp parallel for schedule(static)
        for (std::ptrdiff_t k = 0; k < count; ++k) {
          const std::size_t i = m.first + static_cast<std::size_t>(k);
          m.x[d][i] = x_half[k] + 0.5 * dt * m.w(d, i);
          m.v[d][i] = v_half[k] + 0.5 * dt * m.a[d][i];
        }
      }
    for (const ScalarState& s : star.scalars) {
      const std::vector<double>& s_half = half_[slot++];
      const auto count = static_cast<std::ptrdiff_t>(s.count);
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t k = 0; k < count; ++k) {
        const std::size_t i = s.first + static_cast<std::size_t>(k);
        s.value[i] = s_half[k] + 0.5 * dt * s.rate[i];
      }
    }
  }

 private:
  std::vector<std::vector<double>> half_;  ///< the step's start terms of the averages, per component
};

const Registrar<ImprovedEuler> registrar{
    {"integrator",
     "improved_euler",
     "Heun predictor-corrector around eqs. 24-30 (0.5 a dt^2 in the predictor), 2nd order, 2 evaluations/step",
     "Zheng & Duan (2010) section 2.5 ('improved Euler'); Heun's method",
     {}}};

}  // namespace
}  // namespace sphlab
