#pragma once
// Wall particles for the solid faces of the domain box (the tank): `layers` layers of
// spacing dx behind each wall face listed in domain.walls, corners included, on the lattice
// of the fluid (positions lo + (k + 1/2) dx along each axis, mirrored from the max face when
// the domain length is not a multiple of dx), so that the last wall layer sits dx from the
// first fluid row, as in DualSPHysics' boundary particles.
#include <array>
#include <string>
#include <vector>

#include "sphlab/interfaces.hpp"

namespace sphlab {

std::vector<std::array<double, 3>> tank_wall_particles(const SceneContext& context, int layers);

/// Whether `point` lies inside any of the solids.
bool inside_any(const std::vector<const Shape*>& solids, const std::array<double, 3>& point);

/// Wall particles for the scene's solids: the points of the fluid's lattice inside the domain
/// and inside a solid that lie within `layers` lattice steps, along some axis, of a lattice
/// point inside the domain and in no solid (the solid's skin facing the fluid; the core,
/// which no fluid particle can reach, stays empty).
std::vector<std::array<double, 3>> solid_wall_particles(const SceneContext& context,
                                                        const std::vector<const Shape*>& solids, int layers);

/// Each wall particle's mirror image through the wall surface into the fluid (mDBC's ghost
/// node): behind the domain's faces, reflected through each face it lies behind (a corner
/// particle through both, to the diagonal); inside a solid, 2 s - x with s the solid's
/// nearest surface point.
std::vector<std::array<double, 3>> ghost_nodes(const SceneContext& context, const std::vector<const Shape*>& solids,
                                               const std::vector<std::array<double, 3>>& wall_positions);

/// Names of the ghost-node position fields ("ghost_node_x", ...).
const std::array<std::string, 3>& ghost_node_names();

/// Thickness of `layers` wall layers [m].
inline double wall_thickness(const SceneContext& context, int layers) { return layers * context.spacing; }

}  // namespace sphlab
