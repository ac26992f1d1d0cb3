// Mean fluid density against time (paper Fig. 7): mean, min, max and (mean - rho0) / rho0.
#include <algorithm>
#include <limits>

#include "sphlab/series_observer.hpp"

namespace sphlab {
namespace {

class MeanDensity : public SeriesObserver {
 public:
  MeanDensity(const Params& params, const SceneContext& context)
      : SeriesObserver(
            params, context, "mean_density.csv",
            {"t [s]", "mean_rho [kg/m^3]", "min_rho [kg/m^3]", "max_rho [kg/m^3]", "relative_deviation [-]"}) {}
  bool runs_on_ranks() const override { return true; }
  void observe(const Simulation& simulation) override {
    const ParticleSet& p = simulation.particles();
    const double* rho = p.field("rho");
    const std::size_t n = p.fluid_count();
    double sum = 0, lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t i = 0; i < n; ++i) {
      sum += rho[i];
      lo = std::min(lo, rho[i]);
      hi = std::max(hi, rho[i]);
    }
    const Reductions& global = simulation.reductions();
    const auto totals = global.sum(std::array<double, 2>{sum, static_cast<double>(n)});
    lo = global.min(lo);
    hi = global.max(hi);
    const double mean = totals[0] / totals[1];
    append({simulation.time(), mean, lo, hi, mean / simulation.context().rho0 - 1.0});
  }
};

const Registrar<MeanDensity> registrar{{"observer",
                                        "mean_density",
                                        "writes mean_density.csv: mean, min, max fluid density and mean/rho0 - 1",
                                        "Zheng & Duan (2010) Fig. 7",
                                        {observer_interval_param()}}};

}  // namespace
}  // namespace sphlab
