#pragma once
// Reading a shape's point parameters: the length must match the scene's dimension.
#include <array>
#include <string>

#include "sphlab/interfaces.hpp"

namespace sphlab {

/// The point `name` of `params` as a 3-vector (z = 0 in 2D); InputError naming the parameter
/// when its length is not `length`.
inline std::array<double, 3> point_param(const Params& params, const std::string& name, int length) {
  const auto values = params.vector(name);
  if (static_cast<int>(values.size()) != length)
    throw InputError("/" + name,
                     "expected " + std::to_string(length) + " components, got " + std::to_string(values.size()),
                     "give " + std::to_string(length) + " numbers");
  std::array<double, 3> point{0, 0, 0};
  for (int d = 0; d < length; ++d) point[d] = values[d];
  return point;
}

}  // namespace sphlab
