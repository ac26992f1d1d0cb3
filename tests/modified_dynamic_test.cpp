// Modified dynamic boundary particles (mDBC): ghost nodes, the linear extrapolation against a
// direct evaluation and against a hydrostatic column, and a dam break kept in the tank.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>

#include "helpers.hpp"
#include "sphlab/wall_geometry.hpp"

using namespace sphlab;

namespace {

json mdbc_scene() {
  json scene = test::small_scene();
  scene["fluid"][0] = {{"min", {0, 0}}, {"max", {1, 0.4}}, {"spacing", 0.02}, {"initial_density", "hydrostatic"}};
  scene["solids"] = {{{"type", "circle"}, {"center", {0.7, 0.2}}, {"radius", 0.1}}};
  scene["models"]["boundary"] = "modified_dynamic";
  return scene;
}

}  // namespace

TEST_CASE("mDBC ghost nodes mirror wall particles through faces, corners and curved solids") {
  auto s = test::make_simulation(mdbc_scene());
  const ParticleSet &p = s->particles();
  const double *x = p.field("x"), *y = p.field("y");
  const double *gx = p.field(ghost_node_names()[0]), *gy = p.field(ghost_node_names()[1]);
  for (std::size_t w = p.first(Kind::wall); w < p.persistent_count(); ++w) {
    INFO("wall particle at " << x[w] << ", " << y[w]);
    if (x[w] < 0 || x[w] > 1 || y[w] < 0) {  // tank: reflected through each face behind which it lies
      CHECK(gx[w] == Approx(x[w] < 0 ? -x[w] : x[w] > 1 ? 2 - x[w] : x[w]));
      CHECK(gy[w] == Approx(y[w] < 0 ? -y[w] : y[w]));
    } else {  // the circle: on the same ray from the centre, as far outside as the particle is inside
      const double r = std::hypot(x[w] - 0.7, y[w] - 0.2), rg = std::hypot(gx[w] - 0.7, gy[w] - 0.2);
      CHECK(rg - 0.1 == Approx(0.1 - r).margin(1e-12));
      CHECK((x[w] - 0.7) * (gy[w] - 0.2) - (y[w] - 0.2) * (gx[w] - 0.7) == Approx(0.0).margin(1e-12));
      // ... in its layers: (m + 1/2) dx below the circle (dx = 0.02, 3 layers).
      const double m = (0.1 - r) / 0.02 - 0.5;
      CHECK(m == Approx(std::round(m)).margin(1e-9));
      CHECK((m > -0.5 && m < 2.5));
    }
  }
}

TEST_CASE("mDBC wall density is the first-order fit at the ghost node (else Shepard, else rho0), its p and c the EOS's",
          "[threads]") {
  // On 2 threads too: the count of fluid before each position of the cell order, by which the
  // nodes skip stencil rows without fluid, is summed in one chunk per thread.
  const int threads = GENERATE(1, 2);
  INFO("threads " << threads);
  const test::ScopedThreads team(threads);
  json scene = mdbc_scene();
  scene["models"]["viscosity"] = json::array({{{"type", "monaghan_artificial"}, {"alpha", 0.06}}});  // needs c
  auto s = test::make_simulation(scene);
  ParticleSet &p = s->particles();
  for (std::size_t i = 0; i < p.fluid_count(); ++i) p.field("rho")[i] += 0.8 * std::sin(9.0 * p.field("x")[i]);
  s->refresh();
  s->compute_rates();
  const double *x = p.field("x"), *y = p.field("y"), *rho = p.field("rho"), *volume = p.field("volume");
  const double *pressure = p.field("p"), *sound_speed = p.field("c");
  const double *gx = p.field(ghost_node_names()[0]), *gy = p.field(ghost_node_names()[1]);
  const double R = s->context().support_radius;
  const EquationOfState &eos = s->equation_of_state();
  std::size_t fitted = 0, shepard = 0, empty = 0;
  for (std::size_t w = p.first(Kind::wall); w < p.persistent_count(); ++w) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < p.fluid_count(); ++j) {
      const double rx = gx[w] - x[j], ry = gy[w] - y[j], r = std::hypot(rx, ry);
      if (r >= R) continue;
      const double W = s->kernel().value(r), F = s->kernel().gradient_factor(r);
      const Eigen::Vector3d weights(W, F * rx, F * ry), moments(1.0, -rx, -ry);
      A += volume[j] * weights * moments.transpose();
      b += volume[j] * rho[j] * weights;
    }
    double expected = 1000.0;  // rho0, with no fluid neighbour
    if (A(0, 0) == 0) {
      ++empty;
    } else if (std::abs((A / A(0, 0)).determinant()) <= 0.05) {
      expected = b[0] / A(0, 0);
      ++shepard;
    } else {
      const Eigen::Vector3d fit = A.partialPivLu().solve(b);
      expected = fit[0] + (x[w] - gx[w]) * fit[1] + (y[w] - gy[w]) * fit[2];
      ++fitted;
    }
    expected = std::max(1000.0, expected);  // clamp_density
    INFO("wall particle at " << x[w] << ", " << y[w]);
    CHECK(rho[w] == Approx(expected).epsilon(1e-12));
    // The EOS's values to round-off (its update multiplies where pressure() calls pow); a
    // wall at rho0 has p = 0, so the margin is of the pressure scale rho0 c0^2.
    const double scale = 1000.0 * s->context().c0 * s->context().c0;
    CHECK(pressure[w] == Approx(eos.pressure(rho[w])).epsilon(1e-12).margin(1e-13 * scale));
    CHECK(sound_speed[w] == Approx(eos.sound_speed(rho[w])).epsilon(1e-12));
  }
  CHECK(fitted > 100);
  CHECK(shepard > 0);
  CHECK(empty > 0);
}

TEST_CASE("mDBC: walls under a column at rest carry the hydrostatic pressure to 0.1 percent") {
  auto s = test::make_simulation(mdbc_scene());
  s->compute_rates();
  const ParticleSet &p = s->particles();
  const double *x = p.field("x"), *y = p.field("y"), *pressure = p.field("p");
  double worst = 0;
  std::size_t checked = 0;
  for (std::size_t w = p.first(Kind::wall); w < p.persistent_count(); ++w) {
    if (y[w] > 0 || x[w] < 0.1 || x[w] > 0.5) continue;  // floor under the column, off the side and the solid
    worst = std::max(worst, std::abs(pressure[w] - 1000.0 * 9.81 * (0.4 - y[w])) / (1000.0 * 9.81 * 0.4));
    ++checked;
  }
  INFO("worst " << worst);
  CHECK(checked == 3 * 20);
  CHECK(worst < 1e-3);  // a linear field is fitted exactly up to the lattice's round-off
}

TEST_CASE("mDBC keeps the paper's 800-particle dam break in the tank to t = 0.9 s, through the impact", "[long]") {
  const auto out = test::fresh_folder("mdbc_800");
  const auto r = test::run_sphlab("run " + std::string(SPHLAB_SOURCE_DIR) +
                                  "/scenes/dam_break_paper_800_alpha0.06.json --out " + out.string() +
                                  " --set run.t_end=0.9 --set 'models.boundary=\"modified_dynamic\"'"
                                  " --set 'models.observers=[\"energy\"]' -q");
  REQUIRE(r.exit_code == 0);
  const json summary = json::parse(test::read_text(out / "run_summary.json"));
  CHECK(summary["escaped_particles"] == 0);
  CHECK(summary["breaches"].empty());
}
