// A vertical cylinder solid (3D): axis along y (the vertical of the scenes) from `base`
// up by `height`, of `radius`.
#include <algorithm>
#include <cmath>

#include "shape/shape_params.hpp"

namespace sphlab {
namespace {

class Cylinder : public Shape {
 public:
  Cylinder(const Params& params, const SceneContext& context)
      : base_(point_param(params, "base", 3)), radius_(params.number("radius")), height_(params.number("height")) {
    if (context.dimension != 3) throw InputError("/type", "cylinder is a 3D shape", "use circle in a 2D scene");
  }
  bool contains(const std::array<double, 3>& p) const override {
    const double dx = p[0] - base_[0], dz = p[2] - base_[2];
    return p[1] >= base_[1] && p[1] <= base_[1] + height_ && dx * dx + dz * dz <= radius_ * radius_;
  }
  std::array<double, 3> closest_surface_point(const std::array<double, 3>& p) const override {
    const double dx = p[0] - base_[0], dz = p[2] - base_[2], r = std::hypot(dx, dz);
    const double top = base_[1] + height_;
    const double ux = r > 0 ? dx / r : 1.0, uz = r > 0 ? dz / r : 0.0;
    // Candidates: the side (at the clamped height), the bottom and top discs (clamped radius).
    const std::array<double, 3> side{base_[0] + radius_ * ux, std::clamp(p[1], base_[1], top), base_[2] + radius_ * uz};
    const double rc = std::min(r, radius_);
    const std::array<double, 3> bottom{base_[0] + rc * ux, base_[1], base_[2] + rc * uz};
    const std::array<double, 3> lid{base_[0] + rc * ux, top, base_[2] + rc * uz};
    auto distance2 = [&](const std::array<double, 3>& q) {
      return (q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]) + (q[2] - p[2]) * (q[2] - p[2]);
    };
    std::array<double, 3> best = side;
    for (const auto& q : {bottom, lid})
      if (distance2(q) < distance2(best)) best = q;
    return best;
  }
  std::array<std::array<double, 3>, 2> bounds() const override {
    return {{{base_[0] - radius_, base_[1], base_[2] - radius_},
             {base_[0] + radius_, base_[1] + height_, base_[2] + radius_}}};
  }

 private:
  std::array<double, 3> base_;
  double radius_, height_;
};

const Registrar<Cylinder> registrar{
    {"shape",
     "cylinder",
     "vertical cylinder (axis along y) from a base point, of a radius and height (3D)",
     "-",
     {ParamSpec::vector("base", nullptr, "m", "center of the bottom face [x, y, z]").must_be_given(),
      ParamSpec::positive("radius", nullptr, "m", "radius").must_be_given(),
      ParamSpec::positive("height", nullptr, "m", "height along y").must_be_given()}}};

}  // namespace
}  // namespace sphlab
