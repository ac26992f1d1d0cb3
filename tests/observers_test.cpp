// Observers on known states.
#include <catch2/catch.hpp>
#include <cmath>

#include "helpers.hpp"

using namespace sphlab;
namespace fs = std::filesystem;

TEST_CASE("surge front and column height of the initial column are its width and height") {
  json scene = test::small_scene();
  scene["models"]["observers"] = {"surge_front"};
  scene["output"] = {{"interval", 0.005}};
  scene["fluid"][0] = {{"min", {0, 0}}, {"max", {0.2, 0.4}}, {"spacing", 0.02}};
  scene["run"]["t_end"] = 0.01;
  const fs::path out = test::fresh_folder("front");
  REQUIRE(test::run_sphlab("run " + test::write_scene("front", scene).string() + " --out " + out.string() + " -q")
              .exit_code == 0);
  const std::string text = test::read_text(out / "surge_front.csv");
  CHECK(text.rfind("t [s],front [m],column_height [m],T [-],Z [-],tau [-],eta [-]\n0,0.2,0.4,0,1,0,1\n", 0) == 0);
}

TEST_CASE("energy and mean density and wall force of a column at rest (eq. 37 and the hydrostatic force)") {
  json scene = test::small_scene();
  scene["fluid"][0]["initial_density"] = "hydrostatic";
  scene["models"]["boundary"] = {{"pressure", "hydrostatic"}};
  scene["models"]["observers"] = {
      "energy", "mean_density", {{"type", "wall_pressure_integral"}, {"wall", "left"}, {"points", 400}}};
  scene["output"] = {{"interval", 0.005}};
  scene["run"]["t_end"] = 0.005;
  const fs::path out = test::fresh_folder("observers_rest");
  REQUIRE(test::run_sphlab("run " + test::write_scene("rest", scene).string() + " --out " + out.string() + " -q")
              .exit_code == 0);
  const auto row = [&](const std::string& file) {
    std::istringstream lines(test::read_text(out / file));
    std::string header, first;
    std::getline(lines, header);
    std::getline(lines, first);
    std::vector<double> values;
    std::stringstream cells(first);
    for (std::string cell; std::getline(cells, cell, ',');) values.push_back(std::stod(cell));
    return values;
  };
  // 10 x 10 particles of mass 0.4 kg, sum of heights 10 x (0.01 + 0.03 + ... + 0.19) = 10 m.
  const auto energy = row("energy.csv");
  CHECK(energy[1] == 0.0);
  CHECK(energy[2] == Approx(0.4 * 9.81 * 10.0));
  const auto density = row("mean_density.csv");
  // Hydrostatic start: mean rho ~ rho0 (1 + p_mean / (gamma B)), p_mean = rho0 g H / 2, B = c0^2 rho0 / 7.
  const double c0 = 10 * std::sqrt(2 * 9.81 * 0.2), B = c0 * c0 * 1000 / 7;
  CHECK(density[1] == Approx(1000 * (1 + 1000 * 9.81 * 0.1 / B / 7)).epsilon(1e-4));
  // F = rho g H^2 / 2 = 196.2 N/m on the left wall.
  const auto force = row("wall_force_left.csv");
  CHECK(force[1] == Approx(1000 * 9.81 * 0.2 * 0.2 / 2).epsilon(0.05));
  CHECK(force[2] == Approx(1000 * 9.81 * 0.2).epsilon(0.1));  // peak pressure near the floor
}

TEST_CASE("3D column at rest: energy and the force on a side wall") {
  json scene = test::small_scene();
  scene["dimension"] = 3;
  scene["domain"] = {
      {"min", {0, 0, 0}}, {"max", {1, 1, 0.16}}, {"walls", {"left", "right", "bottom", "back", "front"}}};
  scene["fluid"][0] = {
      {"min", {0, 0, 0}}, {"max", {0.16, 0.16, 0.16}}, {"spacing", 0.02}, {"initial_density", "hydrostatic"}};
  scene["models"]["boundary"] = {{"pressure", "hydrostatic"}};
  scene["models"]["observers"] = {"energy", {{"type", "wall_pressure_integral"}, {"wall", "left"}, {"points", 64}}};
  scene["output"] = {{"interval", 0.005}};
  scene["run"]["t_end"] = 0.005;
  const fs::path out = test::fresh_folder("observers_3d");
  REQUIRE(test::run_sphlab("run " + test::write_scene("rest3d", scene).string() + " --out " + out.string() + " -q")
              .exit_code == 0);
  std::istringstream energy(test::read_text(out / "energy.csv")), force(test::read_text(out / "wall_force_left.csv"));
  std::string line;
  std::getline(energy, line);
  std::getline(energy, line);
  // 8 x 8 x 8 particles of 8 g, sum of heights 64 x (0.01 + 0.03 + ... + 0.15) = 64 x 0.64 = 40.96 m.
  CHECK(std::stod(line.substr(line.find(',', line.find(',') + 1) + 1)) == Approx(0.008 * 9.81 * 40.96));
  std::getline(force, line);
  std::getline(force, line);
  // F = rho g H^2 W / 2 on the 0.16 m wide wall (the wall spans the domain, 0.16 m deep).
  CHECK(std::stod(line.substr(line.find(',') + 1)) == Approx(1000 * 9.81 * 0.16 * 0.16 * 0.16 / 2).epsilon(0.06));
}
