// Generalised wall boundary (Adami et al. 2012): the wall_state sweep against a direct
// evaluation of eqs. 27-28, and wall pressure in a column at rest.
#include <catch2/catch.hpp>
#include <cmath>

#include "helpers.hpp"

using namespace sphlab;

namespace {

json adami_scene() {
  json scene = test::small_scene();
  scene["models"]["boundary"] = "generalised_wall";
  return scene;
}

}  // namespace

TEST_CASE("generalised wall: wall pressure is the Shepard sum of the fluid's with the hydrostatic term (eq. 27)") {
  auto s = test::make_simulation(adami_scene());
  ParticleSet &p = s->particles();
  // A disturbed fluid state, so that every term of eq. 27 matters.
  for (std::size_t i = 0; i < p.fluid_count(); ++i) p.field("rho")[i] = 1000.0 + 3.0 * std::sin(11.0 * p.field("x")[i]);
  s->refresh();
  s->compute_rates();
  const double *x = p.field("x"), *y = p.field("y"), *rho = p.field("rho"), *pressure = p.field("p");
  const double *volume = p.field("volume"), *mass = p.field("mass");
  const double R = s->context().support_radius, g = -9.81;
  std::size_t wetted = 0;
  for (std::size_t w = p.first(Kind::wall); w < p.persistent_count(); ++w) {
    double shepard = 0, sum = 0;
    for (std::size_t f = 0; f < p.fluid_count(); ++f) {
      const double r = std::hypot(x[w] - x[f], y[w] - y[f]);
      if (r >= R) continue;
      const double W = s->kernel().value(r);
      shepard += W;
      sum += pressure[f] * W + rho[f] * g * (y[w] - y[f]) * W;
    }
    const double expected = shepard > 0 ? sum / shepard : 0.0;
    INFO("wall particle at " << x[w] << ", " << y[w]);
    CHECK(pressure[w] == Approx(expected).epsilon(1e-12).margin(1e-9));
    CHECK(rho[w] == Approx(s->equation_of_state().density(expected)).epsilon(1e-12));  // eq. 28
    CHECK(volume[w] == Approx(mass[w] / rho[w]).epsilon(1e-14));
    wetted += shepard > 0;
  }
  CHECK(wetted > 20);
}

TEST_CASE("generalised wall: the wall under a column at rest carries the column's hydrostatic pressure") {
  json scene = adami_scene();
  scene["fluid"][0] = {{"min", {0, 0}}, {"max", {1, 0.4}}, {"spacing", 0.02}, {"initial_density", "hydrostatic"}};
  auto s = test::make_simulation(scene);
  s->compute_rates();
  const ParticleSet &p = s->particles();
  const double *x = p.field("x"), *y = p.field("y"), *pressure = p.field("p");
  double worst = 0;
  for (std::size_t w = p.first(Kind::wall); w < p.persistent_count(); ++w) {
    if (y[w] < -0.02 || y[w] > 0 || x[w] < 0.2 || x[w] > 0.8) continue;  // first floor layer, off the sides
    worst = std::max(worst, std::abs(pressure[w] - 1000.0 * 9.81 * (0.4 - y[w])) / (1000.0 * 9.81 * 0.4));
  }
  CHECK(worst < 0.02);  // the Shepard sum of a truncated support interpolates to within a few dx
}
