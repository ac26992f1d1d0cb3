// A simple polygon solid (2D) given by its vertices in order; inside by the even-odd
// crossing rule (a ray along +x crosses the boundary an odd number of times).
#include <algorithm>
#include <cmath>

#include "shape/shape_params.hpp"

namespace sphlab {
namespace {

class Polygon : public Shape {
 public:
  Polygon(const Params& params, const SceneContext& context) {
    if (context.dimension != 2) throw InputError("/type", "polygon is a 2D shape", "use stl_mesh in a 3D scene");
    const auto vertices = params.vector_list("vertices");
    if (vertices.size() < 3) throw InputError("/vertices", "a polygon needs at least 3 vertices", "add vertices");
    for (std::size_t k = 0; k < vertices.size(); ++k) {
      if (vertices[k].size() != 2)
        throw InputError("/vertices/" + std::to_string(k), "expected [x, y]", "give two numbers per vertex");
      x_.push_back(vertices[k][0]);
      y_.push_back(vertices[k][1]);
    }
  }
  bool contains(const std::array<double, 3>& p) const override {
    bool inside = false;
    for (std::size_t a = 0, b = x_.size() - 1; a < x_.size(); b = a++) {
      if ((y_[a] > p[1]) == (y_[b] > p[1])) continue;  // edge does not straddle the ray
      const double x_cross = x_[a] + (p[1] - y_[a]) / (y_[b] - y_[a]) * (x_[b] - x_[a]);
      if (p[0] < x_cross) inside = !inside;
    }
    return inside;
  }
  std::array<double, 3> closest_surface_point(const std::array<double, 3>& p) const override {
    std::array<double, 3> best{x_[0], y_[0], 0};
    double best2 = INFINITY;
    for (std::size_t a = 0, b = x_.size() - 1; a < x_.size(); b = a++) {
      const double ex = x_[a] - x_[b], ey = y_[a] - y_[b], length2 = ex * ex + ey * ey;
      const double s = length2 > 0 ? std::clamp(((p[0] - x_[b]) * ex + (p[1] - y_[b]) * ey) / length2, 0.0, 1.0) : 0.0;
      const double qx = x_[b] + s * ex, qy = y_[b] + s * ey;
      const double d2 = (qx - p[0]) * (qx - p[0]) + (qy - p[1]) * (qy - p[1]);
      if (d2 < best2) {
        best2 = d2;
        best = {qx, qy, 0};
      }
    }
    return best;
  }
  std::array<std::array<double, 3>, 2> bounds() const override {
    return {{{*std::min_element(x_.begin(), x_.end()), *std::min_element(y_.begin(), y_.end()), 0},
             {*std::max_element(x_.begin(), x_.end()), *std::max_element(y_.begin(), y_.end()), 0}}};
  }

 private:
  std::vector<double> x_, y_;
};

const Registrar<Polygon> registrar{
    {"shape",
     "polygon",
     "simple polygon from its vertices in order (2D; even-odd inside rule)",
     "-",
     {ParamSpec::vector_list("vertices", nullptr, "m", "[[x, y], ...], at least 3, in order").must_be_given()}}};

}  // namespace
}  // namespace sphlab
