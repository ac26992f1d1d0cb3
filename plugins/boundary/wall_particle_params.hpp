#pragma once
// What the wall-particle boundaries (dynamic_particles, modified_dynamic, generalised_wall)
// share: the `layers` parameter and the check that the domain has walls to fill.
#include <cmath>
#include <string>

#include "sphlab/interfaces.hpp"

namespace sphlab {

inline ParamSpec wall_layers_param() {
  return ParamSpec::integer("layers", 0, 0, 10,
                            "layers of wall particles behind each wall face (0: ceil(kappa h / dx))");
}

/// The layers to place: the parameter, or enough to fill a fluid particle's support at the face.
inline int wall_layers(const Params& params, const SceneContext& context, const std::string& model) {
  if (context.walls.empty())
    throw InputError("", model + " selected but the domain has no walls",
                     "list the solid faces in /domain/walls or choose another boundary");
  const int given = params.integer("layers");
  return given > 0 ? given : static_cast<int>(std::ceil(context.support_radius / context.spacing - 1e-9));
}

}  // namespace sphlab
