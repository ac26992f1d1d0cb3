// The paper's wall pressure force (Fig. 9): F(t) = integral of P dl over the wall (2D, N/m;
// 3D: over the face, N), P interpolated from the fluid next to the wall. It is not the force
// the boundary model applies (body_force, boundary_force): with repulsive walls it reads
// 0.3-0.5x that force in the first impact, so compare experiments with body_force. P is interpolated at evenly spaced
// points on the wall by a Shepard sum over fluid and ghost particles, P(x) = sum_j V_j P_j W / sum_j V_j W; a point
// whose kernel sum sum_j V_j W is below wet_threshold is dry (P = 0).

#include <algorithm>
#include <cmath>

#include "sphlab/series_observer.hpp"

namespace sphlab {
namespace {

class WallPressureIntegral : public SeriesObserver {
 public:
  WallPressureIntegral(const Params& params, const SceneContext& context)
      : SeriesObserver(params, context, "wall_force_" + params.string("wall") + ".csv",
                       {"t [s]", context.dimension == 2 ? "force [N/m]" : "force [N]", "peak_pressure [Pa]",
                        "wetted_fraction [-]"}),
        wall_name_(params.string("wall")),
        points_(params.integer("points")),
        wet_threshold_(params.number("wet_threshold")) {
    const Wall* wall = context.wall(wall_name_);
    if (wall == nullptr) {
      std::vector<std::string> names;
      for (const auto& w : context.walls) names.push_back(w.name);
      throw InputError("/wall", "'" + wall_name_ + "' is not a wall of this scene (walls: " + join(names) + ")",
                       "name one of /domain/walls");
    }
    wall_ = *wall;
  }
  bool runs_on_ranks() const override { return true; }
  void observe(const Simulation& simulation) override {
    const SceneContext& c = simulation.context();
    const ParticleSet& p = simulation.particles();
    const int D = c.dimension;
    const auto x = p.vector_field(ParticleSet::position_names());
    const double* pressure = p.field("p");
    const double* rho = p.field("rho");
    const double* mass = p.field("mass");
    const double r_max = c.support_radius;
    const Kernel& kernel = simulation.kernel();
    // Tangential axes and the area (length) each sample point stands for.
    std::vector<int> tangents;
    for (int a = 0; a < D; ++a)
      if (a != wall_.axis) tangents.push_back(a);
    const std::size_t samples = D == 2 ? points_ : static_cast<std::size_t>(points_) * points_;
    double patch = 1.0;
    for (int a : tangents) patch *= (c.domain_hi[a] - c.domain_lo[a]) / points_;
    double force = 0, peak = 0;
    std::size_t wet = 0;
    for (std::size_t s = 0; s < samples; ++s) {
      double point[3] = {0, 0, 0};
      point[wall_.axis] = wall_.position;
      std::size_t rest = s;
      for (int a : tangents) {
        const std::size_t k = rest % points_;
        rest /= points_;
        point[a] = c.domain_lo[a] + (static_cast<double>(k) + 0.5) * (c.domain_hi[a] - c.domain_lo[a]) / points_;
      }
      if (!simulation.owns_point(point)) continue;
      double weight = 0, weighted_pressure = 0;
      simulation.grid().for_each_candidate(point, [&](std::uint32_t j) {
        double r2 = 0;
        for (int d = 0; d < D; ++d) r2 += (point[d] - x[d][j]) * (point[d] - x[d][j]);
        if (r2 >= r_max * r_max) return;
        const double vw = mass[j] / rho[j] * kernel.value(std::sqrt(r2));
        weight += vw;
        weighted_pressure += vw * pressure[j];
      });
      if (weight < wet_threshold_) continue;
      const double value = weighted_pressure / weight;
      ++wet;
      force += value * patch;
      peak = std::max(peak, value);
    }
    const auto totals = simulation.reductions().sum(std::array<double, 2>{force, static_cast<double>(wet)});
    append({simulation.time(), totals[0], simulation.reductions().max(peak), totals[1] / samples});
  }

 private:
  std::string wall_name_;
  int points_;
  double wet_threshold_;
  Wall wall_;
};

const Registrar<WallPressureIntegral> registrar{
    {"observer",
     "wall_pressure_integral",
     "writes wall_force_WALL.csv: the integral of the fluid pressure interpolated on a wall (the paper's wall "
     "force; not the boundary's force on the fluid, for which see body_force), peak P, wetted fraction",
     "Zheng & Duan (2010) Fig. 9",
     {observer_interval_param(),
      ParamSpec::string("wall", "right", "wall to integrate over (a name from /domain/walls)"),
      ParamSpec::integer("points", 200, 2, 100000, "sample points along each tangential axis of the wall"),
      ParamSpec::number("wet_threshold", 0.5, 0.0, 1.0, "-", "kernel sum below which a sample point counts as dry")},
     {"wall_pressure_force"}}};

}  // namespace
}  // namespace sphlab
