// Dynamic boundary particles (DBC): wall filling, the wall density rate against a direct
// evaluation of the continuity sum, the rho >= rho0 clamp, and the fluid staying in the tank.
#include <catch2/catch.hpp>
#include <cmath>

#include "helpers.hpp"

using namespace sphlab;

namespace {

json dbc_scene() {
  json scene = test::small_scene();
  scene["models"]["boundary"] = "dynamic_particles";
  return scene;
}

}  // namespace

TEST_CASE("DBC fills the tank's wall faces with layers of particles on the fluid lattice, corners included") {
  auto s = test::make_simulation(dbc_scene());
  const ParticleSet& p = s->particles();
  const SceneContext& c = s->context();
  const int layers = static_cast<int>(std::ceil(c.support_radius / c.spacing - 1e-9));
  CHECK(layers == 3);  // cubic spline, h = 1.3 dx: support 2.6 dx
  const std::size_t n = static_cast<std::size_t>(std::llround(1.0 / c.spacing));  // lattice rows in the 1 m tank
  const std::size_t L = static_cast<std::size_t>(layers);
  // Bottom (n x L), left and right (L x n each), the two bottom corners (L x L each).
  CHECK(p.wall_count() == n * L + 2 * L * n + 2 * L * L);
  const double *x = p.field("x"), *y = p.field("y");
  for (std::size_t i = p.first(Kind::wall); i < p.persistent_count(); ++i) {
    const bool behind = x[i] < 0 || x[i] > 1 || y[i] < 0;
    CHECK(behind);
    CHECK(y[i] < 1.0);  // open top: no wall above the domain
    // On the lattice lo + (k + 1/2) dx.
    CHECK(std::abs(std::remainder(x[i] / c.spacing - 0.5, 1.0)) < 1e-9);
    CHECK(std::abs(std::remainder(y[i] / c.spacing - 0.5, 1.0)) < 1e-9);
    CHECK(y[i] > -layers * c.spacing);
  }
}

TEST_CASE("DBC wall density rate is the continuity sum over the wall particle's neighbours") {
  json scene = dbc_scene();
  scene["fluid"][0] = {{"min", {0.4, 0.0}}, {"max", {0.6, 0.1}}, {"spacing", 0.02}};
  scene["models"]["boundary"] = {{"type", "dynamic_particles"}, {"initial_density", "reference"}};
  auto s = test::make_simulation(scene);
  ParticleSet& p = s->particles();
  // Fluid moving down onto the floor, with a varied velocity.
  for (std::size_t i = 0; i < p.fluid_count(); ++i) {
    p.field("vy")[i] = -0.5 - 0.3 * std::sin(7.0 * p.field("x")[i]);
    p.field("vx")[i] = 0.2 * std::cos(5.0 * p.field("y")[i]);
  }
  s->refresh();
  s->compute_rates();
  const double *x = p.field("x"), *y = p.field("y"), *vx = p.field("vx"), *vy = p.field("vy");
  const double *rho = p.field("rho"), *mass = p.field("mass"), *drho = p.field("drho");
  const double R = s->context().support_radius;
  std::size_t checked = 0;
  for (std::size_t w = p.first(Kind::wall); w < p.persistent_count(); ++w) {
    double sum = 0;
    for (std::size_t j = 0; j < p.total_count(); ++j) {
      const double dx = x[w] - x[j], dy = y[w] - y[j], r = std::hypot(dx, dy);
      if (j == w || r >= R) continue;
      const double F = s->kernel().gradient_factor(r);
      sum += mass[j] / rho[j] * ((vx[w] - vx[j]) * dx + (vy[w] - vy[j]) * dy) * F;
    }
    const double expected = rho[w] * sum;  // paper eq. 18, with v_w = 0
    CHECK(drho[w] == Approx(expected).margin(1e-12 * std::abs(expected) + 1e-12));
    checked += expected > 1e-6;
  }
  CHECK(checked > 10);  // walls under the falling block are being compressed
}

TEST_CASE("DBC's wall rows leave out pairs within one body: the continuity sum over all pairs, bodies moving") {
  // The tank and an obstacle on its floor, each translating rigidly at its own velocity: a
  // pair within one body adds v_ij . grad W_ij = 0 (both sweeps leave it out), a pair of the
  // two bodies does not (kept).
  json scene = dbc_scene();
  scene["fluid"][0] = {{"min", {0.2, 0.0}}, {"max", {0.4, 0.1}}, {"spacing", 0.02}};
  scene["solids"] = json::array({{{"type", "box"}, {"min", {0.7, 0.0}}, {"max", {0.8, 0.1}}}});
  scene["models"]["boundary"] = {{"type", "dynamic_particles"}, {"initial_density", "reference"}};
  for (const char* pair_sweep : {"per_particle", "each_pair_once"}) {
    INFO(pair_sweep);
    scene["run"]["pair_sweep"] = pair_sweep;
    auto s = test::make_simulation(scene);
    ParticleSet& p = s->particles();
    double *vx = p.field("vx"), *vy = p.field("vy");
    const double* body = p.field("body");
    for (std::size_t i = 0; i < p.persistent_count(); ++i) {
      const bool wall = i >= p.first(Kind::wall), obstacle = wall && body[i] == 1;
      vx[i] = !wall ? 0.2 * std::cos(5.0 * p.field("y")[i]) : obstacle ? -0.3 : 0.1;
      vy[i] = !wall ? -0.5 - 0.3 * std::sin(7.0 * p.field("x")[i]) : obstacle ? 0.25 : -0.05;
    }
    s->refresh();
    s->compute_rates();
    const double *x = p.field("x"), *y = p.field("y"), *rho = p.field("rho"), *mass = p.field("mass");
    const double* drho = p.field("drho");
    const double R = s->context().support_radius;
    std::size_t checked = 0, by_the_other_body_only = 0;
    for (std::size_t w = p.first(Kind::wall); w < p.persistent_count(); ++w) {
      double sum = 0;
      bool fluid_near = false, other_body_near = false;
      for (std::size_t j = 0; j < p.total_count(); ++j) {  // every pair, those within one body too
        const double dx = x[w] - x[j], dy = y[w] - y[j], r = std::hypot(dx, dy);
        if (j == w || r >= R) continue;
        fluid_near |= j < p.fluid_count();
        other_body_near |= j >= p.fluid_count() && body[j] != body[w];
        sum += mass[j] / rho[j] * ((vx[w] - vx[j]) * dx + (vy[w] - vy[j]) * dy) * s->kernel().gradient_factor(r);
      }
      const double expected = rho[w] * sum;  // paper eq. 18
      CHECK(drho[w] == Approx(expected).epsilon(1e-12).margin(1e-12));
      checked += std::abs(expected) > 1e-6;
      by_the_other_body_only += other_body_near && !fluid_near && std::abs(expected) > 1e-6;
    }
    CHECK(checked > 20);
    CHECK(by_the_other_body_only > 5);  // floor and obstacle press on each other: pairs of two bodies kept
  }
}

TEST_CASE("DBC keeps wall density at or above rho0") {
  auto s = test::make_simulation(dbc_scene());
  ParticleSet& p = s->particles();
  const std::size_t w = p.first(Kind::wall);
  p.field("rho")[w] = 990.0;
  s->refresh();
  CHECK(p.field("rho")[w] == 1000.0);
  CHECK(p.field("p")[w] == Approx(0.0).margin(1e-9));
}

TEST_CASE("DBC hydrostatic start: wall density under the column from rho0 g (top - y), rho0 away from it") {
  auto s = test::make_simulation(dbc_scene());
  const ParticleSet& p = s->particles();
  const SceneContext& c = s->context();
  const double *x = p.field("x"), *y = p.field("y"), *pressure = p.field("p");
  for (std::size_t i = p.first(Kind::wall); i < p.persistent_count(); ++i) {
    const bool under = x[i] < 0.2 + c.support_radius && y[i] < 0.2;
    const double expected = under ? 1000.0 * 9.81 * (0.2 - y[i]) : 0.0;
    INFO("wall particle at " << x[i] << ", " << y[i]);
    CHECK(pressure[i] == Approx(expected).epsilon(1e-9).margin(1e-9));
  }
}

TEST_CASE("DBC keeps the paper's 800-particle dam break in the tank to t = 0.6 s", "[long]") {
  const auto out = test::fresh_folder("dbc_800");
  const auto r = test::run_sphlab("run " + std::string(SPHLAB_SOURCE_DIR) +
                                  "/scenes/dam_break_paper_800_alpha0.06.json --out " + out.string() +
                                  " --set run.t_end=0.6 --set 'models.boundary=\"dynamic_particles\"'"
                                  " --set 'models.observers=[\"energy\"]' -q");
  REQUIRE(r.exit_code == 0);
  const json summary = json::parse(test::read_text(out / "run_summary.json"));
  CHECK(summary["escaped_particles"] == 0);
  CHECK(summary["fluid_particles"] == 800);
  CHECK(summary["breaches"].empty());
}

TEST_CASE("DBC: a resumed run with wall particles continues bit-identically") {
  json scene = dbc_scene();
  scene["run"]["t_end"] = 0.03;
  scene["output"] = {{"interval", 0.01}, {"formats", {"csv"}}, {"checkpoint_every", 0.01}};
  scene["models"]["observers"] = {"energy", {{"type", "snapshots"}, {"include_ghosts", true}}};
  const auto path = test::write_scene("dbc_resume", scene);
  const auto whole = test::fresh_folder("dbc_whole"), parts = test::fresh_folder("dbc_parts");
  REQUIRE(test::run_sphlab("run " + path.string() + " --out " + whole.string() + " -q").exit_code == 0);
  REQUIRE(
      test::run_sphlab("run " + path.string() + " --out " + parts.string() + " --set run.t_end=0.015 -q").exit_code ==
      0);
  REQUIRE(test::run_sphlab("run --resume " + parts.string() + " --set run.t_end=0.03 -q").exit_code == 0);
  CHECK(test::read_text(whole / "energy.csv") == test::read_text(parts / "energy.csv"));
  // include_ghosts writes the wall particles too: their densities resume exactly.
  CHECK(test::read_text(whole / "particles/frame_000003.csv") == test::read_text(parts / "particles/frame_000003.csv"));
}

TEST_CASE("DBC results are bit-identical for 1 and 2 threads", "[threads]") {
  json scene = dbc_scene();
  scene["run"]["t_end"] = 0.02;
  scene["output"] = {{"interval", 0.01}, {"formats", {"csv"}}};
  scene["models"]["observers"] = {{{"type", "snapshots"}, {"include_ghosts", true}}};
  const auto path = test::write_scene("dbc_threads", scene);
  const auto one = test::fresh_folder("dbc_threads_1"), two = test::fresh_folder("dbc_threads_2");
  REQUIRE(test::run_sphlab("run " + path.string() + " --out " + one.string() + " --threads 1 -q").exit_code == 0);
  REQUIRE(test::run_sphlab("run " + path.string() + " --out " + two.string() + " --threads 2 -q").exit_code == 0);
  CHECK(test::read_text(one / "particles/frame_000002.csv") == test::read_text(two / "particles/frame_000002.csv"));
}
