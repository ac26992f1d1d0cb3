#include <catch2/catch.hpp>

#include "helpers.hpp"

using namespace sphlab;

TEST_CASE("free surface (eq. 36): a uniform block flags its outer layers and no interior particle") {
  json scene = test::small_scene();
  scene["domain"]["walls"] = json::array();  // a free block: every side is a free surface
  scene["fluid"][0] = {{"min", {0.2, 0.2}}, {"max", {0.6, 0.6}}, {"spacing", 0.02}};
  scene["models"]["trackers"] = {{{"type", "free_surface"}}};
  auto s = test::make_simulation(scene);
  s->update_trackers();
  const double* flag = s->particles().field("free_surface");
  const double* ratio = s->particles().field("free_surface_ratio");
  const int n = 20;
  for (int iy = 0; iy < n; ++iy)
    for (int ix = 0; ix < n; ++ix) {
      const int layer = std::min({ix, iy, n - 1 - ix, n - 1 - iy});  // 0 = outermost
      const std::size_t i = static_cast<std::size_t>(iy * n + ix);
      INFO("ix " << ix << " iy " << iy << " ratio " << ratio[i]);
      if (layer == 0) CHECK(flag[i] == 1.0);
      if (layer >= 2) CHECK(flag[i] == 0.0);
      if (layer >= 3) CHECK(ratio[i] == Approx(1.0).epsilon(0.03));
    }
}

TEST_CASE("free surface: ghosts count so a wall is not a free surface") {
  json scene = test::small_scene();
  scene["fluid"][0] = {{"min", {0, 0}}, {"max", {0.4, 0.4}}, {"spacing", 0.02}};
  scene["models"]["trackers"] = {{{"type", "free_surface"}}};
  auto s = test::make_simulation(scene);
  s->update_trackers();
  const double* flag = s->particles().field("free_surface");
  CHECK(flag[5 * 20 + 0] == 0.0);   // next to the left wall, interior height
  CHECK(flag[0 * 20 + 5] == 0.0);   // on the floor
  CHECK(flag[0] == 0.0);            // in the corner
  CHECK(flag[19 * 20 + 5] == 1.0);  // top row: free surface
  CHECK(flag[5 * 20 + 19] == 1.0);  // right column: free surface
}

TEST_CASE("the free-surface fields exist only when the tracker is selected") {
  json scene = test::small_scene();
  scene["models"]["trackers"] = {{{"type", "free_surface"}, {"threshold", 0.5}}};
  CHECK(test::make_simulation(scene)->particles().has_field("free_surface"));
  CHECK_FALSE(test::make_simulation(test::small_scene())->particles().has_field("free_surface"));
}
