// A disc solid (2D): points within `radius` of `center`.
#include <cmath>

#include "shape/shape_params.hpp"

namespace sphlab {
namespace {

class Circle : public Shape {
 public:
  Circle(const Params& params, const SceneContext& context)
      : center_(point_param(params, "center", 2)), radius_(params.number("radius")) {
    if (context.dimension != 2)
      throw InputError("/type", "circle is a 2D shape", "use cylinder (or box) in a 3D scene");
  }
  bool contains(const std::array<double, 3>& p) const override {
    const double dx = p[0] - center_[0], dy = p[1] - center_[1];
    return dx * dx + dy * dy <= radius_ * radius_;
  }
  std::array<double, 3> closest_surface_point(const std::array<double, 3>& p) const override {
    const double dx = p[0] - center_[0], dy = p[1] - center_[1], r = std::hypot(dx, dy);
    if (r == 0) return {center_[0] + radius_, center_[1], 0};
    return {center_[0] + radius_ * dx / r, center_[1] + radius_ * dy / r, 0};
  }
  std::array<std::array<double, 3>, 2> bounds() const override {
    return {{{center_[0] - radius_, center_[1] - radius_, 0}, {center_[0] + radius_, center_[1] + radius_, 0}}};
  }

 private:
  std::array<double, 3> center_;
  double radius_;
};

const Registrar<Circle> registrar{{"shape",
                                   "circle",
                                   "disc of a radius about a center (2D)",
                                   "-",
                                   {ParamSpec::vector("center", nullptr, "m", "center [x, y]").must_be_given(),
                                    ParamSpec::positive("radius", nullptr, "m", "radius").must_be_given()}}};

}  // namespace
}  // namespace sphlab
