// A solid bounded by a closed triangulated surface from an STL file (ASCII or binary), 3D.
// The file's coordinates are scaled, then offset: x = scale * x_file + offset.
// Inside test: a ray from the point crosses a closed surface an odd number of times iff the
// point is inside. A ray that grazes an edge or a vertex (where a crossing can count twice or
// not at all) is discarded and the next of four fixed directions is cast.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "shape/shape_params.hpp"

namespace sphlab {
namespace {

using Vec3 = std::array<double, 3>;

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

struct Triangle {
  Vec3 a, b, c;
};

/// Reads binary STL when the size matches 84 + 50 n, else ASCII ("vertex x y z" lines).
std::vector<Triangle> read_stl(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError("/file", "no STL file " + path, "give the path of an .stl file (relative to the scene)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("/file", "cannot read STL file " + path, "give the path of an .stl file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string data = buffer.str();
  std::vector<Triangle> triangles;
  if (data.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, data.data() + 80, 4);
    if (data.size() == 84 + 50 * static_cast<std::size_t>(count)) {
      for (std::uint32_t t = 0; t < count; ++t) {
        const char* record = data.data() + 84 + 50 * static_cast<std::size_t>(t) + 12;  // after the normal
        float v[9];
        std::memcpy(v, record, sizeof v);
        triangles.push_back({{v[0], v[1], v[2]}, {v[3], v[4], v[5]}, {v[6], v[7], v[8]}});
      }
      return triangles;
    }
  }
  std::istringstream text(data);
  std::vector<Vec3> vertices;
  for (std::string word; text >> word;) {
    if (word != "vertex") continue;
    Vec3 v{};
    if (!(text >> v[0] >> v[1] >> v[2]))
      throw InputError("/file", "malformed vertex line in ASCII STL " + path, "write 'vertex x y z'");
    vertices.push_back(v);
  }
  if (vertices.empty() || vertices.size() % 3 != 0)
    throw InputError("/file", path + " is neither binary STL nor ASCII STL with whole facets",
                     "export the surface as STL (ASCII or binary)");
  for (std::size_t k = 0; k < vertices.size(); k += 3)
    triangles.push_back({vertices[k], vertices[k + 1], vertices[k + 2]});
  return triangles;
}

enum class Crossing { none, through, degenerate };

/// Whether the ray origin + s dir (s > 0) crosses the triangle (Moller & Trumbore 1997);
/// `degenerate` when it passes within round-off of an edge or a vertex, or starts on the
/// triangle, where the parity count cannot be trusted.
Crossing ray_crossing(const Vec3& origin, const Vec3& dir, const Triangle& t) {
  constexpr double eps = 1e-9;
  const Vec3 e1 = sub(t.b, t.a), e2 = sub(t.c, t.a);
  const Vec3 p = cross(dir, e2);
  const double det = dot(e1, p);
  if (std::abs(det) < 1e-14 * std::sqrt(dot(e1, e1) * dot(e2, e2))) return Crossing::none;  // parallel
  const Vec3 s = sub(origin, t.a);
  const double u = dot(s, p) / det;
  if (u < -eps || u > 1 + eps) return Crossing::none;
  const Vec3 q = cross(s, e1);
  const double v = dot(dir, q) / det;
  if (v < -eps || u + v > 1 + eps) return Crossing::none;
  const double distance = dot(e2, q) / det;
  if (distance < -eps) return Crossing::none;
  if (u < eps || v < eps || u + v > 1 - eps || distance < eps) return Crossing::degenerate;
  return Crossing::through;
}

/// The point of triangle t nearest to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3 closest_on_triangle(const Vec3& p, const Triangle& t) {
  auto along = [](const Vec3& origin, const Vec3& e, double s) {
    return Vec3{origin[0] + s * e[0], origin[1] + s * e[1], origin[2] + s * e[2]};
  };
  const Vec3 ab = sub(t.b, t.a), ac = sub(t.c, t.a), ap = sub(p, t.a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return t.a;
  const Vec3 bp = sub(p, t.b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return t.b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return along(t.a, ab, d1 / (d1 - d3));
  const Vec3 cp = sub(p, t.c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return t.c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return along(t.a, ac, d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) return along(t.b, sub(t.c, t.b), (d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denominator = 1 / (va + vb + vc);
  const double v = vb * denominator, w = vc * denominator;
  return {t.a[0] + ab[0] * v + ac[0] * w, t.a[1] + ab[1] * v + ac[1] * w, t.a[2] + ab[2] * v + ac[2] * w};
}

class StlMesh : public Shape {
 public:
  StlMesh(const Params& params, const SceneContext& context) {
    if (context.dimension != 3) throw InputError("/type", "stl_mesh is a 3D shape", "use polygon in a 2D scene");
    const double scale = params.number("scale");
    const Vec3 offset = point_param(params, "offset", 3);
    triangles_ = read_stl(params.string("file"));
    lo_ = {INFINITY, INFINITY, INFINITY};
    hi_ = {-INFINITY, -INFINITY, -INFINITY};
    for (auto& t : triangles_)
      for (Vec3* v : {&t.a, &t.b, &t.c})
        for (int d = 0; d < 3; ++d) {
          (*v)[d] = scale * (*v)[d] + offset[d];
          lo_[d] = std::min(lo_[d], (*v)[d]);
          hi_[d] = std::max(hi_[d], (*v)[d]);
        }
  }
  bool contains(const Vec3& point) const override {
    for (int d = 0; d < 3; ++d)
      if (point[d] < lo_[d] || point[d] > hi_[d]) return false;
    // Directions with irrational component ratios, so that lattice-aligned meshes are not hit
    // on edges; a ray that still grazes an edge or vertex is discarded for the next.
    static const Vec3 directions[4] = {{0.8137976813493738, 0.4698463103929542, 0.3420201433256687},
                                       {-0.3826834323650898, 0.8535533905932737, 0.3535533905932738},
                                       {0.2588190451025208, -0.3583679495453003, 0.8968727415326884},
                                       {-0.6123724356957946, -0.6123724356957946, 0.5}};
    for (const Vec3& dir : directions) {
      std::size_t crossings = 0;
      bool degenerate = false;
      for (const Triangle& t : triangles_) {
        const Crossing c = ray_crossing(point, dir, t);
        degenerate |= c == Crossing::degenerate;
        crossings += c == Crossing::through;
      }
      if (!degenerate) return crossings % 2 == 1;
    }
    return false;  // on the surface within round-off along every direction
  }
  std::array<std::array<double, 3>, 2> bounds() const override { return {lo_, hi_}; }
  Vec3 closest_surface_point(const Vec3& point) const override {
    Vec3 best = triangles_.front().a;
    double best2 = INFINITY;
    for (const Triangle& t : triangles_) {
      const Vec3 q = closest_on_triangle(point, t);
      const Vec3 d = sub(q, point);
      if (dot(d, d) < best2) {
        best2 = dot(d, d);
        best = q;
      }
    }
    return best;
  }

 private:
  std::vector<Triangle> triangles_;
  Vec3 lo_{}, hi_{};
};

const Registrar<StlMesh> registrar{
    {"shape",
     "stl_mesh",
     "solid inside a closed triangulated surface from an STL file, ASCII or binary (3D)",
     "STL format (3D Systems); Moller & Trumbore, J. Graphics Tools 2 (1997) 21",
     {ParamSpec::string("file", nullptr, "STL file, relative to the scene's folder").must_be_given(),
      ParamSpec::positive("scale", 1.0, "-", "factor on the file's coordinates (0.001 for millimetres)"),
      ParamSpec::vector("offset", json::array({0.0, 0.0, 0.0}), "m", "added after scaling [x, y, z]")}}};

}  // namespace
}  // namespace sphlab
