// Integrators on a lone particle under gravity (no neighbours): improved Euler is exact for
// constant acceleration; the paper's literal Euler moves it by v_{n+1} dt + 0.5 g dt^2.
#include <catch2/catch.hpp>

#include "helpers.hpp"

using namespace sphlab;

namespace {
std::unique_ptr<Simulation> falling_particle(const std::string& integrator) {
  json scene = test::small_scene();
  scene["domain"]["walls"] = json::array();
  scene["fluid"][0] = {{"min", {0.5, 0.9}}, {"max", {0.52, 0.92}}, {"spacing", 0.02}, {"velocity", {0.2, 0.0}}};
  scene["models"]["integrator"] = integrator;
  scene["models"]["viscosity"] = json::array();
  return test::make_simulation(scene);
}
}  // namespace

TEST_CASE("improved Euler: exact free fall x = x0 + v0 t + g t^2 / 2") {
  auto s = falling_particle("improved_euler");
  for (int k = 0; k < 100; ++k) s->advance();
  const double t = s->time();
  CHECK(t == Approx(0.01));
  CHECK(s->particles().field("y")[0] == Approx(0.91 - 0.5 * 9.81 * t * t).epsilon(1e-12));
  CHECK(s->particles().field("x")[0] == Approx(0.51 + 0.2 * t).epsilon(1e-12));
  CHECK(s->particles().field("vy")[0] == Approx(-9.81 * t).epsilon(1e-12));
}

TEST_CASE("Euler as written (eqs. 24-30): displacement holds 1.5 g dt^2 per step") {
  auto s = falling_particle("euler");
  const double dt = 1e-4;
  double y = 0.91, v = 0;
  for (int k = 0; k < 100; ++k) {
    s->advance();
    v += -9.81 * dt;
    y += v * dt + 0.5 * -9.81 * dt * dt;
  }
  CHECK(s->particles().field("y")[0] == Approx(y).epsilon(1e-12));
  CHECK(s->particles().field("vy")[0] == Approx(-9.81 * 0.01).epsilon(1e-12));
}

TEST_CASE("symplectic and verlet: exact free fall too (constant acceleration)") {
  for (const char* integrator : {"symplectic", "verlet"}) {
    INFO(integrator);
    auto s = falling_particle(integrator);
    for (int k = 0; k < 100; ++k) s->advance();
    const double t = s->time();
    CHECK(s->particles().field("y")[0] == Approx(0.91 - 0.5 * 9.81 * t * t).epsilon(1e-12));
    CHECK(s->particles().field("x")[0] == Approx(0.51 + 0.2 * t).epsilon(1e-12));
    CHECK(s->particles().field("vy")[0] == Approx(-9.81 * t).epsilon(1e-12));
  }
}

TEST_CASE("verlet keeps v_{n-1} and rho_{n-1} as particle fields and evaluates rates once per step") {
  json scene = test::small_scene();
  scene["models"]["integrator"] = {{"type", "verlet"}, {"euler_every", 40}};
  auto s = test::make_simulation(scene);
  CHECK(s->particles().has_field("verlet_vx"));
  CHECK(s->particles().has_field("verlet_rho"));
  const std::size_t before = s->phase_times().rate_evaluations;
  for (int k = 0; k < 25; ++k) s->advance();
  CHECK(s->phase_times().rate_evaluations - before == 25);
  // After a step, the stored previous velocity is the one the step started from.
  const std::vector<double> vy(s->particles().field("vy"), s->particles().field("vy") + s->particles().fluid_count());
  s->advance();
  const double* previous = s->particles().field("verlet_vy");
  double worst = 0;
  for (std::size_t i = 0; i < vy.size(); ++i) worst = std::max(worst, std::abs(previous[i] - vy[i]));
  CHECK(worst == 0.0);
}

TEST_CASE("cfl: dt follows h / (c + |v|) and sqrt(h / |a|) and the viscous limit") {
  json scene = test::small_scene();
  scene["run"]["time_step"] = {{"type", "cfl"}, {"coefficient", 0.2}};
  auto s = test::make_simulation(scene);
  const double h = s->context().h, c0 = s->context().c0;
  s->advance();  // the first step has no accelerations yet: acoustic limit at rest
  CHECK(s->time() == Approx(0.2 * h / c0).epsilon(1e-9));
  scene["run"]["time_step"] = {{"type", "cfl"}, {"coefficient", 0.2}, {"nu", 1.0}};
  auto viscous = test::make_simulation(scene);
  viscous->advance();
  CHECK(viscous->time() == Approx(0.125 * h * h / 1.0).epsilon(1e-12));
}

namespace {

/// Positions by id of a 100-particle block released in free space (no walls) with a density
/// ripple, after t = 0.01 s with time step dt: the pressure field makes the rates depend on the
/// state, so that no second-order scheme is exact (unlike free fall).
std::vector<double> rippled_block_positions(const std::string& integrator, double dt) {
  json scene = test::small_scene();
  scene["domain"]["walls"] = json::array();
  scene["fluid"][0] = {{"min", {0.4, 0.4}}, {"max", {0.6, 0.6}}, {"spacing", 0.02}};
  scene["models"]["integrator"] = integrator;
  scene["run"]["time_step"] = {{"type", "fixed"}, {"dt", dt}};
  auto s = test::make_simulation(scene);
  ParticleSet& p = s->particles();
  for (std::size_t i = 0; i < p.fluid_count(); ++i)
    p.field("rho")[i] = 1000.0 * (1.0 + 0.01 * std::cos(31.0 * p.field("x")[i]) * std::cos(23.0 * p.field("y")[i]));
  s->refresh();
  const auto steps = static_cast<std::size_t>(std::llround(0.01 / dt));
  for (std::size_t k = 0; k < steps; ++k) s->advance();
  std::vector<double> by_id(2 * p.fluid_count());
  for (std::size_t i = 0; i < p.fluid_count(); ++i) {
    const auto id = static_cast<std::size_t>(p.field("id")[i]);
    by_id[2 * id] = p.field("x")[i];
    by_id[2 * id + 1] = p.field("y")[i];
  }
  return by_id;
}

double max_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0;
  for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, std::abs(a[k] - b[k]));
  return worst;
}

}  // namespace

TEST_CASE("integrators converge at their order on state-dependent rates (dt halving)") {
  // Observed order log2(e(dt) / e(dt/2)) against a reference at dt / 64.
  struct Expected {
    const char* name;
    double order_min, order_max;
  };
  // Verlet: the Euler reset every 40 steps (a first-order step) makes it first order globally
  // at these step counts (100-400 steps: 3-10 resets); measured 1.25 and 1.30.
  for (const Expected& e : {Expected{"euler", 0.8, 1.3}, Expected{"improved_euler", 1.8, 2.3},
                            Expected{"symplectic", 1.8, 2.3}, Expected{"verlet", 0.9, 1.6}}) {
    INFO(e.name);
    const double dt = 1e-4;
    const auto reference = rippled_block_positions(e.name, dt / 64);
    const double e1 = max_difference(rippled_block_positions(e.name, dt), reference);
    const double e2 = max_difference(rippled_block_positions(e.name, dt / 2), reference);
    const double e4 = max_difference(rippled_block_positions(e.name, dt / 4), reference);
    INFO("errors " << e1 << ", " << e2 << ", " << e4);
    CHECK(std::log2(e1 / e2) > e.order_min);
    CHECK(std::log2(e1 / e2) < e.order_max);
    CHECK(std::log2(e2 / e4) > e.order_min);
    CHECK(std::log2(e2 / e4) < e.order_max);
  }
}
