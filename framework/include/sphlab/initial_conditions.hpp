#pragma once
// Initial particle state: the fluid blocks of the scene on their lattices (uniform density,
// hydrostatic start, Taylor-Green field) and the wall particles a boundary model asks for.
#include "sphlab/scene.hpp"

namespace sphlab {

/// Fills the fluid range of `particles` (already sized to context.fluid_count) from the
/// scene's fluid blocks: positions, velocities, mass, density and id. Returns the end of
/// each block's range.
std::vector<std::size_t> place_fluid_blocks(ParticleSet& particles, const std::vector<FluidBlock>& blocks,
                                            const SceneContext& context, const EquationOfState& eos);

/// Removes the fluid particles outside their block's region (regions[b], null: the whole
/// block) or inside any of the solids, and renumbers the ids of the rest.
void exclude_fluid(ParticleSet& particles, const std::vector<std::size_t>& block_ends,
                   const std::vector<const Shape*>& regions, const std::vector<const Shape*>& solids);

/// Fills the wall range [first(wall), persistent_count()) at `positions`: mass rho0 dx^D,
/// zero velocity, ids after the fluid's; density rho0, or with `hydrostatic` the hydrostatic
/// density of the fluid column above (p = rho0 g (top - y) for walls under or beside a fluid
/// block, within the kernel support of its horizontal extent; rho0 elsewhere).
void place_wall_particles(ParticleSet& particles, const std::vector<std::array<double, 3>>& positions, bool hydrostatic,
                          const std::vector<FluidBlock>& blocks, const SceneContext& context,
                          const EquationOfState& eos);

}  // namespace sphlab
