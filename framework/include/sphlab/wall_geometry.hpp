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

/// A solid's wall particles and, for each, its mirror image through the solid's surface into
/// the fluid (mDBC's ghost node).
struct SolidWalls {
  std::vector<std::array<double, 3>> positions, ghost_nodes;
};

/// Wall particles for the scene's solids, in `layers` layers at depths (m + 1/2) dx below each
/// solid's own wetted surface (the faces inside the domain and in no other solid), as the
/// tank's layers are below its faces. They start from the skin of the fluid's lattice: the
/// lattice points inside a solid within `layers` lattice steps, along some axis, of a lattice
/// point inside the domain and in no solid (the core, which no fluid can reach, stays empty);
/// each is then moved onto the layers of the faces it lies below (so a surface off the
/// lattice keeps the fluid at the same distance as the tank's faces do).
SolidWalls solid_wall_particles(const SceneContext& context, const std::vector<const Shape*>& solids, int layers);

/// Each tank wall particle's mirror image through the faces of the domain it lies behind (a
/// corner particle through both, to the diagonal): mDBC's ghost nodes.
std::vector<std::array<double, 3>> tank_ghost_nodes(const SceneContext& context,
                                                    const std::vector<std::array<double, 3>>& tank_positions);

/// Names of the ghost-node position fields ("ghost_node_x", ...).
const std::array<std::string, 3>& ghost_node_names();

/// Thickness of `layers` wall layers [m].
inline double wall_thickness(const SceneContext& context, int layers) { return layers * context.spacing; }

}  // namespace sphlab
