// Largest fluid speed against time, written to max_speed.csv: a cold observer from an
// external library, on the framework's SeriesObserver base.
#include <algorithm>
#include <cmath>

#include "sphlab/series_observer.hpp"

namespace example {

using namespace sphlab;

class MaxSpeed : public SeriesObserver {
 public:
  MaxSpeed(const Params& params, const SceneContext& context)
      : SeriesObserver(params, context, "max_speed.csv", {"t", "max_speed"}) {}
  void observe(const Simulation& simulation) override {
    const ParticleSet& p = simulation.particles();
    const auto v = p.vector_field(ParticleSet::velocity_names());
    double largest = 0;
    for (std::size_t i = 0; i < p.fluid_count(); ++i) {
      double v2 = 0;
      for (int d = 0; d < p.dimension(); ++d) v2 += v[d][i] * v[d][i];
      largest = std::max(largest, v2);
    }
    append({simulation.time(), std::sqrt(largest)});
  }
};

const Registrar<MaxSpeed> registrar{{"observer",
                                     "example_max_speed",
                                     "writes max_speed.csv: the largest fluid speed",
                                     "sphlab examples/external_plugin",
                                     {observer_interval_param()}}};

}  // namespace example
