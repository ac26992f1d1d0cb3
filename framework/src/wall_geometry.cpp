#include "sphlab/wall_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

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

namespace {

using Point = std::array<double, 3>;

/// Whether a point of a solid's surface faces the fluid: strictly inside the domain and in no
/// other solid (a face resting on the tank floor, or on another solid, is buried).
bool wetted(const SceneContext& c, const std::vector<const Shape*>& solids, const Shape* owner, const Point& q) {
  const double tolerance = 1e-9 * c.spacing;
  for (int a = 0; a < c.dimension; ++a)
    if (q[a] <= c.domain_lo[a] + tolerance || q[a] >= c.domain_hi[a] - tolerance) return false;
  for (const Shape* solid : solids)
    if (solid != owner && solid->contains(q)) return false;
  return true;
}

/// Distance from `x` (inside `solid`) to where the ray x + t sign e_axis leaves it, if it does
/// within `reach`: marched in dx/8 steps, then bisected.
std::optional<double> exit_distance(const Shape& solid, const Point& x, int axis, double sign, double reach,
                                    double dx) {
  const double step = dx / 8;
  auto inside_at = [&](double t) {
    Point q = x;
    q[axis] += sign * t;
    return solid.contains(q);
  };
  for (double t = step; t <= reach + step; t += step) {
    if (inside_at(t)) continue;
    double in = t - step, out = t;
    for (int k = 0; k < 50; ++k) (inside_at(0.5 * (in + out)) ? in : out) = 0.5 * (in + out);
    return 0.5 * (in + out);
  }
  return std::nullopt;
}

/// Whether the surface near `crossing` (reached along `axis`) is a face normal to that axis:
/// a point just inside has its nearest surface point straight along the axis.
bool face_normal_to(const Shape& solid, Point crossing, int axis, double sign, double dx) {
  crossing[axis] -= sign * 1e-6 * dx;
  const Point s = solid.closest_surface_point(crossing);
  double norm2 = 0;
  for (int d = 0; d < 3; ++d) norm2 += (s[d] - crossing[d]) * (s[d] - crossing[d]);
  return norm2 > 0 && std::abs(s[axis] - crossing[axis]) > (1 - 1e-6) * std::sqrt(norm2);
}

/// Moves a skin lattice point `x` onto its solid's own wall layers, at depths (m + 1/2) dx
/// below the wetted surface (m < layers; a point deeper than that is dropped), and records its
/// mirror image through that surface (mDBC's ghost node). Faces normal to an axis (boxes, mesh
/// boxes, flat caps) are found along the axes, so that an edge or corner particle lies in the
/// layers of both faces and mirrors through both, as in the tank's corners. Other surfaces
/// (circles, slopes) place it along the normal from its nearest surface point. A point with
/// neither (its nearest surface buried, no wetted face along an axis) keeps its lattice place.
void place_on_surface_layers(const SceneContext& c, const std::vector<const Shape*>& solids, int layers, const Point& x,
                             SolidWalls& walls) {
  const int D = c.dimension;
  const double dx = c.spacing;
  const Shape* owner = nullptr;
  for (const Shape* solid : solids)
    if (solid->contains(x)) {
      owner = solid;
      break;
    }
  const Point s = owner->closest_surface_point(x);
  double depth = 0, largest_component = 0;
  for (int d = 0; d < D; ++d) depth += (x[d] - s[d]) * (x[d] - s[d]);
  depth = std::sqrt(depth);
  for (int d = 0; d < D && depth > 0; ++d)
    largest_component = std::max(largest_component, std::abs(x[d] - s[d]) / depth);
  Point placed = x, mirror = x;
  if (depth > 0 && largest_component < 1 - 1e-9 && wetted(c, solids, owner, s)) {
    const double m = std::floor(depth / dx);
    if (m >= layers) return;
    for (int d = 0; d < D; ++d) {
      const double normal = (x[d] - s[d]) / depth;  // into the solid
      placed[d] = s[d] + normal * (m + 0.5) * dx;
      mirror[d] = s[d] - normal * (m + 0.5) * dx;
    }
    walls.positions.push_back(placed);
    walls.ghost_nodes.push_back(mirror);
    return;
  }
  bool snapped = false, face_found = false;
  for (int a = 0; a < D; ++a) {
    std::optional<double> nearest;
    double toward = 0;  // the sign of the direction of the nearest wetted face along axis a
    for (double sign : {-1.0, 1.0}) {
      const auto t = exit_distance(*owner, x, a, sign, layers * dx, dx);
      if (!t) continue;
      Point crossing = x;
      crossing[a] += sign * *t;
      if (!wetted(c, solids, owner, crossing) || !face_normal_to(*owner, crossing, a, sign, dx)) continue;
      if (!nearest || *t < *nearest) {
        nearest = t;
        toward = sign;
      }
    }
    if (!nearest) continue;
    face_found = true;
    const double m = std::floor(*nearest / dx);
    if (m >= layers) continue;
    const double surface = x[a] + toward * *nearest;
    placed[a] = surface - toward * (m + 0.5) * dx;
    mirror[a] = surface + toward * (m + 0.5) * dx;
    snapped = true;
  }
  if (!snapped && face_found) return;  // deeper than the layers below every face it has
  if (!snapped)
    for (int d = 0; d < D; ++d) mirror[d] = 2 * s[d] - x[d];
  walls.positions.push_back(placed);
  walls.ghost_nodes.push_back(mirror);
}

}  // namespace

SolidWalls solid_wall_particles(const SceneContext& c, const std::vector<const Shape*>& solids, int layers) {
  SolidWalls walls;
  if (solids.empty() || layers <= 0) return walls;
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
    Point x{0, 0, 0};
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
        if (skin) place_on_surface_layers(c, solids, layers, position(i, j, k), walls);
      }
  return walls;
}

const std::array<std::string, 3>& ghost_node_names() {
  static const std::array<std::string, 3> names = {"ghost_node_x", "ghost_node_y", "ghost_node_z"};
  return names;
}

std::vector<std::array<double, 3>> tank_ghost_nodes(const SceneContext& c,
                                                    const std::vector<std::array<double, 3>>& tank_positions) {
  std::vector<std::array<double, 3>> nodes;
  nodes.reserve(tank_positions.size());
  for (const auto& x : tank_positions) {
    std::array<double, 3> node = x;
    for (const Wall& w : c.walls)
      if ((x[w.axis] - w.position) * w.outward_normal_sign() > 0) node[w.axis] = 2 * w.position - x[w.axis];
    nodes.push_back(node);
  }
  return nodes;
}

}  // namespace sphlab
