#include "sphlab/initial_conditions.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sphlab/wall_geometry.hpp"

namespace sphlab {

namespace {

/// The fields an initial condition writes.
struct PlacedFields {
  std::array<double*, 3> x, v;
  double *rho, *mass, *id;
};

PlacedFields placed_fields(ParticleSet& p) {
  return {p.vector_field(ParticleSet::position_names()), p.vector_field(ParticleSet::velocity_names()), p.field("rho"),
          p.field("mass"), p.field("id")};
}

}  // namespace

std::vector<std::size_t> place_fluid_blocks(ParticleSet& p, const std::vector<FluidBlock>& blocks,
                                            const SceneContext& c, const EquationOfState& eos) {
  std::vector<std::size_t> ends;
  const int D = c.dimension;
  auto [x, v, rho, mass, id] = placed_fields(p);
  std::size_t i = 0;
  const double dx = c.spacing;
  const double g = c.gravity_magnitude();
  for (const FluidBlock& box : blocks) {
    std::array<std::size_t, 3> n{1, 1, 1};
    for (int d = 0; d < D; ++d) n[d] = static_cast<std::size_t>(std::llround((box.hi[d] - box.lo[d]) / dx));
    const bool hydrostatic = box.hydrostatic;
    const bool taylor_green = box.taylor_green_amplitude.has_value();
    const double amplitude = box.taylor_green_amplitude.value_or(0.0);
    const double wavenumber = 2 * M_PI / (c.domain_hi[0] - c.domain_lo[0]);
    for (std::size_t k = 0; k < n[2]; ++k)
      for (std::size_t jy = 0; jy < n[1]; ++jy)
        for (std::size_t ix = 0; ix < n[0]; ++ix, ++i) {
          const std::size_t index[3] = {ix, jy, k};
          for (int d = 0; d < D; ++d) {
            x[d][i] = box.lo[d] + (static_cast<double>(index[d]) + 0.5) * dx;
            v[d][i] = box.velocity[d];
          }
          mass[i] = c.particle_mass;
          id[i] = static_cast<double>(i);
          // Hydrostatic start: p = rho0 g (top - y), rho from the inverse EOS (y is vertical).
          rho[i] = hydrostatic ? eos.density(eos.pressure(c.rho0) + c.rho0 * g * (box.hi[1] - x[1][i])) : c.rho0;
          if (taylor_green) {
            const double kx = wavenumber * (x[0][i] - c.domain_lo[0]), ky = wavenumber * (x[1][i] - c.domain_lo[1]);
            v[0][i] = amplitude * std::sin(kx) * std::cos(ky);
            v[1][i] = -amplitude * std::cos(kx) * std::sin(ky);
            const double p_tg = c.rho0 * amplitude * amplitude * (std::cos(2 * kx) + std::cos(2 * ky)) / 4;
            rho[i] = eos.density(eos.pressure(c.rho0) + p_tg);
          }
        }
    ends.push_back(i);
  }
  return ends;
}

void exclude_fluid(ParticleSet& p, const std::vector<std::size_t>& block_ends, const std::vector<const Shape*>& regions,
                   const std::vector<const Shape*>& solids) {
  const bool any_region = std::any_of(regions.begin(), regions.end(), [](const Shape* r) { return r != nullptr; });
  if (!any_region && solids.empty()) return;
  const auto x = p.vector_field(ParticleSet::position_names());
  std::vector<std::uint8_t> excluded(p.persistent_count(), 0);
  std::size_t block = 0;
  for (std::size_t i = 0; i < p.fluid_count(); ++i) {
    while (i >= block_ends[block]) ++block;
    const std::array<double, 3> point{x[0][i], x[1][i], p.dimension() == 3 ? x[2][i] : 0.0};
    excluded[i] = (regions[block] != nullptr && !regions[block]->contains(point)) || inside_any(solids, point);
  }
  p.remove_persistent(excluded);
  double* id = p.field("id");
  for (std::size_t i = 0; i < p.fluid_count(); ++i) id[i] = static_cast<double>(i);
}

void place_wall_particles(ParticleSet& p, const std::vector<std::array<double, 3>>& positions, bool hydrostatic,
                          const std::vector<FluidBlock>& blocks, const SceneContext& c, const EquationOfState& eos) {
  const int D = c.dimension;
  auto [x, v, rho, mass, id] = placed_fields(p);
  const std::size_t first = p.first(Kind::wall);
  const double g = c.gravity_magnitude();
  for (std::size_t k = 0; k < positions.size(); ++k) {
    const std::size_t i = first + k;
    for (int d = 0; d < D; ++d) {
      x[d][i] = positions[k][d];
      v[d][i] = 0.0;
    }
    mass[i] = c.particle_mass;
    id[i] = static_cast<double>(i);
    rho[i] = c.rho0;
    if (!hydrostatic) continue;
    double top = -std::numeric_limits<double>::infinity();
    for (const FluidBlock& box : blocks) {
      bool beside = true;  // within the support of the block's extent along the horizontal axes
      for (int d = 0; d < D; ++d)
        if (d != 1)
          beside &= positions[k][d] > box.lo[d] - c.support_radius && positions[k][d] < box.hi[d] + c.support_radius;
      if (beside) top = std::max(top, box.hi[1]);
    }
    if (top > positions[k][1]) rho[i] = eos.density(eos.pressure(c.rho0) + c.rho0 * g * (top - positions[k][1]));
  }
}

}  // namespace sphlab
