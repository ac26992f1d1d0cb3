#pragma once
// What the point observers (pressure_probe, wave_gauge) share: kernel-weighted sums over the
// fluid particles (role fluid: persistent fluid and its periodic images) around a point.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "sphlab/simulation.hpp"

namespace sphlab {

/// Calls f(j, VW_j, d) for every fluid particle j within the support of `point`, with
/// VW_j = V_j W(|x_j - point|) and d = x_j - point (components beyond the dimension 0).
template <class F>
void for_each_fluid_sample(const Simulation& simulation, const double* point, F&& f) {
  const ParticleSet& p = simulation.particles();
  const int D = p.dimension();
  const auto x = p.vector_field(ParticleSet::position_names());
  const double* volume = p.field("volume");
  const std::uint8_t* role = p.kind();
  const double r_max2 = simulation.context().support_radius * simulation.context().support_radius;
  const Kernel& kernel = simulation.kernel();
  simulation.grid().for_each_candidate(point, [&](std::uint32_t j) {
    if (role[j] != static_cast<std::uint8_t>(Kind::fluid)) return;
    double d[3] = {0, 0, 0}, r2 = 0;
    for (int a = 0; a < D; ++a) {
      d[a] = x[a][j] - point[a];
      r2 += d[a] * d[a];
    }
    if (r2 >= r_max2) return;
    f(j, volume[j] * kernel.value(std::sqrt(r2)), d);
  });
}

/// The CSV columns of a point-sensor observer: "t", then one per entry of `positions`, named
/// by `names` (PREFIX1, PREFIX2, ... when empty) with the unit suffix ("_Pa").
inline std::vector<std::string> sensor_columns(const Params& params, const std::string& prefix,
                                               const std::string& unit) {
  std::vector<std::string> names = params.string_list("names");
  const std::size_t count = params.vector_list("positions").size();
  if (names.empty())
    for (std::size_t k = 0; k < count; ++k) names.push_back(prefix + std::to_string(k + 1));
  if (names.size() != count)
    throw InputError("/names",
                     "gives " + std::to_string(names.size()) + " names for " + std::to_string(count) + " positions",
                     "give one name per position, or none (" + prefix + "1, " + prefix + "2, ...)");
  std::vector<std::string> columns{"t [s]"};
  for (const auto& name : names) columns.push_back(name + unit);
  return columns;
}

/// The fluid's kernel sum sum_j V_j W at `point`: about 1 inside the fluid, 0.5 at a flat free
/// surface or a wall, 0 in air.
inline double fluid_kernel_sum(const Simulation& simulation, const double* point) {
  double sum = 0;
  for_each_fluid_sample(simulation, point, [&](std::uint32_t, double vw, const double*) { sum += vw; });
  return sum;
}

}  // namespace sphlab
