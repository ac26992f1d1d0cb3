// Dam-break surge front and residual column (Martin & Moyce 1952): the front is the largest
// x of fluid particles within `band` spacings of the floor, measured from the left wall; the
// column height is the largest height of fluid particles within `band` spacings of the left
// wall. Also written non-dimensionally with a = width of the first fluid block, H its height:
// T = t sqrt(2 g / a), Z = front / a, tau = t sqrt(g / a), eta = height / H.
#include <algorithm>
#include <cmath>

#include "sphlab/output.hpp"
#include "sphlab/simulation.hpp"

namespace sphlab {
namespace {

class SurgeFront : public Observer {
 public:
  SurgeFront(const Params& params, const SceneContext& context)
      : interval_(observer_interval(params, context)), band_(params.number("band")) {}
  double interval() const override { return interval_; }
  void start(Simulation& simulation) override {
    series_ = CsvSeries(simulation.context().output_dir / "surge_front.csv",
                        {"t", "front", "column_height", "T", "Z", "tau", "eta"});
  }
  void observe(Simulation& simulation) override {
    const SceneContext& c = simulation.context();
    const ParticleSet& p = simulation.particles();
    const double* x = p.field("x");
    const double* y = p.field("y");
    const double floor = c.domain_lo[1], left = c.domain_lo[0];
    const double band = band_ * c.spacing;
    double front = 0, height = 0;
    for (std::size_t i = 0; i < p.fluid_count(); ++i) {
      if (y[i] - floor < band) front = std::max(front, x[i] - left);
      if (x[i] - left < band) height = std::max(height, y[i] - floor);
    }
    const double a = c.fluid_width, g = c.gravity_magnitude(), t = simulation.time();
    series_.append({t, front, height, t * std::sqrt(2 * g / a), front / a, t * std::sqrt(g / a), height / c.fluid_height});
  }

 private:
  double interval_;
  double band_;
  CsvSeries series_;
};

const Registrar<SurgeFront> registrar{{
    "observer", "surge_front", "writes surge_front.csv: front position on the floor and column height at the left wall",
    "Martin & Moyce, Phil. Trans. R. Soc. A 244 (1952) 312; Koshizuka & Oka, Nucl. Sci. Eng. 123 (1996) 421",
    {observer_interval_param(),
     ParamSpec::positive("band", 2.0, "dx", "particles within band spacings of the floor (left wall) count")}}};

}  // namespace
}  // namespace sphlab
