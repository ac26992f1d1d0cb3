#include "sphlab/particles.hpp"

#include <algorithm>
#include <stdexcept>

namespace sphlab {

const char* kind_name(Kind kind) { return kind == Kind::fluid ? "fluid" : "wall"; }

ParticleSet::ParticleSet(int dimension) : dimension_(dimension) {
  if (dimension != 2 && dimension != 3) throw std::logic_error("ParticleSet: dimension must be 2 or 3");
}

void ParticleSet::resize_storage(std::size_t count) {
  const std::size_t growth = count > total_count_ ? count - total_count_ : 0;
  auto fit = [&](auto& data) {
    // Room for half as much growth again, not the library's doubling of the whole field.
    if (count > data.capacity()) data.reserve(count + growth / 2 + 64);
    data.resize(count, 0);
  };
  for (auto& [name, data] : fields_) fit(data);
  fit(kind_);
  total_count_ = count;
}

void ParticleSet::reset_persistent_roles() {
  std::fill(kind_.begin(), kind_.begin() + static_cast<std::ptrdiff_t>(counts_[0]), std::uint8_t(Kind::fluid));
  std::fill(kind_.begin() + static_cast<std::ptrdiff_t>(counts_[0]),
            kind_.begin() + static_cast<std::ptrdiff_t>(persistent_count()), std::uint8_t(Kind::wall));
}

void ParticleSet::resize_persistent(std::size_t fluid, std::size_t wall) {
  counts_ = {fluid, wall};
  resize_storage(fluid + wall);
  reset_persistent_roles();
  halo_source_.clear();
}

void ParticleSet::resize_halos(std::size_t count) {
  const std::size_t kept = std::min(total_count_, persistent_count() + count);
  resize_storage(persistent_count() + count);
  std::fill(kind_.begin() + static_cast<std::ptrdiff_t>(kept), kind_.end(), std::uint8_t(Kind::fluid));
  halo_source_.resize(count);
  remote_keys_.resize(count);
}

std::size_t ParticleSet::append_remote_halos(std::size_t count) {
  const std::size_t first = total_count_;
  resize_halos(halo_count() + count);
  std::fill(halo_source_.end() - static_cast<std::ptrdiff_t>(count), halo_source_.end(), kRemoteSource);
  return first;
}

void ParticleSet::order_keys(std::vector<double>& keys) const {
  const double* id = field("id");
  const std::size_t persistent = persistent_count();
  keys.resize(total_count_);
  double* key = keys.data();
  const auto persistent_rows = static_cast<std::ptrdiff_t>(persistent);
  const auto halos = static_cast<std::ptrdiff_t>(halo_count());
#pragma omp parallel  // one region: the two loops write disjoint rows
  {
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t j = 0; j < persistent_rows; ++j) key[j] = 2.0 * id[j];
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t h = 0; h < halos; ++h) {
      const std::size_t source = halo_source_[static_cast<std::size_t>(h)];
      key[persistent_rows + h] =
          source == kRemoteSource ? remote_keys_[static_cast<std::size_t>(h)] : 2.0 * id[source] + 1.0;
    }
  }
}

void ParticleSet::permute_persistent(const std::uint32_t* order, std::vector<double>& scratch) {
  const std::size_t count = persistent_count();
  scratch.resize(count);
  new_index_.resize(count);
  const auto n = static_cast<std::ptrdiff_t>(count);
  const auto halos = static_cast<std::ptrdiff_t>(halo_count());
  double* staged = scratch.data();
  std::uint32_t* new_index = new_index_.data();
  std::size_t* source = halo_source_.data();
  // One region for all fields, one barrier per field: a field is copied back once every
  // thread has gathered from it. Both loops are static over the same range, so each thread
  // copies back the staged rows it gathered itself, and the next field's gather (into the
  // same rows) needs no barrier after the copy.
#pragma omp parallel
  {
    for (auto& entry : fields_) {
      double* values = entry.second.data();
#pragma omp for schedule(static)
      for (std::ptrdiff_t k = 0; k < n; ++k) staged[k] = values[order[k]];
#pragma omp for schedule(static) nowait
      for (std::ptrdiff_t k = 0; k < n; ++k) values[k] = staged[k];
    }
#pragma omp for schedule(static)
    for (std::ptrdiff_t k = 0; k < n; ++k) new_index[order[k]] = static_cast<std::uint32_t>(k);
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t h = 0; h < halos; ++h)
      if (source[h] != kRemoteSource) source[h] = new_index[source[h]];
  }
}

std::size_t ParticleSet::remove_persistent(const std::vector<std::uint8_t>& remove) {
  resize_halos(0);
  const std::size_t count = persistent_count();
  std::array<std::size_t, kPersistentKinds> removed{0, 0};
  for (std::size_t i = 0; i < count; ++i) removed[kind_[i]] += remove[i] != 0;
  if (removed[0] + removed[1] == 0) return 0;
  for (auto& [name, data] : fields_) {
    std::size_t out = 0;
    for (std::size_t i = 0; i < count; ++i)
      if (remove[i] == 0) data[out++] = data[i];
  }
  counts_[0] -= removed[0];
  counts_[1] -= removed[1];
  resize_storage(persistent_count());
  reset_persistent_roles();
  return removed[0];
}

void ParticleSet::copy_particles(const std::vector<std::uint32_t>& from, std::size_t first) {
  const std::size_t persistent = persistent_count();
  if (first < persistent || first + from.size() > total_count_)
    throw std::logic_error("ParticleSet::copy_particles: targets must be existing halos");
  for (auto& [name, data] : fields_)
    for (std::size_t m = 0; m < from.size(); ++m) data[first + m] = data[from[m]];
  for (std::size_t m = 0; m < from.size(); ++m) {
    kind_[first + m] = kind_[from[m]];
    halo_source_[first + m - persistent] = from[m] < persistent ? from[m] : halo_source_[from[m] - persistent];
    if (from[m] >= persistent) remote_keys_[first + m - persistent] = remote_keys_[from[m] - persistent];
  }
}

void ParticleSet::append_records(const std::vector<std::uint32_t>& indices, std::vector<double>& out) const {
  out.reserve(out.size() + indices.size() * record_size());
  for (const std::uint32_t i : indices) {
    out.push_back(kind_[i]);
    for (const auto& entry : fields_) out.push_back(entry.second[i]);
  }
}

void ParticleSet::assign_persistent_records(const std::vector<const std::vector<double>*>& lists) {
  const std::size_t stride = record_size();
  std::size_t counts[kPersistentKinds] = {0, 0};
  for (const auto* list : lists)
    for (std::size_t k = 0; k < list->size(); k += stride) ++counts[static_cast<int>((*list)[k])];
  resize_persistent(counts[0], counts[1]);
  std::size_t next[kPersistentKinds] = {0, counts[0]};
  for (const auto* list : lists)
    for (std::size_t k = 0; k < list->size(); k += stride) {
      const std::size_t i = next[static_cast<int>((*list)[k])]++;
      std::size_t f = k + 1;
      for (auto& entry : fields_) entry.second[i] = (*list)[f++];
    }
}

std::size_t ParticleSet::memory_bytes() const {
  std::size_t bytes =
      halo_source_.capacity() * sizeof(std::size_t) + kind_.capacity() + new_index_.capacity() * sizeof(std::uint32_t);
  for (const auto& entry : fields_) bytes += entry.second.capacity() * sizeof(double);
  return bytes;
}

double* ParticleSet::add_field(const std::string& name) {
  auto& data = fields_[name];
  data.resize(total_count_, 0.0);
  return data.data();
}

double* ParticleSet::field(const std::string& name) {
  auto it = fields_.find(name);
  if (it == fields_.end()) throw std::logic_error("particle field '" + name + "' was never added");
  return it->second.data();
}

const double* ParticleSet::field(const std::string& name) const { return const_cast<ParticleSet*>(this)->field(name); }

std::vector<std::string> ParticleSet::field_names() const {
  std::vector<std::string> names;
  for (const auto& entry : fields_) names.push_back(entry.first);
  return names;
}

const std::array<std::string, 3>& ParticleSet::position_names() {
  static const std::array<std::string, 3> names = {"x", "y", "z"};
  return names;
}
const std::array<std::string, 3>& ParticleSet::velocity_names() {
  static const std::array<std::string, 3> names = {"vx", "vy", "vz"};
  return names;
}
const std::array<std::string, 3>& ParticleSet::acceleration_names() {
  static const std::array<std::string, 3> names = {"ax", "ay", "az"};
  return names;
}

const std::array<std::string, 3>& ParticleSet::position_correction_names() {
  static const std::array<std::string, 3> names = {"vcorr_x", "vcorr_y", "vcorr_z"};
  return names;
}

std::array<double*, 3> ParticleSet::vector_field(const std::array<std::string, 3>& names) {
  std::array<double*, 3> components{nullptr, nullptr, nullptr};
  for (int d = 0; d < dimension_; ++d) components[d] = field(names[d]);
  return components;
}

std::array<const double*, 3> ParticleSet::vector_field(const std::array<std::string, 3>& names) const {
  std::array<const double*, 3> components{nullptr, nullptr, nullptr};
  for (int d = 0; d < dimension_; ++d) components[d] = field(names[d]);
  return components;
}

std::array<std::string, 3> ParticleSet::vector_component_names(const std::string& name) {
  return {name + "_x", name + "_y", name + "_z"};
}

std::array<std::string, 9> ParticleSet::matrix_component_names(const std::string& name) {
  static const char* axes = "xyz";
  std::array<std::string, 9> names;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) names[3 * r + c] = name + "_" + axes[r] + axes[c];
  return names;
}

std::array<double*, 3> ParticleSet::add_vector_field(const std::string& name) {
  const auto names = vector_component_names(name);
  for (int d = 0; d < dimension_; ++d) add_field(names[d]);
  return vector_field(names);
}

std::array<double*, 9> ParticleSet::add_matrix_field(const std::string& name) {
  const auto names = matrix_component_names(name);
  for (int r = 0; r < dimension_; ++r)
    for (int c = 0; c < dimension_; ++c) add_field(names[3 * r + c]);
  return matrix_field(name);
}

std::array<double*, 9> ParticleSet::matrix_field(const std::string& name) {
  const auto names = matrix_component_names(name);
  std::array<double*, 9> components{};
  for (int r = 0; r < dimension_; ++r)
    for (int c = 0; c < dimension_; ++c) components[3 * r + c] = field(names[3 * r + c]);
  return components;
}

std::array<const double*, 9> ParticleSet::matrix_field(const std::string& name) const {
  const auto names = matrix_component_names(name);
  std::array<const double*, 9> components{};
  for (int r = 0; r < dimension_; ++r)
    for (int c = 0; c < dimension_; ++c) components[3 * r + c] = field(names[3 * r + c]);
  return components;
}

std::vector<std::string> ParticleSet::stored_fields(const std::string& name) const {
  if (has_field(name)) return {name};
  std::vector<std::string> stored;
  for (const auto& component : vector_component_names(name))
    if (has_field(component)) stored.push_back(component);
  for (const auto& component : matrix_component_names(name))
    if (has_field(component)) stored.push_back(component);
  return stored;
}

void ParticleSet::copy_to_halos(const std::string& name) {
  double* values = field(name);
  const std::size_t first = persistent_count();
  for (std::size_t h = 0; h < halo_count(); ++h)
    if (halo_source_[h] != kRemoteSource) values[first + h] = values[halo_source_[h]];  // remote: update_halo_fields()
}

}  // namespace sphlab
