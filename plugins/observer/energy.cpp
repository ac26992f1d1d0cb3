// Total energy (paper eq. 37): E = sum_j m_j g H_j + 0.5 sum_j m_j |v_j|^2, with H_j the
// height above the domain floor (generally -g . (x - x_floor)). Fluid particles only.
#include "sphlab/series_observer.hpp"

namespace sphlab {
namespace {

class Energy : public SeriesObserver {
 public:
  Energy(const Params& params, const SceneContext& context)
      : SeriesObserver(params, context, "energy.csv", columns(context.dimension)) {}
  bool runs_on_ranks() const override { return true; }
  void observe(const Simulation& simulation) override {
    const SceneContext& c = simulation.context();
    const FluidEnergy e = fluid_energy(simulation.particles(), c.gravity, c.domain_lo, simulation.reductions());
    append({simulation.time(), e.kinetic, e.potential, e.total()});
  }

 private:
  /// Energy per metre of depth in 2D.
  static std::vector<std::string> columns(int dimension) {
    const std::string unit = dimension == 2 ? " [J/m]" : " [J]";
    return {"t [s]", "kinetic" + unit, "potential" + unit, "total" + unit};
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
