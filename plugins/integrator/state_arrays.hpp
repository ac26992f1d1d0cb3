#pragma once
// Saved copies of the integrated state and its rates, shared by the integrators in this folder.
#include <vector>

#include "sphlab/simulation.hpp"

namespace sphlab {

/// x, v, rho of the fluid particles (and their rates) at the start of a step.
struct SavedState {
  std::vector<double> x[3], v[3], rho, a[3], drho, w[3];  ///< w: position rate v + vcorr

  /// Copies the current state and the rates just computed (w = v + position correction).
  void save(const ParticleSet& particles) {
    const std::size_t n = particles.fluid_count();
    const int D = particles.dimension();
    const auto px = particles.vector_field(ParticleSet::position_names());
    const auto pv = particles.vector_field(ParticleSet::velocity_names());
    const auto pa = particles.vector_field(ParticleSet::acceleration_names());
    const bool corrected = particles.has_field(ParticleSet::position_correction_names()[0]);
    std::array<const double*, 3> pc{};
    if (corrected) pc = particles.vector_field(ParticleSet::position_correction_names());
    for (int d = 0; d < D; ++d) {
      x[d].assign(px[d], px[d] + n);
      v[d].assign(pv[d], pv[d] + n);
      a[d].assign(pa[d], pa[d] + n);
      w[d].assign(pv[d], pv[d] + n);
      if (corrected)
        for (std::size_t i = 0; i < n; ++i) w[d][i] += pc[d][i];
    }
    rho.assign(particles.field("rho"), particles.field("rho") + n);
    drho.assign(particles.field("drho"), particles.field("drho") + n);
  }
};

}  // namespace sphlab
