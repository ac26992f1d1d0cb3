// Every shipped scene, advanced a few hundred steps, against a reference state stored in
// tests/data/reference_states/ (every 5th particle by id: position, velocity, density).
// The references were written by the engine before the particle-kinds rework (issue 11), so
// the test shows the rework changed no result beyond round-off. Steps run with the scene's
// own integrator, time step and boundary; observers are not run (they do not act on the state).
//
// To re-baseline after a change that is meant to alter results (say why in the commit):
//   SPHLAB_WRITE_REFERENCE_STATES=1 build/tests/sphlab_tests "[reference_states]"
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>

#include "helpers.hpp"

using namespace sphlab;
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kIdStride = 5;
// Relative to the field's scale. The Release build that wrote the references reproduces them
// within 1e-9; the sanitizer build (other optimisation, other fused multiply-adds) differs by
// up to 1.6e-9 after 200 steps (the Poiseuille start-up, whose velocities are ~1e-5 m/s). A
// change of the scheme itself shows orders of magnitude above this.
constexpr double kTolerance = 1e-7;

/// Rows: id, then x.., v.., rho of the particles whose id is a multiple of kIdStride.
std::vector<std::vector<double>> sampled_state(const Simulation& s) {
  const ParticleSet& p = s.particles();
  const int D = p.dimension();
  const auto x = p.vector_field(ParticleSet::position_names());
  const auto v = p.vector_field(ParticleSet::velocity_names());
  const double* rho = p.field("rho");
  const double* id = p.field("id");
  std::vector<std::vector<double>> rows;
  for (std::size_t i = 0; i < p.fluid_count(); ++i) {
    const auto k = static_cast<std::size_t>(id[i]);
    if (k % kIdStride != 0) continue;
    std::vector<double> row{id[i]};
    for (int d = 0; d < D; ++d) row.push_back(x[d][i]);
    for (int d = 0; d < D; ++d) row.push_back(v[d][i]);
    row.push_back(rho[i]);
    rows.push_back(row);
  }
  std::sort(rows.begin(), rows.end());
  return rows;
}

void check_scene(const std::string& name, std::size_t steps, double tolerance = kTolerance) {
  const fs::path scene = fs::path(SPHLAB_SOURCE_DIR) / "scenes" / (name + ".json");
  const fs::path reference = fs::path(SPHLAB_SOURCE_DIR) / "tests/data/reference_states" / (name + ".csv");
  Simulation simulation(load_scene(scene));
  simulation.initialise();
  for (std::size_t k = 0; k < steps; ++k) simulation.advance();
  const auto rows = sampled_state(simulation);
  if (std::getenv("SPHLAB_WRITE_REFERENCE_STATES") != nullptr) {
    std::ofstream out(reference);
    out << "# " << name << " after " << steps << " steps; id, x.., v.., rho\n" << std::setprecision(17);
    for (const auto& row : rows) {
      for (std::size_t c = 0; c < row.size(); ++c) out << (c ? "," : "") << row[c];
      out << "\n";
    }
    WARN("wrote " << reference);
    return;
  }
  std::ifstream in(reference);
  REQUIRE(in.good());
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> expected;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::stod(cell));
    expected.push_back(row);
  }
  REQUIRE(rows.size() == expected.size());
  // Scales per column: the largest magnitude of the column in the reference.
  std::vector<double> scale(expected.front().size(), 0.0);
  for (const auto& row : expected)
    for (std::size_t c = 0; c < row.size(); ++c) scale[c] = std::max(scale[c], std::abs(row[c]));
  double worst = 0;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    REQUIRE(rows[r][0] == expected[r][0]);
    for (std::size_t c = 1; c < rows[r].size(); ++c)
      worst = std::max(worst, std::abs(rows[r][c] - expected[r][c]) / std::max(scale[c], 1e-300));
  }
  INFO(name << ": worst relative difference " << worst);
  CHECK(worst < tolerance);
}

}  // namespace

TEST_CASE("Shipped scenes reproduce their stored reference states", "[reference_states]") {
  // Steps chosen so that each scene has moved visibly (fronts, impacts or vortex decay begun).
  SECTION("paper 800, alpha 0.06") { check_scene("dam_break_paper_800_alpha0.06", 400); }
  SECTION("paper 800, alpha 0.01") { check_scene("dam_break_paper_800_alpha0.01", 400); }
  SECTION("paper 800, XSPH 0.03") { check_scene("dam_break_paper_800_xsph0.03", 400); }
  SECTION("paper 5000") { check_scene("dam_break_paper_5000", 200); }
  SECTION("Koshizuka & Oka") { check_scene("dam_break_koshizuka_oka", 200); }
  SECTION("tall impact") { check_scene("dam_break_tall_impact", 300); }
  SECTION("hydrostatic tank") { check_scene("hydrostatic_tank", 300); }
  SECTION("Taylor-Green") { check_scene("taylor_green_re100", 200); }
  // Pinned when the scene was added (kernel gradient correction, shifting, delta-SPH).
  // The sanitizer build differs by 1.6e-6 here after 200 steps (measured): the correction
  // matrices and shifting amplify the other build's round-off (libm's scalar against vector
  // pow in the EOS). The Release build that wrote the reference matches it bit for bit.
  SECTION("Taylor-Green delta-plus") { check_scene("taylor_green_delta_plus", 200, 1e-5); }
  SECTION("Poiseuille") { check_scene("poiseuille_startup", 200); }
}
