#pragma once
// Shared plumbing of pair terms: raw pointers of the fields most terms read, fetched once per
// sweep in prepare(), and the dimension dispatch of a block.
#include <array>
#include <cstddef>
#include <cstdint>

#include "sphlab/dimension.hpp"
#include "sphlab/simulation.hpp"

namespace sphlab {

/// Raw views of the fields most pair terms read; volume = m / rho (refreshed by the solver).
struct PairFields {
  std::array<const double*, 3> x{};
  std::array<const double*, 3> v{};
  const double* rho = nullptr;
  const double* mass = nullptr;
  const double* volume = nullptr;
  PairFields() = default;
  explicit PairFields(const ParticleSet& particles)
      : x(particles.vector_field(ParticleSet::position_names())),
        v(particles.vector_field(ParticleSet::velocity_names())),
        rho(particles.field("rho")),
        mass(particles.field("mass")),
        volume(particles.field("volume")) {}
};

/// Calls body(dim, i, k_begin, k_end) for every particle i of the block, with dim =
/// std::integral_constant<int, D>: body is a generic lambda, D fixed at compile time.
template <class Body>
void for_each_particle(const PairBlock& block, Body&& body) {
  with_dimension(block.dimension, [&](auto dim) {
    for (std::size_t i = block.first; i < block.last; ++i) body(dim, i, block.begin(i), block.end(i));
  });
}

}  // namespace sphlab
