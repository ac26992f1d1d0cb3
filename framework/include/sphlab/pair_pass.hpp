#pragma once
// Shared plumbing of pair-term passes: raw pointers fetched once per pass and a parallel
// gather loop over the fluid particles (each i sums its own neighbours in a fixed order, so
// results do not depend on the thread count).
#include <array>
#include <cstddef>
#include <cstdint>

#include "sphlab/dimension.hpp"
#include "sphlab/simulation.hpp"

namespace sphlab {

/// Raw views of the fields most pair terms read.
struct PairFields {
  std::array<const double*, 3> x{};
  std::array<const double*, 3> v{};
  const double* rho = nullptr;
  const double* p = nullptr;
  const double* mass = nullptr;
  explicit PairFields(const ParticleSet& particles)
      : x(particles.vector_field(ParticleSet::position_names())),
        v(particles.vector_field(ParticleSet::velocity_names())),
        rho(particles.field("rho")),
        p(particles.field("p")),
        mass(particles.field("mass")) {}
};

/// Calls body(i, k_begin, k_end) for every fluid particle i in parallel, with D fixed at
/// compile time: body is a generic lambda taking std::integral_constant<int, D> first.
template <class Body>
void for_each_fluid_particle(const Simulation& simulation, Body&& body) {
  const NeighbourList& list = simulation.neighbours();
  with_dimension(simulation.particles().dimension(), [&](auto dim) {
    const auto n = static_cast<std::ptrdiff_t>(list.owner_count());
#pragma omp parallel for schedule(dynamic, 512)
    for (std::ptrdiff_t i = 0; i < n; ++i) body(dim, static_cast<std::size_t>(i), list.offsets[i], list.offsets[i + 1]);
  });
}

}  // namespace sphlab
