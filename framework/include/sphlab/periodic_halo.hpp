#pragma once
// Halo providers: the rebuilt particles that are not the boundary's ghosts, behind one
// interface. Periodic images today; MPI halos (issue 15) are one more provider: migrate()
// moves persistent particles that left through a face it connects, append_halos() adds the
// copies the sweep needs within one support radius.
#include <cstdint>
#include <vector>

#include "sphlab/interfaces.hpp"

namespace sphlab {

class HaloProvider {
 public:
  virtual ~HaloProvider() = default;
  /// Moves the fluid particles that left through a connected face (before the halos exist).
  virtual void migrate(ParticleSet& particles) = 0;
  /// Appends its halo particles after the existing ones (persistent and earlier halos).
  virtual void append_halos(ParticleSet& particles) = 0;
};

/// Periodic axes of the domain: fluid leaving through one face re-enters through the other;
/// images (every field copied, position shifted by the period) of every particle within the
/// support radius of a periodic face, axis by axis, so that corners get images of images.
class PeriodicHalo : public HaloProvider {
 public:
  explicit PeriodicHalo(const SceneContext& context) : context_(context) {}
  void migrate(ParticleSet& particles) override;
  void append_halos(ParticleSet& particles) override;

 private:
  SceneContext context_;
  std::vector<std::uint32_t> sources_;
  std::vector<double> shifts_;
};

}  // namespace sphlab
