// Adaptive time step from the stability limits (Monaghan & Kos 1999; Morris et al. 1997):
//   dt = C min( h / (c_max + |v|_max),  sqrt(h / |a|_max) ),  and dt <= 0.125 h^2 / nu when nu > 0,
// with c_max the EOS sound speed at the largest density, evaluated before each step on the
// state and accelerations left by the previous one (the first step has no forces yet).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "sphlab/simulation.hpp"

namespace sphlab {
namespace {

class CflTimeStep : public TimeStep {
 public:
  CflTimeStep(const Params& params, const SceneContext& context)
      : coefficient_(params.number("coefficient")),
        nu_(params.number("nu")),
        max_dt_(params.number("max_dt")),
        h_(context.h),
        nominal_(coefficient_ * context.h / (context.c0 + context.v_max)) {
    if (nu_ > 0) nominal_ = std::min(nominal_, 0.125 * h_ * h_ / nu_);
    nominal_ = std::min(nominal_, max_dt_);
  }
  double next_dt(const Simulation& simulation) const override {
    const ParticleSet& p = simulation.particles();
    const int D = p.dimension();
    const auto v = p.vector_field(ParticleSet::velocity_names());
    const auto a = p.vector_field(ParticleSet::acceleration_names());
    const double* rho = p.field("rho");
    double rho_max = 0, v2_max = 0, a2_max = 0;  // maxima: the same on any thread count
    const auto n = static_cast<std::ptrdiff_t>(p.fluid_count());
#pragma omp parallel for schedule(static) reduction(max : rho_max, v2_max, a2_max)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      double v2 = 0, a2 = 0;
      for (int d = 0; d < D; ++d) {
        v2 += v[d][i] * v[d][i];
        a2 += a[d][i] * a[d][i];
      }
      rho_max = std::max(rho_max, rho[i]);
      v2_max = std::max(v2_max, v2);
      a2_max = std::max(a2_max, a2);
    }
    double maxima[3] = {rho_max, v2_max, a2_max};  // over every process
    simulation.reductions().max(maxima, 3);
    rho_max = maxima[0];
    v2_max = maxima[1];
    a2_max = maxima[2];
    const double c_max = simulation.equation_of_state().sound_speed(rho_max);
    double dt = h_ / (c_max + std::sqrt(v2_max));
    if (a2_max > 0) dt = std::min(dt, std::sqrt(h_ / std::sqrt(a2_max)));
    dt *= coefficient_;
    if (nu_ > 0) dt = std::min(dt, 0.125 * h_ * h_ / nu_);
    return std::min(dt, max_dt_);
  }
  double nominal_dt() const override { return nominal_; }

 private:
  double coefficient_, nu_, max_dt_, h_;
  double nominal_;  ///< the acoustic (and viscous) limit at rest, for the check report
};

const Registrar<CflTimeStep> registrar{
    {"time_step",
     "cfl",
     "adaptive dt = C min(h / (c + |v|), sqrt(h / |a|)), viscous limit 0.125 h^2 / nu",
     "Monaghan & Kos, J. Waterway Port Coastal Ocean Eng. 125 (1999) 145; Morris et al. (1997) eq. 12",
     {ParamSpec::number("coefficient", 0.2, 0.01, 1.0, "-", "C (DualSPHysics: 0.2)"),
      ParamSpec::number("nu", 0.0, 0.0, 1e3, "m^2/s", "kinematic viscosity of the viscous limit (0: none)"),
      ParamSpec::positive("max_dt", 1.0, "s", "upper bound on dt")}}};

}  // namespace
}  // namespace sphlab
