// Verlet scheme as in DualSPHysics (Verlet 1967; Crespo et al. 2015, eqs. 17-19), w = v + vcorr:
//   x_{n+1} = x_n + dt w_n + 0.5 dt^2 a_n,  v_{n+1} = v_{n-1} + 2 dt a_n,  rho_{n+1} = rho_{n-1} + 2 dt drho_n
// and every `euler_every` steps (and on the first) the leapfrog is reset by
//   v_{n+1} = v_n + dt a_n,  rho_{n+1} = rho_n + dt drho_n,
// which damps the odd-even decoupling of the two interleaved sequences. One rate evaluation
// per step. The previous values (v_{n-1} and every integrated scalar's s_{n-1}) are particle
// fields "verlet_<field>", so they follow reordering, removal and checkpoints.
#include "sphlab/simulation.hpp"

namespace sphlab {
namespace {

std::string previous_name(const std::string& field) { return "verlet_" + field; }

class Verlet : public Integrator {
 public:
  Verlet(const Params& params, const SceneContext&) : euler_every_(params.integer("euler_every")) {}
  void add_fields(ParticleSet& particles, const StateLayout& layout) override {
    if (layout.anything_moves())
      for (int d = 0; d < particles.dimension(); ++d)
        particles.add_field(previous_name(ParticleSet::velocity_names()[d]));
    for (const auto& name : layout.scalar_fields()) particles.add_field(previous_name(name));
  }
  void step(Stepper& stepper, double dt) override {
    const std::size_t step = stepper.steps();
    const bool euler = step == 0 || step % static_cast<std::size_t>(euler_every_) == 0;
    const IntegratedState state = stepper.rates();
    std::array<double*, 3> v_previous{};
    if (!state.motions.empty())
      for (int d = 0; d < state.dimension; ++d)
        v_previous[d] = stepper.field(previous_name(ParticleSet::velocity_names()[d]));
    previous_.clear();
    for (const ScalarState& s : state.scalars) previous_.push_back(stepper.field(previous_name(s.name)));
    update_in_parallel(
        state,
        [&](std::size_t g, int d, std::size_t i, std::size_t) {
          const MotionState& m = state.motions[g];
          m.x[d][i] += dt * m.w(d, i) + 0.5 * dt * dt * m.a[d][i];
          const double next = euler ? m.v[d][i] + dt * m.a[d][i] : v_previous[d][i] + 2.0 * dt * m.a[d][i];
          v_previous[d][i] = m.v[d][i];
          m.v[d][i] = next;
        },
        [&](std::size_t n, std::size_t i, std::size_t) {
          const ScalarState& s = state.scalars[n];
          double* previous = previous_[n];
          const double next = euler ? s.value[i] + dt * s.rate[i] : previous[i] + 2.0 * dt * s.rate[i];
          previous[i] = s.value[i];
          s.value[i] = next;
        });
  }

 private:
  int euler_every_;
  std::vector<double*> previous_;  ///< each scalar's value at the previous step
};

const Registrar<Verlet> registrar{
    {"integrator",
     "verlet",
     "Verlet with a periodic Euler reset (DualSPHysics), 1 evaluation/step",
     "Verlet, Phys. Rev. 159 (1967) 98; Crespo et al., Comput. Phys. Commun. 187 (2015) 204, eqs. 17-19",
     {ParamSpec::integer("euler_every", 40, 1, 100000,
                         "steps between the Euler steps that couple the sequences "
                         "(DualSPHysics: 40)")}}};

}  // namespace
}  // namespace sphlab
