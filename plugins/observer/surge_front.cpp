// Dam-break surge front and residual column (Martin & Moyce 1952). The front is the far end
// of the fluid connected to the left wall along the floor: fluid particles within `band`
// spacings above the floor are binned by x in cells of one spacing, and the front is the end
// of the run of occupied cells that starts at the left wall, bridging gaps up to two kernel
// supports (droplets farther ahead and particles outside the domain do not count). The column height is found the same
// way up the left wall. Both are taken at the particles' outer edge, so Z = 1 at t = 0. Non-dimensional columns, with a
// = width of the first fluid block and H the height of the tallest one: T = t sqrt(2 g / a), Z = front / a, tau = t
// sqrt(g / a), eta = height / H.
#include <algorithm>
#include <cmath>

#include "sphlab/series_observer.hpp"

namespace sphlab {
namespace {

class SurgeFront : public SeriesObserver {
 public:
  SurgeFront(const Params& params, const SceneContext& context)
      : SeriesObserver(params, context, "surge_front.csv",
                       {"t [s]", "front [m]", "column_height [m]", "T [-]", "Z [-]", "tau [-]", "eta [-]"}),
        band_(params.number("band")) {}
  bool runs_on_ranks() const override { return true; }
  void observe(const Simulation& simulation) override {
    const SceneContext& c = simulation.context();
    const ParticleSet& p = simulation.particles();
    const double* x = p.field("x");
    const double* y = p.field("y");
    const double dx = c.spacing, band = band_ * dx;
    const double floor = c.domain_lo[1], left = c.domain_lo[0];
    along_floor_.assign(static_cast<std::size_t>(std::ceil((c.domain_hi[0] - left) / dx)) + 1, 0);
    up_wall_.assign(static_cast<std::size_t>(std::ceil((c.domain_hi[1] - floor) / dx)) + 1, 0);
    for (std::size_t i = 0; i < p.fluid_count(); ++i) {
      const double u = x[i] - left, w = y[i] - floor;
      if (!(u >= 0 && w >= 0 && x[i] <= c.domain_hi[0] && y[i] <= c.domain_hi[1])) continue;
      if (w < band) along_floor_[static_cast<std::size_t>(u / dx)] = 1;
      if (u < band) up_wall_[static_cast<std::size_t>(w / dx)] = 1;
    }
    // Over several ranks: cells occupied on any rank.
    occupancy_.assign(along_floor_.begin(), along_floor_.end());
    occupancy_.insert(occupancy_.end(), up_wall_.begin(), up_wall_.end());
    simulation.reductions().max(occupancy_.data(), occupancy_.size());
    for (std::size_t k = 0; k < along_floor_.size(); ++k) along_floor_[k] = occupancy_[k] > 0;
    for (std::size_t k = 0; k < up_wall_.size(); ++k) up_wall_[k] = occupancy_[along_floor_.size() + k] > 0;
    const auto gap = static_cast<std::size_t>(std::ceil(2 * c.support_radius / dx));
    const double front = connected_extent(along_floor_, gap) * dx, height = connected_extent(up_wall_, gap) * dx;
    const double a = c.fluid_width, g = c.gravity_magnitude(), t = simulation.time();
    append({t, front, height, t * std::sqrt(2 * g / a), front / a, t * std::sqrt(g / a), height / c.fluid_height});
  }

 private:
  /// End of the run of occupied cells from cell 0, bridging at most `gap` empty cells.
  static double connected_extent(const std::vector<char>& occupied, std::size_t gap) {
    std::size_t end = 0;
    for (std::size_t k = 0; k < occupied.size() && k <= end + gap; ++k)
      if (occupied[k]) end = k + 1;
    return static_cast<double>(end);
  }

  double band_;
  std::vector<char> along_floor_, up_wall_;  // occupancy per cell, reused
  std::vector<double> occupancy_;            // both, for the reduction over ranks
};

const Registrar<SurgeFront> registrar{
    {"observer",
     "surge_front",
     "writes surge_front.csv: front position on the floor and column height at the left wall",
     "Martin & Moyce, Phil. Trans. R. Soc. A 244 (1952) 312; Koshizuka & Oka, Nucl. Sci. Eng. 123 (1996) 421",
     {observer_interval_param(),
      ParamSpec::positive("band", 6.0, "dx", "particles within band spacings of the floor (left wall) count")}}};

}  // namespace
}  // namespace sphlab
