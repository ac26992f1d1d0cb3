#pragma once
// Structure-of-arrays particle storage in kinds. Persistent kinds come first, each a
// contiguous range in this order: fluid [0, fluid_count()), wall [fluid_count(),
// persistent_count()). Rebuilt halo particles (mirror ghosts, periodic images, later MPI
// halos) follow, [persistent_count(), total_count()), and are rebuilt whenever positions
// change. Every particle carries a role (kind()): the kind it acts as in pair terms; a halo
// copy takes its source's role unless its provider sets another (mirror ghosts act as wall).
// Fields are registered by name and allocated only when a plugin asks for them.
#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <new>
#include <string>
#include <vector>

namespace sphlab {

/// The persistent particle kinds, in storage order.
enum class Kind : std::uint8_t { fluid = 0, wall = 1 };
inline constexpr int kPersistentKinds = 2;
const char* kind_name(Kind kind);

/// Bytes of a cache line: what data written by different threads must not share
/// (alignas(kCacheLineBytes) for per-thread structs, CacheLineAllocator for arrays).
inline constexpr std::size_t kCacheLineBytes = 64;

/// Allocates on cache-line boundaries: a field's rows split into blocks of whole cache lines
/// (8 doubles), so threads that write neighbouring blocks of rows never share a line.
template <class T>
struct CacheLineAllocator {
  using value_type = T;
  static constexpr std::align_val_t kAlignment{kCacheLineBytes};
  CacheLineAllocator() = default;
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kAlignment)); }
  void deallocate(T* p, std::size_t) { ::operator delete(p, kAlignment); }
  template <class U>
  bool operator==(const CacheLineAllocator<U>&) const {
    return true;
  }
};

class ParticleSet {
 public:
  explicit ParticleSet(int dimension);

  int dimension() const { return dimension_; }
  std::size_t count(Kind kind) const { return counts_[static_cast<int>(kind)]; }
  /// First index of a persistent kind's range.
  std::size_t first(Kind kind) const { return kind == Kind::fluid ? 0 : counts_[0]; }
  std::size_t fluid_count() const { return counts_[0]; }
  std::size_t wall_count() const { return counts_[1]; }
  std::size_t persistent_count() const { return counts_[0] + counts_[1]; }
  std::size_t halo_count() const { return total_count_ - persistent_count(); }
  std::size_t total_count() const { return total_count_; }

  /// Sets the number of fluid and wall particles (fields keep their values where the index
  /// stays valid) and drops all halos.
  void resize_persistent(std::size_t fluid, std::size_t wall = 0);
  /// Sets the number of halo particles after the persistent ones (every field follows);
  /// halos that stay keep their roles, new ones have role fluid until their provider sets it.
  void resize_halos(std::size_t count);

  /// Reorders the persistent particles: new particle k is old particle order[k], in every
  /// field. `order` must map each kind's range onto itself. The halos stay, their sources
  /// renumbered, so that the providers refill rows already sized instead of zero-filling every
  /// field of them again; their values are those of before until the next refresh rebuilds
  /// them.
  void permute_persistent(const std::uint32_t* order, std::vector<double>& scratch);
  /// Removes the persistent particles with remove[i] != 0 (i < persistent_count()), keeping
  /// the order of the others; drops the halos. Returns how many fluid particles went.
  std::size_t remove_persistent(const std::vector<std::uint8_t>& remove);
  /// Copies particles from[m] (any index) into [first, first + from.size()), every field and
  /// the role; the targets must be halos, and their halo_source is that of the copied particle.
  void copy_particles(const std::vector<std::uint32_t>& from, std::size_t first);
  /// Records of particles for another process: per particle its role, then every field in
  /// field_names() order (record_size() values), appended to `out`.
  void append_records(const std::vector<std::uint32_t>& indices, std::vector<double>& out) const;
  std::size_t record_size() const { return 1 + fields_.size(); }
  /// Replaces the persistent particles with those of `lists` (append_records() output of a set
  /// with the same fields), fluid then wall, each in list order; drops the halos.
  void assign_persistent_records(const std::vector<const std::vector<double>*>& lists);
  /// Bytes the fields hold.
  std::size_t memory_bytes() const;

  /// Registers a field (idempotent) and returns its data, zero-initialised when new.
  double* add_field(const std::string& name);
  bool has_field(const std::string& name) const { return fields_.count(name) != 0; }
  double* field(const std::string& name);
  const double* field(const std::string& name) const;
  std::vector<std::string> field_names() const;

  /// Role of every particle (values of Kind), total_count() entries.
  std::uint8_t* kind() { return kind_.data(); }
  const std::uint8_t* kind() const { return kind_.data(); }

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

  /// Per-particle vectors and D x D matrices, stored as scalar fields NAME_x, NAME_y (, NAME_z)
  /// and NAME_xx, NAME_xy, ... (row-major), so that reordering, halos, checkpoints and output
  /// handle them like any field. Components beyond the dimension are null.
  static std::array<std::string, 3> vector_component_names(const std::string& name);
  static std::array<std::string, 9> matrix_component_names(const std::string& name);
  std::array<double*, 3> add_vector_field(const std::string& name);
  std::array<double*, 9> add_matrix_field(const std::string& name);
  std::array<double*, 9> matrix_field(const std::string& name);
  std::array<const double*, 9> matrix_field(const std::string& name) const;

  /// The stored fields of `name`: the field itself, or the components of a vector or matrix
  /// field of that name (empty when none is registered).
  std::vector<std::string> stored_fields(const std::string& name) const;
  /// Sets every halo's value of a field to its source's (halo_source): for values computed on
  /// the persistent particles after the halos were built. Copies, never mirrors.
  void copy_to_halos(const std::string& field);

  /// For each halo (index - persistent_count()), the persistent particle it copies, or
  /// kRemoteSource for a copy of another rank's particle.
  std::vector<std::size_t>& halo_source() { return halo_source_; }
  const std::vector<std::size_t>& halo_source() const { return halo_source_; }
  static constexpr std::size_t kRemoteSource = static_cast<std::size_t>(-1);

  /// Appends `count` halos that copy other ranks' particles (their fields and roles set by
  /// the caller, their order keys in remote_order_keys()); returns the index of the first.
  std::size_t append_remote_halos(std::size_t count);
  /// Order keys of the halos (index - persistent_count()), set for remote halos only.
  std::vector<double>& remote_order_keys() { return remote_keys_; }
  /// The keys that order particles within a cell of the neighbour search (total_count()
  /// entries), so that the neighbour order depends neither on where a particle is stored nor
  /// on which rank: 2 id for a persistent particle, 2 id + 1 for a halo (id of the particle it
  /// copies); a remote halo carries its key. Needs the "id" field.
  void order_keys(std::vector<double>& keys) const;

 private:
  /// Resizes every field and the roles to `count` entries (growing with slack).
  void resize_storage(std::size_t count);
  /// Sets the roles of the persistent ranges from the counts.
  void reset_persistent_roles();

  int dimension_;
  std::array<std::size_t, kPersistentKinds> counts_{0, 0};
  std::size_t total_count_ = 0;
  std::map<std::string, std::vector<double, CacheLineAllocator<double>>> fields_;
  std::vector<std::uint8_t> kind_;
  std::vector<std::size_t> halo_source_;
  std::vector<double> remote_keys_;
  std::vector<std::uint32_t> new_index_;  ///< permute_persistent's inverse of its order
};

/// Calls row(i) for every particle i of `particles` in a parallel region of its own, the
/// persistent particles and then the halos each split over the team as a static loop: the
/// split of the engine's loops over particles, so that a thread reads the rows it wrote (a row
/// another core wrote last costs a transfer between the cores' caches). Not from inside a
/// parallel region (every thread would run every row). row must touch row i only.
template <class Row>
void for_each_row_in_parallel(const ParticleSet& particles, Row&& row) {
  const auto persistent = static_cast<std::ptrdiff_t>(particles.persistent_count());
  const auto total = static_cast<std::ptrdiff_t>(particles.total_count());
#pragma omp parallel
  {
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t i = 0; i < persistent; ++i) row(static_cast<std::size_t>(i));
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t i = persistent; i < total; ++i) row(static_cast<std::size_t>(i));
  }
}

}  // namespace sphlab
