#pragma once
// Structure-of-arrays particle storage. Fluid particles come first, [0, fluid_count());
// ghost/halo copies follow, [fluid_count(), total_count()). Fields are registered by name and
// allocated only when a plugin asks for them.
#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace sphlab {

class ParticleSet {
 public:
  explicit ParticleSet(int dimension);

  int dimension() const { return dimension_; }
  std::size_t fluid_count() const { return fluid_count_; }
  std::size_t ghost_count() const { return total_count_ - fluid_count_; }
  std::size_t total_count() const { return total_count_; }

  /// Sets the number of fluid particles and drops all ghosts.
  void resize_fluid(std::size_t count);
  /// Sets the number of ghosts after the fluid particles (every field follows).
  void resize_ghosts(std::size_t count);

  /// Reorders the fluid particles: new particle k is old particle order[k] (a permutation of
  /// [0, fluid_count())), in every field; drops the ghosts. `scratch` is reused storage.
  void permute_fluid(const std::uint32_t* order, std::vector<double>& scratch);
  /// Copies particles from[m] (any index) into [first, first + from.size()), every field;
  /// the targets must be ghosts, and their ghost_source is that of the copied particle.
  void copy_particles(const std::vector<std::uint32_t>& from, std::size_t first);
  /// Bytes the fields hold.
  std::size_t memory_bytes() const;

  /// Registers a field (idempotent) and returns its data, zero-initialised when new.
  double* add_field(const std::string& name);
  bool has_field(const std::string& name) const { return fields_.count(name) != 0; }
  double* field(const std::string& name);
  const double* field(const std::string& name) const;
  std::vector<std::string> field_names() const;

  /// Component names: "x","y","z"; "vx","vy","vz"; "ax","ay","az".
  static const std::array<std::string, 3>& position_names();
  static const std::array<std::string, 3>& velocity_names();
  static const std::array<std::string, 3>& acceleration_names();
  /// Velocity corrections that enter the position update only (XSPH, eq. 29): present when a
  /// selected position-correction term adds them.
  static const std::array<std::string, 3>& position_correction_names();
  /// Pointers to the dimension() components of a vector field (unused ones null).
  std::array<double*, 3> vector_field(const std::array<std::string, 3>& names);
  std::array<const double*, 3> vector_field(const std::array<std::string, 3>& names) const;

  /// For each ghost (index - fluid_count()), the fluid particle it copies.
  std::vector<std::size_t>& ghost_source() { return ghost_source_; }
  const std::vector<std::size_t>& ghost_source() const { return ghost_source_; }

 private:
  int dimension_;
  std::size_t fluid_count_ = 0;
  std::size_t total_count_ = 0;
  std::map<std::string, std::vector<double>> fields_;
  std::vector<std::size_t> ghost_source_;
};

}  // namespace sphlab
