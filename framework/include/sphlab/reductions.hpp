#pragma once
// The one place where per-particle quantities become global ones (time-step limits, energy,
// mean density, forces, escaped counts). Each caller reduces its own particles first, then
// combines through this service: serial runs combine nothing; a distributed run (MPI ranks,
// issue 15) implements it with collective reductions, so no plugin needs to change.
#include <array>
#include <cstddef>

namespace sphlab {

class Reductions {
 public:
  virtual ~Reductions() = default;
  /// Sums each of the n values over every process, in place.
  virtual void sum(double* values, std::size_t n) const { (void)values, (void)n; }
  /// Maxima of each of the n values over every process, in place.
  virtual void max(double* values, std::size_t n) const { (void)values, (void)n; }

  double sum(double value) const {
    sum(&value, 1);
    return value;
  }
  double max(double value) const {
    max(&value, 1);
    return value;
  }
  double min(double value) const { return -max(-value); }
  template <std::size_t N>
  std::array<double, N> sum(std::array<double, N> values) const {
    sum(values.data(), N);
    return values;
  }
};

}  // namespace sphlab
