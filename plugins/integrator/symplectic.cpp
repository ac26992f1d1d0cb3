// Symplectic position-Verlet scheme as in DualSPHysics (Leimkuhler et al. 1996; Crespo et al.
// 2015, eqs. 20-22), w = v + vcorr:
//   predictor  x_{n+1/2} = x_n + dt/2 w_n,  v_{n+1/2} = v_n + dt/2 a_n,  rho_{n+1/2} = rho_n + dt/2 drho_n
//   corrector  rates at n+1/2;  v_{n+1} = v_n + dt a_{n+1/2},
//              x_{n+1} = x_{n+1/2} + dt/2 (v_{n+1} + vcorr_{n+1/2}),
//              rho_{n+1} = rho_n (2 - eps) / (2 + eps),  eps = -(drho_{n+1/2} / rho_{n+1/2}) dt
// The rho form applies to every scalar whose rate is proportional to it (the density); other
// scalars take the midpoint rule s_{n+1} = s_n + dt ds_{n+1/2}. Second order, time-reversible
// without dissipation; two rate evaluations per step.
#include "sphlab/simulation.hpp"

namespace sphlab {
namespace {

class Symplectic : public Integrator {
 public:
  Symplectic(const Params&, const SceneContext&) {}
  std::size_t memory_bytes() const override {
    std::size_t doubles = 0;
    for (const auto& group : start_) doubles += group.capacity();
    return doubles * sizeof(double);
  }
  void step(Stepper& stepper, double dt) override {
    const IntegratedState start = stepper.rates();
    const int D = start.dimension;
    // start_: v_n of motion group g, component d, in slot g * D + d; s_n of scalar n after them.
    const std::size_t scalar_slots = D * start.motions.size();
    start_.resize(scalar_slots + start.scalars.size());
    for (std::size_t g = 0; g < start.motions.size(); ++g)
      for (int d = 0; d < D; ++d) start_[g * D + d].resize(start.motions[g].count);
    for (std::size_t n = 0; n < start.scalars.size(); ++n) start_[scalar_slots + n].resize(start.scalars[n].count);
    update_in_parallel(
        start,
        [&](std::size_t g, int d, std::size_t i, std::size_t k) {
          const MotionState& m = start.motions[g];
          start_[g * D + d][k] = m.v[d][i];
          m.x[d][i] += 0.5 * dt * m.w(d, i);
          m.v[d][i] += 0.5 * dt * m.a[d][i];
        },
        [&](std::size_t n, std::size_t i, std::size_t k) {
          const ScalarState& s = start.scalars[n];
          start_[scalar_slots + n][k] = s.value[i];
          s.value[i] += 0.5 * dt * s.rate[i];
        });

    const IntegratedState half = stepper.rates();
    update_in_parallel(
        half,
        [&](std::size_t g, int d, std::size_t i, std::size_t k) {
          const MotionState& m = half.motions[g];
          m.v[d][i] = start_[g * D + d][k] + dt * m.a[d][i];
          m.x[d][i] += 0.5 * dt * m.w(d, i);  // w with v_{n+1}
        },
        [&](std::size_t n, std::size_t i, std::size_t k) {
          const ScalarState& s = half.scalars[n];
          const double s_start = start_[scalar_slots + n][k];
          if (s.proportional) {
            const double eps = -s.rate[i] / s.value[i] * dt;
            s.value[i] = s_start * (2.0 - eps) / (2.0 + eps);
          } else {
            s.value[i] = s_start + dt * s.rate[i];
          }
        });
  }

 private:
  std::vector<std::vector<double>> start_;  ///< v_n per component and s_n per scalar
};

const Registrar<Symplectic> registrar{
    {"integrator",
     "symplectic",
     "symplectic position Verlet (DualSPHysics), 2nd order, 2 evaluations/step",
     "Leimkuhler, Reich & Skeel (1996); Crespo et al., Comput. Phys. Commun. 187 (2015) 204, eqs. 20-22",
     {}}};

}  // namespace
}  // namespace sphlab
