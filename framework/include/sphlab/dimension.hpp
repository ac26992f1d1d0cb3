#pragma once
// The spatial dimension is a compile-time constant inside hot loops, chosen once per pass.
#include <stdexcept>
#include <type_traits>

namespace sphlab {

/// Calls f(std::integral_constant<int, D>{}) with D = dimension (2 or 3).
template <class F>
decltype(auto) with_dimension(int dimension, F&& f) {
  if (dimension == 2) return f(std::integral_constant<int, 2>{});
  if (dimension == 3) return f(std::integral_constant<int, 3>{});
  throw std::logic_error("dimension must be 2 or 3");
}

}  // namespace sphlab
