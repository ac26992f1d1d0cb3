// Error against the Taylor-Green vortex (doubly periodic square of side L, k = 2 pi / L):
//   u = U e^{-2 nu k^2 t} ( sin kx cos ky, -cos kx sin ky ),  so max |u| = U exp(-8 pi^2 t / Re)
// for L = 1 and Re = U L / nu. Writes taylor_green.csv: t, max |u| of the particles, the exact
// max |u|, the L1 velocity error sum |u_i - u(x_i)| / sum |u(x_i)| over the fluid, and the
// L1 error of the speed, sum ||u_i| - |u(x_i)|| / sum |u(x_i)| (PySPH's taylor_green "l1",
// blind to direction: at most the first).
#include <cmath>

#include "sphlab/series_observer.hpp"

namespace sphlab {
namespace {

class TaylorGreenError : public SeriesObserver {
 public:
  TaylorGreenError(const Params& params, const SceneContext& context)
      : SeriesObserver(params, context, "taylor_green.csv",
                       {"t [s]", "max_speed [m/s]", "exact_max_speed [m/s]", "l1_error [-]", "l1_speed_error [-]"}),
        amplitude_(params.number("amplitude")),
        nu_(params.number("nu")),
        lo_{context.domain_lo[0], context.domain_lo[1]},
        k_(2 * M_PI / (context.domain_hi[0] - context.domain_lo[0])) {
    if (context.dimension != 2 || !context.periodic[0] || !context.periodic[1])
      throw InputError("", "taylor_green_error needs a 2D domain periodic along x and y",
                       "set dimension 2 and domain.periodic [\"x\", \"y\"]");
  }
  void observe(const Simulation& simulation) override {
    const ParticleSet& p = simulation.particles();
    const double *x = p.field("x"), *y = p.field("y"), *vx = p.field("vx"), *vy = p.field("vy");
    const double decay = amplitude_ * std::exp(-2 * nu_ * k_ * k_ * simulation.time());
    double max_speed = 0, error = 0, speed_error = 0, norm = 0;
    for (std::size_t i = 0; i < p.fluid_count(); ++i) {
      const double kx = k_ * (x[i] - lo_[0]), ky = k_ * (y[i] - lo_[1]);
      const double ux = decay * std::sin(kx) * std::cos(ky), uy = -decay * std::cos(kx) * std::sin(ky);
      const double speed = std::hypot(vx[i], vy[i]), exact_speed = std::hypot(ux, uy);
      max_speed = std::max(max_speed, speed);
      error += std::hypot(vx[i] - ux, vy[i] - uy);
      speed_error += std::abs(speed - exact_speed);
      norm += exact_speed;
    }
    append({simulation.time(), max_speed, decay, norm > 0 ? error / norm : 0.0, norm > 0 ? speed_error / norm : 0.0});
  }

 private:
  double amplitude_, nu_;
  double lo_[2];
  double k_;
};

const Registrar<TaylorGreenError> registrar{
    {"observer",
     "taylor_green_error",
     "writes taylor_green.csv: max |u| against U exp(-2 nu k^2 t), the L1 velocity and speed errors",
     "Taylor & Green, Proc. R. Soc. A 158 (1937) 499; SPH use e.g. Adami et al., J. Comput. Phys. 241 (2013) 292",
     {observer_interval_param(),
      ParamSpec::positive("amplitude", 1.0, "m/s", "U, the initial velocity amplitude of the fluid block"),
      ParamSpec::positive("nu", 0.01, "m^2/s", "kinematic viscosity of the exact solution (Re = U L / nu)")}}};

}  // namespace
}  // namespace sphlab
