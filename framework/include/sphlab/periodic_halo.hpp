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

  /// Marks an image of a particle that is no persistent one moved (a ghost's, a remote halo's).
  static constexpr std::uint32_t kNotMoved = UINT32_MAX;
  /// The first row of the last append_halos()'s images.
  std::size_t first_image() const { return first_image_; }
  /// For each of those images, in order: the persistent particle it is, moved by whole
  /// periods (an image of it or of its image), or kNotMoved.
  const std::vector<std::uint32_t>& moved_sources() const { return moved_sources_; }
  /// For each of those images: its shift, sum_a k_a 3^a with k_a periods along axis a (-1, 0
  /// or 1), so that the opposite shift is the negated code.
  const std::vector<std::int8_t>& shift_codes() const { return shift_codes_; }

 private:
  SceneContext context_;
  std::vector<std::uint32_t> sources_;
  std::vector<double> shifts_;
  std::size_t first_image_ = 0;
  std::vector<std::uint32_t> moved_sources_;
  std::vector<std::int8_t> shift_codes_;
};

}  // namespace sphlab
