// Verlet scheme as in DualSPHysics (Verlet 1967; Crespo et al. 2015, eqs. 17-19), w = v + vcorr:
//   x_{n+1} = x_n + dt w_n + 0.5 dt^2 a_n,  v_{n+1} = v_{n-1} + 2 dt a_n,  rho_{n+1} = rho_{n-1} + 2 dt drho_n
// and every `euler_every` steps (and on the first) the leapfrog is reset by
//   v_{n+1} = v_n + dt a_n,  rho_{n+1} = rho_n + dt drho_n,
// which damps the odd-even decoupling of the two interleaved sequences. One rate evaluation
// per step. v_{n-1}, rho_{n-1} are particle fields (so they follow reordering and checkpoints).
#include "integrator/integrated_fields.hpp"

namespace sphlab {
namespace {

const std::array<std::string, 3> kPreviousVelocity = {"verlet_vx", "verlet_vy", "verlet_vz"};

class Verlet : public Integrator {
 public:
  Verlet(const Params& params, const SceneContext&) : euler_every_(params.integer("euler_every")) {}
  void add_fields(ParticleSet& particles) override {
    for (int d = 0; d < particles.dimension(); ++d) particles.add_field(kPreviousVelocity[d]);
    particles.add_field("verlet_rho");
  }
  void step(Simulation& simulation, double dt) override {
    simulation.compute_rates();
    ParticleSet& particles = simulation.particles();
    const IntegratedFields f(particles);
    auto v_previous = particles.vector_field(kPreviousVelocity);
    double* rho_previous = particles.field("verlet_rho");
    const std::size_t step = simulation.steps();
    const bool euler = step == 0 || step % static_cast<std::size_t>(euler_every_) == 0;
    for (int d = 0; d < f.D; ++d)
      for (std::size_t i = 0; i < f.n; ++i) {
        f.x[d][i] += dt * f.w(d, i) + 0.5 * dt * dt * f.a[d][i];
        const double next = euler ? f.v[d][i] + dt * f.a[d][i] : v_previous[d][i] + 2.0 * dt * f.a[d][i];
        v_previous[d][i] = f.v[d][i];
        f.v[d][i] = next;
      }
    for (std::size_t i = 0; i < f.n; ++i) {
      const double next = euler ? f.rho[i] + dt * f.drho[i] : rho_previous[i] + 2.0 * dt * f.drho[i];
      rho_previous[i] = f.rho[i];
      f.rho[i] = next;
    }
  }

 private:
  int euler_every_;
};

const Registrar<Verlet> registrar{
    {"integrator",
     "verlet",
     "Verlet with a periodic Euler reset (DualSPHysics), 1 evaluation/step",
     "Verlet, Phys. Rev. 159 (1967) 98; Crespo et al., Comput. Phys. Commun. 187 (2015) 204, eqs. 17-19",
     {ParamSpec::integer("euler_every", 40, 1, 100000, "steps between the Euler steps that couple the sequences "
                                                        "(DualSPHysics: 40)")}}};

}  // namespace
}  // namespace sphlab
