// Pressure probes and wave gauges (plugins/observer/pressure_probe.cpp, wave_gauge.cpp) on
// fields with a known answer: a column at rest started hydrostatically, p = rho0 g (H - y)
// exactly on the particles, with its flat free surface at y = H.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <sstream>

#include "helpers.hpp"

using namespace sphlab;
namespace fs = std::filesystem;

namespace {

constexpr double kH = 0.4, kRhoG = 1000 * 9.81;

/// A 0.4 x 0.4 column at rest (dx 0.02, hydrostatic start) in a 1 x 1 tank with the given observers.
json column_scene(const json& observers) {
  json scene = test::small_scene();
  scene["fluid"][0] = {{"min", {0, 0}}, {"max", {0.4, kH}}, {"spacing", 0.02}, {"initial_density", "hydrostatic"}};
  scene["models"]["observers"] = observers;  // a json array
  scene["output"] = {{"interval", 1e-4}};
  scene["run"]["t_end"] = 1e-4;
  return scene;
}

/// The first data row (t = 0) of FILE, by column name, after running `scene`.
std::map<std::string, double> first_row(const std::string& name, const json& scene, const std::string& file) {
  const fs::path out = test::fresh_folder(name);
  const auto result =
      test::run_sphlab("run " + test::write_scene(name, scene).string() + " --out " + out.string() + " -q");
  INFO(result.output);
  REQUIRE(result.exit_code == 0);
  std::istringstream lines(test::read_text(out / file));
  std::string header, first;
  std::getline(lines, header);
  std::getline(lines, first);
  std::stringstream names(header), cells(first);
  std::map<std::string, double> row;
  for (std::string column, cell; std::getline(names, column, ',') && std::getline(cells, cell, ',');)
    row[column] = std::stod(cell);
  return row;
}

json probes(const std::string& method) {
  return {{"type", "pressure_probe"},
          {"method", method},
          {"positions", {{0, 0.1}, {0, 0.25}, {0.2, 0}, {0.2, 0.2}, {0, 0.003}, {0.8, 0.8}}},
          {"names", {"wall_low", "wall_high", "floor", "inside", "corner", "air"}}};
}

}  // namespace

TEST_CASE("corrected pressure probes read rho0 g (H - y) in a column at rest, on walls, floor and corner") {
  const auto row =
      first_row("probe_corrected", column_scene(json::array({probes("corrected")})), "pressure_probes.csv");
  const double tolerance = 1e-6 * kRhoG * kH;  // linear p: the first-order fit is exact
  CHECK(row.at("wall_low_Pa") == Approx(kRhoG * (kH - 0.1)).margin(tolerance));
  CHECK(row.at("wall_high_Pa") == Approx(kRhoG * (kH - 0.25)).margin(tolerance));
  CHECK(row.at("floor_Pa") == Approx(kRhoG * kH).margin(tolerance));
  CHECK(row.at("inside_Pa") == Approx(kRhoG * (kH - 0.2)).margin(tolerance));
  CHECK(row.at("corner_Pa") == Approx(kRhoG * (kH - 0.003)).margin(tolerance));
  CHECK(row.at("air_Pa") == 0.0);  // dry
}

TEST_CASE("Shepard probes are biased where the wall cuts the support across the gradient") {
  const auto row = first_row("probe_shepard", column_scene(json::array({probes("shepard")})), "pressure_probes.csv");
  // The floor probe averages the fluid above it: low by rho0 g times the weighted mean height.
  const double floor_error = kRhoG * kH - row.at("floor_Pa");
  INFO("floor error " << floor_error << " Pa");
  CHECK(floor_error > 0.01 * kRhoG * kH);
  CHECK(floor_error < 0.1 * kRhoG * kH);  // below one support radius's worth of head (0.052 m)
  // Along a vertical wall the cut is along the gradient's normal: no bias on the lattice.
  CHECK(row.at("wall_low_Pa") == Approx(kRhoG * (kH - 0.1)).epsilon(1e-3));
}

TEST_CASE("a probe's sensor-face mean over a linear field is its centre value") {
  json probe = {{"type", "pressure_probe"},
                {"positions", {{0, 0.2}}},
                {"names", {"face"}},
                {"sensor_size", 0.05},
                {"normal", {1, 0}}};
  const auto row = first_row("probe_face", column_scene(json::array({probe})), "pressure_probes.csv");
  CHECK(row.at("face_Pa") == Approx(kRhoG * (kH - 0.2)).margin(1e-6 * kRhoG * kH));
}

TEST_CASE("wave gauges find a flat free surface at its level, and read 0 where it is dry") {
  json gauge = {{"type", "wave_gauge"}, {"positions", {{0.05}, {0.2}, {0.37}, {0.8}}}};
  const auto row = first_row("gauge_flat", column_scene(json::array({gauge})), "wave_gauges.csv");
  for (const char* name : {"h1_m", "h2_m", "h3_m"}) {
    INFO(name << " = " << row.at(name));
    CHECK(row.at(name) == Approx(kH).margin(0.1 * 0.02));  // a tenth of the spacing
  }
  CHECK(row.at("h4_m") == 0.0);
}

TEST_CASE("probe and gauge input errors name the JSON path") {
  json probe = {{"type", "pressure_probe"}, {"positions", {{0, 0.1}, {0, 0.2}}}, {"names", {"only_one"}}};
  auto scene = column_scene(json::array({probe}));
  auto result = test::run_sphlab("check " + test::write_scene("probe_names", scene).string());
  CHECK(result.exit_code == 2);
  CHECK(result.output.find("/models/observers/0/names") != std::string::npos);
  scene = column_scene(json::array({{{"type", "wave_gauge"}, {"positions", {{0.1, 0.2}}}}}));
  result = test::run_sphlab("check " + test::write_scene("gauge_position", scene).string());
  CHECK(result.exit_code == 2);
  CHECK(result.output.find("/models/observers/0/positions/0") != std::string::npos);
  scene = column_scene(json::array({{{"type", "pressure_probe"}, {"positions", {{0, 0.1}}}, {"sensor_size", 0.01}}}));
  result = test::run_sphlab("check " + test::write_scene("probe_normal", scene).string());
  CHECK(result.exit_code == 2);
  CHECK(result.output.find("/models/observers/0/normal") != std::string::npos);
}

TEST_CASE("a probe with a standoff samples that far along its normal, into the fluid") {
  json probe = {{"type", "pressure_probe"},
                {"positions", {{0.1, 0.0}, {0.0, 0.2}}},
                {"names", {"floor", "wall"}},
                {"normals", {{0, 1}, {1, 0}}},
                {"standoff", 0.05}};
  const auto row = first_row("probe_standoff", column_scene(json::array({probe})), "pressure_probes.csv");
  const double tolerance = 0.01 * kRhoG * kH;
  CHECK(row.at("floor_Pa") == Approx(kRhoG * (kH - 0.05)).margin(tolerance));  // 0.05 m above the floor
  CHECK(row.at("wall_Pa") == Approx(kRhoG * (kH - 0.2)).margin(tolerance));    // beside the wall: same depth
  json bad = probe;
  bad["normals"] = {{0, 1}};
  auto result =
      test::run_sphlab("check " + test::write_scene("probe_normals", column_scene(json::array({bad}))).string());
  CHECK(result.exit_code == 2);
  CHECK(result.output.find("/models/observers/0/normals") != std::string::npos);
  bad.erase("normals");
  result = test::run_sphlab("check " +
                            test::write_scene("probe_standoff_normal", column_scene(json::array({bad}))).string());
  CHECK(result.exit_code == 2);
  CHECK(result.output.find("/models/observers/0/normal") != std::string::npos);
}
