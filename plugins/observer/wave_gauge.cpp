// Free-surface elevation along vertical lines (y is vertical): at x (2D) or (x, z) (3D). The
// criterion is the fluid's kernel sum C(y) = sum_j V_j W(|x_j - (x, y, z)|) over the fluid
// particles: about 1 inside the water, 0.5 at a flat free surface, 0 in air. Coming down the
// line from the top of the domain (as an acoustic gauge looks from above), the surface is the
// first height where C reaches 0.5, located between samples dx/8 apart by linear
// interpolation. A single particle or a thin sheet (C < 0.5 everywhere: spray) is not a
// surface. A line with no such height reads the domain floor (a dry gauge: elevation 0 above
// the floor). Elevations are heights above the domain floor [m].
#include <cmath>

#include "fluid_sampling.hpp"
#include "sphlab/series_observer.hpp"

namespace sphlab {
namespace {

class WaveGauge : public SeriesObserver {
 public:
  WaveGauge(const Params& params, const SceneContext& context)
      : SeriesObserver(params, context, params.string("file"), sensor_columns(params, "h", "_m")),
        positions_(params.vector_list("positions")) {
    const std::size_t expected = context.dimension == 2 ? 1 : 2;
    for (std::size_t k = 0; k < positions_.size(); ++k)
      if (positions_[k].size() != expected)
        throw InputError("/positions/" + std::to_string(k),
                         "has " + std::to_string(positions_[k].size()) + " components in a " +
                             std::to_string(context.dimension) + "D scene",
                         context.dimension == 2 ? "give each gauge as [x]" : "give each gauge as [x, z]");
  }
  bool runs_on_ranks() const override { return true; }
  void start(const Simulation& simulation) override {
    if (simulation.decomposition() != nullptr && simulation.decomposition()->axis() == 1)
      throw InputError("/positions", "the ranks' slabs cut the gauges' vertical lines (no gravity across y)",
                       "run this scene on one process");
    SeriesObserver::start(simulation);
  }
  void observe(const Simulation& simulation) override {
    const SceneContext& c = simulation.context();
    const double floor = c.domain_lo[1], step = c.spacing / 8;
    std::vector<double> row{simulation.time()};
    for (const auto& position : positions_) {
      double point[3] = {position[0], c.domain_hi[1], position.size() > 1 ? position[1] : 0.0};
      if (!simulation.owns_point(point)) {  // the vertical line lies in one rank's slab
        row.push_back(0.0);
        continue;
      }
      double above = fluid_kernel_sum(simulation, point), elevation = floor;
      for (double y = c.domain_hi[1] - step; y >= floor - 0.5 * step; y -= step) {
        point[1] = y;
        const double here = fluid_kernel_sum(simulation, point);
        if (here >= 0.5) {
          elevation = y + step * (here - 0.5) / (here - above);  // C = 0.5 between y and y + step
          break;
        }
        above = here;
      }
      row.push_back(elevation - floor);
    }
    simulation.reductions().sum(row.data() + 1, row.size() - 1);
    append(row);
  }

 private:
  std::vector<std::vector<double>> positions_;
};

const Registrar<WaveGauge> registrar{
    {"observer",
     "wave_gauge",
     "writes FILE (wave_gauges.csv): free-surface height above the floor along vertical lines",
     "surface at the fluid kernel sum 0.5, as in DualSPHysics' gauges (mass limit 0.5)",
     {observer_interval_param(),
      ParamSpec::vector_list("positions", nullptr, "m", "gauge lines, [x] (2D) or [x, z] (3D) each").must_be_given(),
      ParamSpec::string_list("names", json::array(), "column names, one per gauge (default h1, h2, ...)"),
      ParamSpec::string("file", "wave_gauges.csv", "output file name (several gauge observers need distinct names)")}}};

}  // namespace
}  // namespace sphlab
