// Repulsive-force walls (Monaghan 1994): the Lennard-Jones law per wall, zero at r0, no ghosts.
#include <catch2/catch.hpp>
#include <cmath>

#include "helpers.hpp"

using namespace sphlab;

TEST_CASE("repulsive_force pushes a particle within r0 of a wall back along its normal by D[(r0/y)^12 - (r0/y)^4]/y") {
  json scene = test::small_scene();
  scene["fluid"][0] = {{"min", {0.5, 0.5}}, {"max", {0.52, 0.52}}, {"spacing", 0.02}};
  scene["models"]["boundary"] = {{"type", "repulsive_force"}, {"strength", 2.5}, {"range", 0.5}};
  scene["models"]["viscosity"] = json::array();
  auto s = test::make_simulation(scene);
  auto& p = s->particles();
  CHECK(p.halo_count() == 0);
  const double v_max = s->context().v_max, r0 = 0.01, D = 2.5 * v_max * v_max;
  for (double y : {0.004, 0.008, 0.0099, 0.012}) {
    INFO("distance from the floor " << y);
    p.field("x")[0] = 0.5;
    p.field("y")[0] = y;
    s->refresh();
    s->compute_rates();
    const double expected = y < r0 ? D * (std::pow(r0 / y, 12) - std::pow(r0 / y, 4)) / y : 0.0;
    CHECK(p.field("ay")[0] == Approx(-9.81 + expected).epsilon(1e-10));
    CHECK(p.field("ax")[0] == Approx(0.0).margin(1e-12));
  }
  p.field("x")[0] = 0.003;  // near the left wall: pushed to +x
  p.field("y")[0] = 0.5;
  s->refresh();
  s->compute_rates();
  CHECK(p.field("ax")[0] > 0);
}
