// Loads on bodies (Simulation::body_loads, observer body_force): the bodies' forces add up to
// the boundary force, and a block on the floor of a column at rest carries the water above it.
#include <catch2/catch.hpp>
#include <cmath>
#include <sstream>

#include "helpers.hpp"

using namespace sphlab;
namespace fs = std::filesystem;

namespace {

constexpr double kH = 0.5, kRhoG = 1000 * 9.81;

/// A 1 m wide column, kH deep at rest (hydrostatic start), with a 0.2 x 0.2 m block on the floor at x 0.4-0.6.
json block_scene(const std::string& boundary) {
  json scene = test::small_scene();
  scene["fluid"][0] = {{"min", {0, 0}}, {"max", {1, kH}}, {"spacing", 0.02}, {"initial_density", "hydrostatic"}};
  scene["solids"] = json::array({{{"type", "box"}, {"min", {0.4, 0}}, {"max", {0.6, 0.2}}}});
  scene["models"]["boundary"] = boundary;
  return scene;
}

}  // namespace

TEST_CASE("the bodies' loads add up to the boundary force") {
  for (const char* boundary : {"dynamic_particles", "generalised_wall"}) {
    auto s = test::make_simulation(block_scene(boundary));
    for (int k = 0; k < 20; ++k) s->advance();
    const auto total = s->compute_boundary_force();
    const auto& loads = s->body_loads();
    REQUIRE(loads.size() == 2);  // the tank and the block
    INFO(boundary);
    for (int d = 0; d < 2; ++d)
      CHECK(loads[0].force[d] + loads[1].force[d] == Approx(total[d]).margin(1e-9 * std::abs(total[1])));
    CHECK(std::abs(loads[1].force[1]) > 0.05 * std::abs(total[1]));  // the block carries a share
  }
}

TEST_CASE("a block on the floor of a column at rest carries the water above it, at its centre line") {
  json scene = block_scene("dynamic_particles");
  scene["models"]["observers"] =
      json::array({{{"type", "body_force"}, {"solid", 0}, {"moment_centre", {0, 0}}}, {{"type", "body_force"}}});
  scene["output"] = {{"interval", 1e-4}};
  scene["run"]["t_end"] = 1e-4;
  const fs::path out = test::fresh_folder("body_force");
  const auto result =
      test::run_sphlab("run " + test::write_scene("body_force", scene).string() + " --out " + out.string() + " -q");
  INFO(result.output);
  REQUIRE(result.exit_code == 0);
  const std::string block = test::read_text(out / "body_force_solid0.csv");
  CHECK(block.rfind("t [s],fx_N,fy_N,mz_Nm\n", 0) == 0);
  std::istringstream lines(block.substr(block.find('\n') + 1));
  double t, fx, fy, mz;
  char comma;
  lines >> t >> comma >> fx >> comma >> fy >> comma >> mz;
  const double weight_above = kRhoG * (kH - 0.2) * 0.2;  // N per metre of depth, downwards on the block
  INFO("block load " << fx << ", " << fy << " N/m, moment " << mz << " N");
  CHECK(fy == Approx(-weight_above).epsilon(0.1));
  CHECK(std::abs(fx) < 0.02 * weight_above);  // the side pressures cancel
  // About the origin: M_z = x F_y - y F_x with the load's line of action at the block's centre line x = 0.5.
  CHECK(mz == Approx(0.5 * fy).epsilon(0.01));
  CHECK(fs::exists(out / "body_force_tank.csv"));
}

TEST_CASE("body_force names a missing solid by its JSON path") {
  json scene = block_scene("dynamic_particles");
  scene["models"]["observers"] = json::array({{{"type", "body_force"}, {"solid", 1}}});
  const auto result = test::run_sphlab("check " + test::write_scene("body_force_bad", scene).string());
  CHECK(result.exit_code == 2);
  CHECK(result.output.find("/models/observers/0/solid") != std::string::npos);
}
