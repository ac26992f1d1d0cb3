// Explicit Euler exactly as the paper writes eqs. 24-30 (one rate evaluation per step):
//   v_{n+1}   = v_n + a_n dt                                   (24)
//   rho_{n+1} = rho_n + drho_n dt                              (25), P_{n+1} = EOS (27)
//   x_{n+1}   = x_n + (v_{n+1} + vcorr_n) dt + 0.5 a_n dt^2   (29)
// Note: with v_{n+1} in (29) the displacement holds 1.5 a dt^2, not 0.5; the scheme is first
// order. Kept literal so the paper's scheme can be compared with improved_euler. Every scalar
// the kinds integrate is updated as rho is.
#include "sphlab/simulation.hpp"

namespace sphlab {
namespace {

class Euler : public Integrator {
 public:
  Euler(const Params&, const SceneContext&) {}
  void step(Stepper& stepper, double dt) override {
    const IntegratedState state = stepper.rates();
    update_in_parallel(
        state,
        [&](std::size_t g, int d, std::size_t i, std::size_t) {
          const MotionState& m = state.motions[g];
          m.v[d][i] += m.a[d][i] * dt;
          m.x[d][i] += m.w(d, i) * dt + 0.5 * m.a[d][i] * dt * dt;
        },
        [&](std::size_t n, std::size_t i, std::size_t) {
          const ScalarState& s = state.scalars[n];
          s.value[i] += s.rate[i] * dt;
        });
  }
};

const Registrar<Euler> registrar{{"integrator",
                                  "euler",
                                  "explicit Euler as written in eqs. 24-30 (first order, 1 evaluation/step)",
                                  "Zheng & Duan (2010) eqs. 24-30",
                                  {}}};

}  // namespace
}  // namespace sphlab
