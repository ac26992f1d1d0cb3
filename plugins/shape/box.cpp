// An axis-aligned box solid (2D rectangle or 3D box): [min, max] along every axis.
#include <algorithm>
#include <cmath>

#include "shape/shape_params.hpp"

namespace sphlab {
namespace {

class Box : public Shape {
 public:
  Box(const Params& params, const SceneContext& context)
      : dimension_(context.dimension),
        lo_(point_param(params, "min", context.dimension)),
        hi_(point_param(params, "max", context.dimension)) {
    for (int d = 0; d < dimension_; ++d)
      if (!(hi_[d] > lo_[d])) throw InputError("/max/" + std::to_string(d), "box max must exceed min", "swap or widen");
  }
  bool contains(const std::array<double, 3>& point) const override {
    for (int d = 0; d < dimension_; ++d)
      if (point[d] < lo_[d] || point[d] > hi_[d]) return false;
    return true;
  }
  std::array<std::array<double, 3>, 2> bounds() const override { return {lo_, hi_}; }
  std::array<double, 3> closest_surface_point(const std::array<double, 3>& point) const override {
    std::array<double, 3> q = point;
    if (!contains(point)) {  // outside: clamp onto the box
      for (int d = 0; d < dimension_; ++d) q[d] = std::clamp(point[d], lo_[d], hi_[d]);
      return q;
    }
    int face_axis = 0;  // inside: project onto the nearest face
    double nearest = INFINITY, target = 0;
    for (int d = 0; d < dimension_; ++d)
      for (double face : {lo_[d], hi_[d]})
        if (std::abs(point[d] - face) < nearest) {
          nearest = std::abs(point[d] - face);
          face_axis = d;
          target = face;
        }
    q[face_axis] = target;
    return q;
  }

 private:
  int dimension_;
  std::array<double, 3> lo_, hi_;
};

const Registrar<Box> registrar{{"shape",
                                "box",
                                "axis-aligned box (2D rectangle, 3D box) between min and max",
                                "-",
                                {ParamSpec::vector("min", nullptr, "m", "lowest corner").must_be_given(),
                                 ParamSpec::vector("max", nullptr, "m", "highest corner").must_be_given()}}};

}  // namespace
}  // namespace sphlab
