#include "sphlab/wall_geometry.hpp"

#include <algorithm>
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

bool inside_any(const std::vector<const Shape*>& solids, const std::array<double, 3>& point) {
  for (const Shape* solid : solids)
    if (solid->contains(point)) return true;
  return false;
}

std::vector<std::array<double, 3>> solid_wall_particles(const SceneContext& c, const std::vector<const Shape*>& solids,
                                                        int layers) {
  std::vector<std::array<double, 3>> points;
  if (solids.empty() || layers <= 0) return points;
  const int D = c.dimension;
  const double dx = c.spacing;
  // Lattice index box: the solids' bounds grown by `layers`, clipped to the domain's lattice.
  std::array<long, 3> first{0, 0, 0}, count{1, 1, 1}, cells{1, 1, 1};
  for (int a = 0; a < D; ++a) {
    cells[a] = static_cast<long>(std::floor((c.domain_hi[a] - c.domain_lo[a]) / dx + 1e-9));
    double lo = INFINITY, hi = -INFINITY;
    for (const Shape* solid : solids) {
      const auto b = solid->bounds();
      lo = std::min(lo, b[0][a]);
      hi = std::max(hi, b[1][a]);
    }
    const long k_lo = std::max(0L, static_cast<long>(std::floor((lo - c.domain_lo[a]) / dx - 0.5)) - layers);
    const long k_hi = std::min(cells[a] - 1, static_cast<long>(std::ceil((hi - c.domain_lo[a]) / dx - 0.5)) + layers);
    first[a] = k_lo;
    count[a] = std::max(0L, k_hi - k_lo + 1);
  }
  auto position = [&](long i, long j, long k) {
    const long index[3] = {i, j, k};
    std::array<double, 3> x{0, 0, 0};
    for (int a = 0; a < D; ++a) x[a] = c.domain_lo[a] + (static_cast<double>(first[a] + index[a]) + 0.5) * dx;
    return x;
  };
  // solid[i, j, k]: the lattice point is inside a solid.
  std::vector<char> solid(static_cast<std::size_t>(count[0] * count[1] * count[2]), 0);
  auto at = [&](long i, long j, long k) { return static_cast<std::size_t>((k * count[1] + j) * count[0] + i); };
  for (long k = 0; k < count[2]; ++k)
    for (long j = 0; j < count[1]; ++j)
      for (long i = 0; i < count[0]; ++i) solid[at(i, j, k)] = inside_any(solids, position(i, j, k));
  // A lattice point is fluid-side when it is in the domain and in no solid; points beyond the
  // index box are fluid-side unless beyond the domain (where tank walls or nothing are).
  auto fluid_side = [&](long i, long j, long k) {
    const long index[3] = {i, j, k};
    for (int a = 0; a < D; ++a) {
      const long global = first[a] + index[a];
      if (global < 0 || global >= cells[a]) return false;
      if (index[a] < 0 || index[a] >= count[a]) return true;
    }
    return solid[at(i, j, k)] == 0;
  };
  for (long k = 0; k < count[2]; ++k)
    for (long j = 0; j < count[1]; ++j)
      for (long i = 0; i < count[0]; ++i) {
        if (!solid[at(i, j, k)]) continue;
        bool skin = false;
        for (int a = 0; a < D && !skin; ++a)
          for (int step = 1; step <= layers && !skin; ++step)
            for (int sign : {-1, 1}) {
              long n[3] = {i, j, k};
              n[a] += sign * step;
              skin |= fluid_side(n[0], n[1], n[2]);
            }
        if (skin) points.push_back(position(i, j, k));
      }
  return points;
}

const std::array<std::string, 3>& ghost_node_names() {
  static const std::array<std::string, 3> names = {"ghost_node_x", "ghost_node_y", "ghost_node_z"};
  return names;
}

std::vector<std::array<double, 3>> ghost_nodes(const SceneContext& c, const std::vector<const Shape*>& solids,
                                               const std::vector<std::array<double, 3>>& wall_positions) {
  std::vector<std::array<double, 3>> nodes;
  nodes.reserve(wall_positions.size());
  for (const auto& x : wall_positions) {
    std::array<double, 3> node = x;
    bool behind_face = false;
    for (const Wall& w : c.walls) {
      const double depth = (x[w.axis] - w.position) * w.outward_normal_sign();
      if (depth > 0) {
        node[w.axis] = 2 * w.position - x[w.axis];
        behind_face = true;
      }
    }
    if (!behind_face)
      for (const Shape* solid : solids)
        if (solid->contains(x)) {
          const auto s = solid->closest_surface_point(x);
          for (int d = 0; d < c.dimension; ++d) node[d] = 2 * s[d] - x[d];
          break;
        }
    nodes.push_back(node);
  }
  return nodes;
}

}  // namespace sphlab
