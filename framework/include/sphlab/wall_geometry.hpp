#pragma once
// Wall particles for the solid faces of the domain box (the tank): `layers` layers of
// spacing dx behind each wall face listed in domain.walls, corners included, on the lattice
// of the fluid (positions lo + (k + 1/2) dx along each axis, mirrored from the max face when
// the domain length is not a multiple of dx), so that the last wall layer sits dx from the
// first fluid row, as in DualSPHysics' boundary particles.
#include <array>
#include <vector>

#include "sphlab/interfaces.hpp"

namespace sphlab {

std::vector<std::array<double, 3>> tank_wall_particles(const SceneContext& context, int layers);

/// Thickness of `layers` wall layers [m].
inline double wall_thickness(const SceneContext& context, int layers) { return layers * context.spacing; }

}  // namespace sphlab
