#include "sphlab/wall_geometry.hpp"

#include <cmath>

namespace sphlab {

namespace {

/// Lattice coordinates along one axis, each with whether it lies inside the domain.
struct AxisLattice {
  std::vector<double> position;
  std::vector<bool> inside;
};

AxisLattice axis_lattice(const SceneContext& c, int axis, int layers) {
  const double lo = c.domain_lo[axis], hi = c.domain_hi[axis], dx = c.spacing;
  bool wall_lo = false, wall_hi = false;
  for (const Wall& w : c.walls)
    if (w.axis == axis) (w.side == 0 ? wall_lo : wall_hi) = true;
  AxisLattice lattice;
  auto add = [&](double x, bool in) {
    lattice.position.push_back(x);
    lattice.inside.push_back(in);
  };
  if (wall_lo)
    for (int m = layers - 1; m >= 0; --m) add(lo - (m + 0.5) * dx, false);
  const auto inside_count = static_cast<long>(std::floor((hi - lo) / dx + 1e-9));
  for (long k = 0; k < inside_count; ++k) add(lo + (static_cast<double>(k) + 0.5) * dx, true);
  if (wall_hi)
    for (int m = 0; m < layers; ++m) add(hi + (m + 0.5) * dx, false);
  return lattice;
}

}  // namespace

std::vector<std::array<double, 3>> tank_wall_particles(const SceneContext& c, int layers) {
  std::vector<std::array<double, 3>> points;
  if (layers <= 0 || c.walls.empty()) return points;
  std::array<AxisLattice, 3> axes;
  for (int a = 0; a < c.dimension; ++a) axes[a] = axis_lattice(c, a, layers);
  if (c.dimension == 2) axes[2] = {{0.0}, {true}};
  for (std::size_t k = 0; k < axes[2].position.size(); ++k)
    for (std::size_t j = 0; j < axes[1].position.size(); ++j)
      for (std::size_t i = 0; i < axes[0].position.size(); ++i) {
        // A wall particle lies behind some wall face: outside the domain along some axis
        // (the lattice extends beyond the domain only on walled sides).
        if (axes[0].inside[i] && axes[1].inside[j] && axes[2].inside[k]) continue;
        points.push_back({axes[0].position[i], axes[1].position[j], axes[2].position[k]});
      }
  return points;
}

}  // namespace sphlab
