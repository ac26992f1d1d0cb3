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
    // half_: x and v of motion group g, component d, in slots 2 (g D + d) and 2 (g D + d) + 1;
    // the scalars after them.
    const std::size_t scalar_slots = 2 * D * start.motions.size();
    half_.resize(scalar_slots + start.scalars.size());
    for (std::size_t g = 0; g < start.motions.size(); ++g)
      for (std::size_t slot = 2 * g * D; slot < 2 * (g + 1) * D; ++slot) half_[slot].resize(start.motions[g].count);
    for (std::size_t n = 0; n < start.scalars.size(); ++n) half_[scalar_slots + n].resize(start.scalars[n].count);
    update_in_parallel(
        start,
        [&](std::size_t g, int d, std::size_t i, std::size_t k) {
          const MotionState& m = start.motions[g];
          const double w = m.w(d, i);
          half_[2 * (g * D + d)][k] = m.x[d][i] + 0.5 * dt * w;
          half_[2 * (g * D + d) + 1][k] = m.v[d][i] + 0.5 * dt * m.a[d][i];
          m.x[d][i] += dt * w + 0.5 * dt * dt * m.a[d][i];
          m.v[d][i] += dt * m.a[d][i];
        },
        [&](std::size_t n, std::size_t i, std::size_t k) {
          const ScalarState& s = start.scalars[n];
          half_[scalar_slots + n][k] = s.value[i] + 0.5 * dt * s.rate[i];
          s.value[i] += dt * s.rate[i];
        });

    const IntegratedState star = stepper.rates();  // at the predicted state, refreshed first
    update_in_parallel(
        star,
        [&](std::size_t g, int d, std::size_t i, std::size_t k) {
          const MotionState& m = star.motions[g];
          m.x[d][i] = half_[2 * (g * D + d)][k] + 0.5 * dt * m.w(d, i);
          m.v[d][i] = half_[2 * (g * D + d) + 1][k] + 0.5 * dt * m.a[d][i];
        },
        [&](std::size_t n, std::size_t i, std::size_t k) {
          const ScalarState& s = star.scalars[n];
          s.value[i] = half_[scalar_slots + n][k] + 0.5 * dt * s.rate[i];
        });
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
