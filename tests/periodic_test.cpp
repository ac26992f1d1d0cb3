// Periodic axes (domain.periodic): wrapping, images, and two analytical flows that need them,
// Taylor-Green (doubly periodic) and start-up Poiseuille (periodic along x, walls in y).
#include <catch2/catch.hpp>
#include <cmath>

#include "helpers.hpp"

using namespace sphlab;

namespace {

json periodic_box(const json& velocity) {
  json scene = test::small_scene();
  scene["domain"] = {{"min", {0, 0}}, {"max", {0.4, 0.4}}, {"walls", json::array()}, {"periodic", {"x", "y"}}};
  scene["fluid"][0] = {{"min", {0, 0}}, {"max", {0.4, 0.4}}, {"spacing", 0.02}, {"velocity", velocity}};
  scene["material"] = {{"gravity", {0, 0}}, {"c0", 10}};
  scene["models"]["viscosity"] = json::array();
  return scene;
}

std::unique_ptr<Simulation> scene_file(const std::string& name, const std::vector<std::string>& overrides) {
  auto s = std::make_unique<Simulation>(load_scene(std::string(SPHLAB_SOURCE_DIR) + "/scenes/" + name, overrides));
  s->initialise();
  return s;
}

}  // namespace

TEST_CASE("a doubly periodic lattice has the full kernel sum everywhere, corners included") {
  auto s = test::make_simulation(periodic_box({0, 0}));
  const auto& p = s->particles();
  const auto rows = test::swept_neighbours(*s);
  const double w0 = s->kernel().value(0);
  double lowest = 1e300, highest = 0;
  for (std::size_t i = 0; i < p.fluid_count(); ++i) {
    double rho = p.field("mass")[i] * w0;
    for (const auto& pair : rows[i]) rho += p.field("mass")[pair.j] * pair.W;
    lowest = std::min(lowest, rho);
    highest = std::max(highest, rho);
  }
  CHECK(highest - lowest < 1e-9 * highest);
  CHECK(lowest == Approx(1000).epsilon(0.01));
  // Images: every particle within one support (2.6 dx) of a face, and of two faces at corners.
  CHECK(p.halo_count() > 0);
  for (std::size_t g = 0; g < p.halo_count(); ++g) CHECK(p.halo_source()[g] < p.fluid_count());
}

TEST_CASE("uniform flow through a periodic box stays uniform and every particle stays inside") {
  auto s = test::make_simulation(periodic_box({1.0, 0.5}));
  for (int k = 0; k < 300; ++k) s->advance();  // 0.03 s: 0.75 and 0.375 spacings
  const auto& p = s->particles();
  double worst_speed = 0, worst_density = 0;
  bool inside = true;
  for (std::size_t i = 0; i < p.fluid_count(); ++i) {
    worst_speed = std::max(worst_speed, std::hypot(p.field("vx")[i] - 1.0, p.field("vy")[i] - 0.5));
    worst_density = std::max(worst_density, std::abs(p.field("rho")[i] - 1000));
    inside &= p.field("x")[i] >= 0 && p.field("x")[i] < 0.4 && p.field("y")[i] >= 0 && p.field("y")[i] < 0.4;
  }
  CHECK(worst_speed < 1e-10);
  CHECK(worst_density < 1e-9);
  CHECK(inside);
}

TEST_CASE("Taylor-Green vortex, Re = 100: max |u| follows exp(-8 pi^2 t / Re) over the first 0.05 s") {
  auto s = scene_file("taylor_green_re100.json", {"models.observers=[]"});
  while (s->time() < 0.05 - 1e-9) s->advance();
  const auto& p = s->particles();
  double max_speed = 0;
  for (std::size_t i = 0; i < p.fluid_count(); ++i)
    max_speed = std::max(max_speed, std::hypot(p.field("vx")[i], p.field("vy")[i]));
  const double exact = std::exp(-8 * M_PI * M_PI * 0.05 / 100);  // 0.961
  CHECK(max_speed == Approx(exact).epsilon(0.01));
}

TEST_CASE("start-up Poiseuille flow follows the series solution of Morris et al. (1997) within 0.5 %") {
  auto s = scene_file("poiseuille_startup.json", {"run.t_end=0.1", "models.observers=[]"});
  while (s->time() < 0.1 - 1e-9) s->advance();
  const auto& p = s->particles();
  // Centre-line speed of the series solution at t = 0.1 s (nu 1e-6, F 2e-4, L 1e-3).
  const double nu = 1e-6, F = 2e-4, L = 1e-3, t = 0.1, y = 0.5 * L;
  double exact = F / (2 * nu) * y * (L - y);
  for (int n = 0; n < 50; ++n) {
    const double m = 2 * n + 1;
    exact -= 4 * F * L * L / (nu * std::pow(M_PI * m, 3)) * std::sin(M_PI * y * m / L) *
             std::exp(-m * m * M_PI * M_PI * nu * t / (L * L));
  }
  double centre = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < p.fluid_count(); ++i)
    if (std::abs(p.field("y")[i] - y) < 0.6 * 2.5e-5) {  // the two rows next to the centre line
      centre += p.field("vx")[i];
      ++count;
    }
  REQUIRE(count > 0);
  centre /= static_cast<double>(count);
  // The rows sit dx/2 off the centre, where u is lower by F dx^2 / (8 nu) (1.6e-8 m/s).
  CHECK(centre == Approx(exact - F * 2.5e-5 * 2.5e-5 / (8 * nu)).epsilon(0.005));
}
