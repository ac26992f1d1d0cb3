// The force the boundary model applies to the fluid, as the model applies it: the rate terms'
// contributions from wall-role neighbours (wall particles, mirror ghosts) plus the boundary's
// own forces (repulsive walls), summed over the fluid (Simulation::compute_boundary_force).
// Unlike wall_pressure_integral, which integrates the fluid pressure next to one wall, this is
// the force in the fluid's momentum balance: d/dt sum m v = M g + F_boundary.
#include "sphlab/series_observer.hpp"

namespace sphlab {
namespace {

class BoundaryForce : public SeriesObserver {
 public:
  BoundaryForce(const Params& params, const SceneContext& context)
      : SeriesObserver(params, context, "boundary_force.csv", columns(context.dimension)),
        dimension_(context.dimension) {}
  bool needs_boundary_force() const override { return true; }
  bool runs_on_ranks() const override { return true; }
  void observe(const Simulation& simulation) override {
    const auto& f = simulation.boundary_force();
    std::vector<double> row{simulation.time()};
    for (int d = 0; d < dimension_; ++d) row.push_back(f[d]);
    append(row);
  }

 private:
  static std::vector<std::string> columns(int dimension) {
    std::vector<std::string> names{"t [s]", "fx_N", "fy_N"};
    if (dimension == 3) names.push_back("fz_N");
    return names;
  }
  int dimension_;
};

const Registrar<BoundaryForce> registrar{
    {"observer",
     "boundary_force",
     "writes boundary_force.csv: the force the boundary model applies to the fluid (2D: per metre of depth)",
     "momentum balance of the fluid: d/dt sum m v = M g + F_boundary",
     {observer_interval_param()}}};

}  // namespace
}  // namespace sphlab
