#include "sphlab/particles.hpp"

#include <algorithm>
#include <stdexcept>

namespace sphlab {

ParticleSet::ParticleSet(int dimension) : dimension_(dimension) {
  if (dimension != 2 && dimension != 3) throw std::logic_error("ParticleSet: dimension must be 2 or 3");
}

void ParticleSet::resize_fluid(std::size_t count) {
  fluid_count_ = total_count_ = count;
  for (auto& [name, data] : fields_) data.resize(count, 0.0);
  ghost_source_.clear();
}

void ParticleSet::resize_ghosts(std::size_t count) {
  total_count_ = fluid_count_ + count;
  for (auto& [name, data] : fields_) {
    // Room for half as many ghosts again, not the library's doubling of the whole field.
    if (total_count_ > data.capacity()) data.reserve(total_count_ + count / 2 + 64);
    data.resize(total_count_, 0.0);
  }
  ghost_source_.resize(count);
}

void ParticleSet::permute_fluid(const std::uint32_t* order, std::vector<double>& scratch) {
  resize_ghosts(0);
  scratch.resize(fluid_count_);
  const auto n = static_cast<std::ptrdiff_t>(fluid_count_);
  for (auto& [name, data] : fields_) {
    double* values = data.data();
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t k = 0; k < n; ++k) scratch[k] = values[order[k]];
    std::copy(scratch.begin(), scratch.end(), data.begin());
  }
}

void ParticleSet::copy_particles(const std::vector<std::uint32_t>& from, std::size_t first) {
  if (first < fluid_count_ || first + from.size() > total_count_)
    throw std::logic_error("ParticleSet::copy_particles: targets must be existing ghosts");
  for (auto& [name, data] : fields_)
    for (std::size_t m = 0; m < from.size(); ++m) data[first + m] = data[from[m]];
  for (std::size_t m = 0; m < from.size(); ++m)
    ghost_source_[first + m - fluid_count_] = from[m] < fluid_count_ ? from[m] : ghost_source_[from[m] - fluid_count_];
}

std::size_t ParticleSet::memory_bytes() const {
  std::size_t bytes = ghost_source_.capacity() * sizeof(std::size_t);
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

}  // namespace sphlab
