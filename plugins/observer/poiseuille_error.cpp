// Error against start-up Poiseuille flow between plates at y = 0 and y = L (walls bottom and
// top), driven from rest by the body force F = gravity along x (Morris, Fox & Zhu 1997, eq. 21):
//   u(y, t) = F/(2 nu) y (L - y)
//           - sum_n 4 F L^2 / (nu pi^3 (2n+1)^3) sin(pi y (2n+1) / L) exp(-(2n+1)^2 pi^2 nu t / L^2)
// Writes poiseuille.csv: t, the largest particle speed u_x, the exact centre-line speed, and
// the L1 error sum |u_x,i - u(y_i, t)| / sum |u(y_i, t)| over the fluid.
#include <cmath>

#include "sphlab/series_observer.hpp"

namespace sphlab {
namespace {

class PoiseuilleError : public SeriesObserver {
 public:
  PoiseuilleError(const Params& params, const SceneContext& context)
      : SeriesObserver(params, context, "poiseuille.csv",
                       {"t [s]", "max_ux [m/s]", "exact_centre_ux [m/s]", "l1_error [-]"}),
        nu_(params.number("nu")),
        force_(context.gravity[0]),
        bottom_(context.domain_lo[1]),
        width_(context.domain_hi[1] - context.domain_lo[1]) {
    if (context.wall("bottom") == nullptr || context.wall("top") == nullptr)
      throw InputError("", "poiseuille_error needs walls bottom and top", "add \"bottom\" and \"top\" to domain.walls");
  }
  double exact(double y, double t) const {
    if (t <= 0) return 0.0;  // the flow starts from rest (the truncated series is ~1e-13 there)
    const double L = width_, F = force_;
    double u = F / (2 * nu_) * y * (L - y);
    for (int n = 0; n < 200; ++n) {
      const double m = 2 * n + 1;
      const double term = 4 * F * L * L / (nu_ * M_PI * M_PI * M_PI * m * m * m) * std::sin(M_PI * y * m / L) *
                          std::exp(-m * m * M_PI * M_PI * nu_ * t / (L * L));
      u -= term;
      if (std::abs(term) < 1e-16 * std::abs(F / nu_) * L * L) break;
    }
    return u;
  }
  void observe(const Simulation& simulation) override {
    const ParticleSet& p = simulation.particles();
    const double *y = p.field("y"), *vx = p.field("vx");
    const double t = simulation.time();
    double max_ux = 0, error = 0, norm = 0;
    for (std::size_t i = 0; i < p.fluid_count(); ++i) {
      const double u = exact(y[i] - bottom_, t);
      max_ux = std::max(max_ux, vx[i]);
      error += std::abs(vx[i] - u);
      norm += std::abs(u);
    }
    append({t, max_ux, exact(0.5 * width_, t), norm > 0 ? error / norm : 0.0});
  }

 private:
  double nu_, force_, bottom_, width_;
};

const Registrar<PoiseuilleError> registrar{
    {"observer",
     "poiseuille_error",
     "writes poiseuille.csv: start-up Poiseuille flow against the series solution (L1 error)",
     "Morris, Fox & Zhu, J. Comput. Phys. 136 (1997) 214, eq. 21",
     {observer_interval_param(),
      ParamSpec::positive("nu", 1e-6, "m^2/s", "kinematic viscosity of the exact solution")}}};

}  // namespace
}  // namespace sphlab
