// Solids (/solids): shape inside tests, the wall-particle skin they are filled with, fluid
// excluded from them, STL meshes (ASCII and binary), and obstacle dam breaks end to end.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>

#include "helpers.hpp"
#include "sphlab/wall_geometry.hpp"

using namespace sphlab;
namespace fs = std::filesystem;

namespace {

std::unique_ptr<Shape> make_shape(const json& selection, int dimension) {
  SceneContext context;
  context.dimension = dimension;
  IssueList issues;
  const PluginInfo& info = Registry::instance().find("shape", selection["type"]);
  const json resolved = resolve_params(info.params, selection, "/solids/0", issues);
  issues.throw_if_any();
  return Registry::instance().create<Shape>("shape", selection["type"], Params(resolved), context);
}

/// A unit cube [0, 1]^3 as 12 triangles, written as binary STL.
fs::path binary_cube_stl() {
  const fs::path path = test::fresh_folder("stl") / "cube.stl";
  fs::create_directories(path.parent_path());
  const float c[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const int faces[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                            {3, 7, 6}, {3, 6, 2}, {0, 4, 7}, {0, 7, 3}, {1, 2, 6}, {1, 6, 5}};
  std::string data(80, ' ');
  const std::uint32_t count = 12;
  data.append(reinterpret_cast<const char*>(&count), 4);
  for (const auto& f : faces) {
    float record[12] = {0, 0, 0};
    for (int v = 0; v < 3; ++v) std::memcpy(record + 3 + 3 * v, c[f[v]], sizeof(float) * 3);
    data.append(reinterpret_cast<const char*>(record), sizeof record);
    data.append(2, '\0');
  }
  std::ofstream(path, std::ios::binary) << data;
  return path;
}

}  // namespace

TEST_CASE("shapes: inside tests of box, circle, concave polygon and cylinder") {
  auto box = make_shape({{"type", "box"}, {"min", {0.0, 0.0}}, {"max", {1.0, 2.0}}}, 2);
  CHECK(box->contains({0.5, 1.9, 0}));
  CHECK_FALSE(box->contains({1.1, 1.0, 0}));
  auto circle = make_shape({{"type", "circle"}, {"center", {1.0, 1.0}}, {"radius", 0.5}}, 2);
  CHECK(circle->contains({1.3, 1.3, 0}));
  CHECK_FALSE(circle->contains({1.4, 1.4, 0}));
  // An L: the notch at the upper right is outside.
  auto l_shape = make_shape(
      {{"type", "polygon"}, {"vertices", {{0.0, 0.0}, {2.0, 0.0}, {2.0, 1.0}, {1.0, 1.0}, {1.0, 2.0}, {0.0, 2.0}}}}, 2);
  CHECK(l_shape->contains({0.5, 1.5, 0}));
  CHECK(l_shape->contains({1.5, 0.5, 0}));
  CHECK_FALSE(l_shape->contains({1.5, 1.5, 0}));
  auto cylinder = make_shape({{"type", "cylinder"}, {"base", {0.0, 0.0, 0.0}}, {"radius", 1.0}, {"height", 2.0}}, 3);
  CHECK(cylinder->contains({0.6, 1.9, 0.6}));
  CHECK_FALSE(cylinder->contains({0.8, 1.0, 0.8}));
  CHECK_FALSE(cylinder->contains({0.0, 2.1, 0.0}));
}

TEST_CASE("STL meshes: a closed binary cube and the shipped ASCII box are inside exactly where their boxes are") {
  auto cube = make_shape(
      {{"type", "stl_mesh"}, {"file", binary_cube_stl().string()}, {"scale", 2.0}, {"offset", {1.0, 0.0, 0.0}}}, 3);
  const auto b = cube->bounds();
  CHECK(b[0][0] == 1.0);
  CHECK(b[1][0] == 3.0);
  auto box = make_shape({{"type", "box"}, {"min", {1.0, 0.0, 0.0}}, {"max", {3.0, 2.0, 2.0}}}, 3);
  std::size_t inside = 0, checked = 0;
  // Lattice points on and off the faces' planes, edges and vertices included.
  for (double x = 0.5; x <= 3.5; x += 0.25)
    for (double y = -0.5; y <= 2.5; y += 0.25)
      for (double z = -0.5; z <= 2.5; z += 0.25) {
        const bool on_surface = std::abs(x - 1) < 1e-12 || std::abs(x - 3) < 1e-12 || std::abs(y) < 1e-12 ||
                                std::abs(y - 2) < 1e-12 || std::abs(z) < 1e-12 || std::abs(z - 2) < 1e-12;
        if (on_surface) continue;  // on the surface either answer is right
        ++checked;
        const bool expected = box->contains({x, y, z});
        INFO(x << ", " << y << ", " << z);
        CHECK(cube->contains({x, y, z}) == expected);
        inside += expected;
      }
  CHECK(inside > 100);
  CHECK(checked > 1000);
  auto ascii = make_shape(
      {{"type", "stl_mesh"}, {"file", std::string(SPHLAB_SOURCE_DIR) + "/scenes/geometry/spheric2_box.stl"}}, 3);
  auto spheric_box = make_shape({{"type", "box"}, {"min", {0.6635, 0.0, 0.2985}}, {"max", {0.8245, 0.161, 0.7015}}}, 3);
  for (double x = 0.6; x < 0.9; x += 0.0123)
    for (double y = 0.0061; y < 0.2; y += 0.0123)
      for (double z = 0.25; z < 0.75; z += 0.0123)
        CHECK(ascii->contains({x, y, z}) == spheric_box->contains({x, y, z}));
}

TEST_CASE("a solid is filled with a skin of wall particles facing the fluid, and no fluid is placed inside it") {
  json scene = test::small_scene();
  scene["fluid"][0] = {{"min", {0, 0}}, {"max", {1, 0.4}}, {"spacing", 0.02}};
  scene["solids"] = {{{"type", "box"}, {"min", {0.4, 0.0}}, {"max", {0.6, 0.3}}}};
  scene["models"]["boundary"] = "dynamic_particles";
  auto s = test::make_simulation(scene);
  const ParticleSet& p = s->particles();
  // 50 x 20 block minus the 10 x 15 lattice points inside the box.
  CHECK(p.fluid_count() == 50 * 20 - 10 * 15);
  const double *x = p.field("x"), *y = p.field("y");
  for (std::size_t i = 0; i < p.fluid_count(); ++i) CHECK_FALSE((x[i] > 0.4 && x[i] < 0.6 && y[i] < 0.3));
  // The box's lattice points (10 x 15) within 3 steps of the fluid along an axis: all but the
  // 4 x 12 core cells that are 3+ steps from the sides and the top (the floor below is wall).
  std::size_t in_box = 0;
  for (std::size_t i = p.first(Kind::wall); i < p.persistent_count(); ++i)
    in_box += x[i] > 0.4 && x[i] < 0.6 && y[i] > 0;
  CHECK(in_box == 10 * 15 - 4 * 12);
  for (std::size_t i = 0; i < p.fluid_count(); ++i) CHECK(p.field("id")[i] == static_cast<double>(i));
}

TEST_CASE("a solid's wall layers lie (m + 1/2) dx below its own faces off the lattice, edges and corners included") {
  // Faces at x = 0.405 and 0.597 and y = 0.313, none on the fluid's lattice (0.01 + 0.02 k); the
  // bottom face rests on the tank floor and is buried, so it does not place any layer.
  json scene = test::small_scene();
  const double dx = 0.02, left = 0.405, right = 0.597, top = 0.313;
  scene["fluid"][0] = {{"min", {0, 0}}, {"max", {1, 0.4}}, {"spacing", dx}};
  scene["solids"] = {{{"type", "box"}, {"min", {left, 0.0}}, {"max", {right, top}}}};
  scene["models"]["boundary"] = "modified_dynamic";
  auto s = test::make_simulation(scene);
  const ParticleSet& p = s->particles();
  const double *x = p.field("x"), *y = p.field("y"), *body = p.field("body");
  const double *gx = p.field(ghost_node_names()[0]), *gy = p.field(ghost_node_names()[1]);
  auto layer_of = [&](double depth) {  // m when depth = (m + 1/2) dx, else -1
    const double m = depth / dx - 0.5;
    return std::abs(m - std::round(m)) < 1e-9 && m > -0.5 && m < 2.5 ? static_cast<int>(std::round(m)) : -1;
  };
  std::size_t on_box = 0;
  std::set<std::pair<long, long>> outer;  // the outermost layer, in units of 1e-6 m
  for (std::size_t w = p.first(Kind::wall); w < p.persistent_count(); ++w) {
    if (body[w] != 1) continue;
    ++on_box;
    INFO("box wall particle at " << x[w] << ", " << y[w]);
    const double depth_x = std::min(x[w] - left, right - x[w]), depth_y = top - y[w];
    const int mx = layer_of(depth_x), my = layer_of(depth_y);
    CHECK((mx >= 0 || my >= 0));
    // Mirrored through each face it lies in the layers of, never through the buried floor.
    const double face_x = x[w] - left < right - x[w] ? left : right;
    CHECK(gx[w] == Approx(mx >= 0 ? 2 * face_x - x[w] : x[w]).margin(1e-12));
    CHECK(gy[w] == Approx(my >= 0 ? 2 * top - y[w] : y[w]).margin(1e-12));
    if (mx == 0 || my == 0) outer.insert({std::lround(x[w] * 1e6), std::lround(y[w] * 1e6)});
  }
  // The skin of the lattice: 10 x 16 lattice points in the box, less the 4 x 13 core ones.
  CHECK(on_box == 10 * 16 - 4 * 13);
  // The outer layer covers both sides down to the floor and the top, corners included. Its rows
  // are the lattice's, except within the top's layers, where they are the top's.
  for (int k = 0; k < 16; ++k) {
    double row = (k + 0.5) * dx;
    if (top - row < 3 * dx) row = top - (std::floor((top - row) / dx) + 0.5) * dx;
    INFO("row " << row);
    CHECK(outer.count({std::lround((left + dx / 2) * 1e6), std::lround(row * 1e6)}) == 1);
    CHECK(outer.count({std::lround((right - dx / 2) * 1e6), std::lround(row * 1e6)}) == 1);
  }
  CHECK(outer.count({std::lround((left + dx / 2) * 1e6), std::lround((top - dx / 2) * 1e6)}) == 1);
  CHECK(outer.count({std::lround((right - dx / 2) * 1e6), std::lround((top - dx / 2) * 1e6)}) == 1);
}

TEST_CASE("solids with a boundary that has no wall particles are refused with the JSON pointer") {
  json scene = test::small_scene();
  scene["solids"] = {{{"type", "box"}, {"min", {0.4, 0.0}}, {"max", {0.6, 0.3}}}};
  const auto path = test::write_scene("solids_ghost", scene);
  const auto r = test::run_sphlab("check " + path.string());
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("/solids"));
  CHECK_THAT(r.output, Catch::Contains("dynamic_particles, modified_dynamic or generalised_wall"));
  scene["solids"] = {{{"type", "stl_mesh"}, {"file", "missing.stl"}}};
  scene["models"]["boundary"] = "dynamic_particles";
  const auto bad = test::run_sphlab("check " + test::write_scene("solids_bad", scene).string());
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.output, Catch::Contains("/solids/0"));
}

TEST_CASE("2D dam break against a block on the floor runs end to end and keeps its fluid") {
  const auto out = test::fresh_folder("obstacle_2d");
  const auto r =
      test::run_sphlab("run " + std::string(SPHLAB_SOURCE_DIR) + "/scenes/dam_break_obstacle_2d.json --out " +
                       out.string() + " --set run.t_end=0.8 --set 'models.observers=[\"energy\"]' -q");
  REQUIRE(r.exit_code == 0);
  const json summary = json::parse(test::read_text(out / "run_summary.json"));
  CHECK(summary["escaped_particles"] == 0);
  CHECK(summary["breaches"].empty());
}

TEST_CASE(
    "3D dam break with the SPHERIC box: from the scene and from an STL file, the same walls, and it runs end to end") {
  const std::vector<std::string> coarse = {"fluid.0.spacing=0.1", "fluid.0.max=[3.22,0.5,1.0]", "run.t_end=0.25",
                                           "run.time_step.dt=0.0005", "models.observers=[\"energy\"]"};
  auto box = std::make_unique<Simulation>(
      load_scene(std::string(SPHLAB_SOURCE_DIR) + "/scenes/dam_break_3d_box_obstacle.json", coarse));
  auto stl = std::make_unique<Simulation>(
      load_scene(std::string(SPHLAB_SOURCE_DIR) + "/scenes/dam_break_3d_stl_obstacle.json", coarse));
  box->initialise();
  stl->initialise();
  REQUIRE(box->particles().wall_count() == stl->particles().wall_count());
  CHECK(box->particles().fluid_count() == stl->particles().fluid_count());
  const double *xb = box->particles().field("x"), *xs = stl->particles().field("x");
  // The mesh's vertices are floats: its faces, and the layers placed below them, lie within
  // float precision of the box's.
  for (std::size_t i = box->particles().first(Kind::wall); i < box->particles().persistent_count(); ++i)
    CHECK(xb[i] == Approx(xs[i]).margin(1e-7));
  std::string arguments = "run " + std::string(SPHLAB_SOURCE_DIR) + "/scenes/dam_break_3d_stl_obstacle.json --out " +
                          test::fresh_folder("stl_3d").string() + " -q";
  for (const auto& o : coarse) arguments += " --set '" + o + "'";
  const auto r = test::run_sphlab(arguments);
  REQUIRE(r.exit_code == 0);
}

TEST_CASE("a fluid block's region keeps only the lattice points inside its shape (a sloping wedge)") {
  json scene = test::small_scene();
  scene["fluid"][0] = {{"min", {0, 0}},
                       {"max", {1, 0.4}},
                       {"spacing", 0.02},
                       {"region", {{"type", "polygon"}, {"vertices", {{0.0, 0.0}, {1.0, 0.0}, {0.0, 0.4}}}}}};
  auto s = test::make_simulation(scene);
  std::size_t expected = 0;
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 20; ++j) {
      const double x = (i + 0.5) * 0.02, y = (j + 0.5) * 0.02;
      expected += y < 0.4 * (1 - x);
    }
  CHECK(s->particles().fluid_count() == expected);
  const double *x = s->particles().field("x"), *y = s->particles().field("y");
  for (std::size_t i = 0; i < s->particles().fluid_count(); ++i) CHECK(y[i] < 0.4 * (1 - x[i]));
  scene["fluid"][0]["region"] = {{"type", "circle"}, {"centre", {0.5, 0.2}}, {"radius", 0.1}};
  const auto bad = test::run_sphlab("check " + test::write_scene("bad_region", scene).string());
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.output, Catch::Contains("/fluid/0/region/centre"));
}
