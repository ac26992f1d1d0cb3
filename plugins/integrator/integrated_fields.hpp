#pragma once
// Raw views of what the integrators in this folder update: x, v, rho and their rates a, drho,
// and the XSPH position correction vcorr when a selected term provides it (eq. 29).
// Fetch again after Simulation::refresh(), which resizes the fields.
#include <array>

#include "sphlab/simulation.hpp"

namespace sphlab {

struct IntegratedFields {
  std::array<double*, 3> x{}, v{}, a{}, vcorr{};
  double* rho = nullptr;
  double* drho = nullptr;
  bool corrected = false;  ///< vcorr present
  std::size_t n = 0;       ///< fluid particles
  int D = 2;

  explicit IntegratedFields(ParticleSet& particles)
      : x(particles.vector_field(ParticleSet::position_names())),
        v(particles.vector_field(ParticleSet::velocity_names())),
        a(particles.vector_field(ParticleSet::acceleration_names())),
        rho(particles.field("rho")),
        drho(particles.field("drho")),
        corrected(particles.has_field(ParticleSet::position_correction_names()[0])),
        n(particles.fluid_count()),
        D(particles.dimension()) {
    if (corrected) vcorr = particles.vector_field(ParticleSet::position_correction_names());
  }
  /// Position velocity w = v + vcorr of particle i along d.
  double w(int d, std::size_t i) const { return v[d][i] + (corrected ? vcorr[d][i] : 0.0); }
};

}  // namespace sphlab
