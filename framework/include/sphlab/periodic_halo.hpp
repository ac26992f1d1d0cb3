#pragma once
// Halo providers: the rebuilt particles that are not the boundary's ghosts, behind one
// interface: periodic images here, other ranks' particles in slab_decomposition.hpp.
// migrate() moves persistent particles that left through a face it connects (in place, at
// every refresh), redistribute() hands particles to other processes (between steps only),
// append_halos() adds the copies the sweep needs within one support radius, and
// update_halo_fields() refreshes copies whose values live elsewhere after a sweep stage.
#include <cstdint>
#include <string>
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
  /// Between steps (the particle counts may change): persistent particles to other processes.
  virtual void redistribute(ParticleSet& particles) { (void)particles; }
  /// After a sweep stage wrote `fields` on the persistent particles and the local halos
  /// copied them: the same for halos whose source is not local (no-op for local copies).
  virtual void update_halo_fields(ParticleSet& particles, const std::vector<std::string>& fields) {
    (void)particles, (void)fields;
  }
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
