// Symplectic position-Verlet scheme as in DualSPHysics (Leimkuhler et al. 1996; Crespo et al.
// 2015, eqs. 20-22), w = v + vcorr:
//   predictor  x_{n+1/2} = x_n + dt/2 w_n,  v_{n+1/2} = v_n + dt/2 a_n,  rho_{n+1/2} = rho_n + dt/2 drho_n
//   corrector  rates at n+1/2;  v_{n+1} = v_n + dt a_{n+1/2},
//              x_{n+1} = x_{n+1/2} + dt/2 (v_{n+1} + vcorr_{n+1/2}),
//              rho_{n+1} = rho_n (2 - eps) / (2 + eps),  eps = -(drho_{n+1/2} / rho_{n+1/2}) dt
// Second order, time-reversible without dissipation; two rate evaluations per step.
#include "integrator/integrated_fields.hpp"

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
    simulation.compute_rates();
    const IntegratedFields start(simulation.particles());
    for (int d = 0; d < start.D; ++d) {
      v_start_[d].assign(start.v[d], start.v[d] + start.n);
      for (std::size_t i = 0; i < start.n; ++i) {
        start.x[d][i] += 0.5 * dt * start.w(d, i);
        start.v[d][i] += 0.5 * dt * start.a[d][i];
      }
    }
    rho_start_.assign(start.rho, start.rho + start.n);
    for (std::size_t i = 0; i < start.n; ++i) start.rho[i] += 0.5 * dt * start.drho[i];

    simulation.refresh();  // ghosts rebuilt: pointers fetched again
    simulation.compute_rates();
    const IntegratedFields half(simulation.particles());
    for (int d = 0; d < half.D; ++d)
      for (std::size_t i = 0; i < half.n; ++i) {
        half.v[d][i] = v_start_[d][i] + dt * half.a[d][i];
        half.x[d][i] += 0.5 * dt * half.w(d, i);  // w with v_{n+1}
      }
    for (std::size_t i = 0; i < half.n; ++i) {
      const double eps = -half.drho[i] / half.rho[i] * dt;
      half.rho[i] = rho_start_[i] * (2.0 - eps) / (2.0 + eps);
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
