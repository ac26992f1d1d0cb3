// Total energy (paper eq. 37): E = sum_j m_j g H_j + 0.5 sum_j m_j |v_j|^2, with H_j the
// height above the domain floor (generally -g . (x - x_floor)). Fluid particles only.
#include "sphlab/series_observer.hpp"

namespace sphlab {
namespace {

class Energy : public SeriesObserver {
 public:
  Energy(const Params& params, const SceneContext& context)
      : SeriesObserver(params, context, "energy.csv", {"t", "kinetic", "potential", "total"}) {}
  void observe(Simulation& simulation) override {
    const ParticleSet& p = simulation.particles();
    const SceneContext& c = simulation.context();
    const auto x = p.vector_field(ParticleSet::position_names());
    const auto v = p.vector_field(ParticleSet::velocity_names());
    const double* m = p.field("mass");
    double kinetic = 0, potential = 0;
    for (std::size_t i = 0; i < p.fluid_count(); ++i) {
      double v2 = 0, g_dot_x = 0;
      for (int d = 0; d < p.dimension(); ++d) {
        v2 += v[d][i] * v[d][i];
        g_dot_x += c.gravity[d] * (x[d][i] - c.domain_lo[d]);
      }
      kinetic += 0.5 * m[i] * v2;
      potential -= m[i] * g_dot_x;
    }
    append({simulation.time(), kinetic, potential, kinetic + potential});
  }
};

const Registrar<Energy> registrar{
    {"observer",
     "energy",
     "writes energy.csv: kinetic, potential (above the domain floor), total (paper eq. 37)",
     "Zheng & Duan (2010) eq. 37, Fig. 8",
     {observer_interval_param()}}};

}  // namespace
}  // namespace sphlab
