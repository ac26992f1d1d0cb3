// The boundary force (Simulation::compute_boundary_force, observer boundary_force) against the
// fluid's momentum balance, d/dt sum m v - M g = F_boundary, over 10 ms windows of the paper's
// 800-particle dam break, with every boundary model. The fluid's own pair forces cancel
// (symmetric pressure gradient, Monaghan viscosity), so the balance holds only if the force is
// what the model really applies.
#include <catch2/catch.hpp>
#include <cmath>

#include "helpers.hpp"

using namespace sphlab;

namespace {

std::array<double, 3> fluid_momentum(const Simulation& s) {
  const ParticleSet& p = s.particles();
  const auto v = p.vector_field(ParticleSet::velocity_names());
  const double* m = p.field("mass");
  std::array<double, 3> P{0, 0, 0};
  for (int d = 0; d < p.dimension(); ++d)
    for (std::size_t i = 0; i < p.fluid_count(); ++i) P[d] += m[i] * v[d][i];
  return P;
}

/// Worst |dP/dt - M g - mean F| / |mean F| over the windows, to t_end.
double worst_window_residual(const std::string& boundary, double t_end) {
  Simulation s(load_scene(std::string(SPHLAB_SOURCE_DIR) + "/scenes/dam_break_paper_800_alpha0.06.json",
                          {"models.boundary=" + boundary, "models.observers=[]"}));
  s.initialise();
  const double window = 0.01, dt = 1e-4;
  const auto steps_per_window = static_cast<std::size_t>(std::llround(window / dt));
  double mass = 0;
  for (std::size_t i = 0; i < s.particles().fluid_count(); ++i) mass += s.particles().field("mass")[i];
  double worst = 0;
  while (s.time() < t_end - 1e-9) {
    const auto P0 = fluid_momentum(s);
    std::array<double, 3> impulse{0, 0, 0};  // trapezoid of F over the window
    auto F = s.compute_boundary_force();
    for (std::size_t k = 0; k < steps_per_window; ++k) {
      for (int d = 0; d < 2; ++d) impulse[d] += 0.5 * dt * F[d];
      s.advance();
      F = s.compute_boundary_force();
      for (int d = 0; d < 2; ++d) impulse[d] += 0.5 * dt * F[d];
    }
    REQUIRE(s.escaped_count() == 0);  // removal would break the balance
    const auto P1 = fluid_momentum(s);
    double residual2 = 0, force2 = 0;
    for (int d = 0; d < 2; ++d) {
      const double mean_force = impulse[d] / window;
      const double r = (P1[d] - P0[d]) / window - mass * s.context().gravity[d] - mean_force;
      residual2 += r * r;
      force2 += mean_force * mean_force;
    }
    worst = std::max(worst, std::sqrt(residual2 / force2));
  }
  return worst;
}

}  // namespace

TEST_CASE("boundary force matches the fluid's momentum balance within 2 % over 10 ms windows") {
  // To t = 0.1 s: the collapse and the surge along the floor, before the ghost walls' first leak.
  for (const char* boundary :
       {"dynamic_particles", "modified_dynamic", "generalised_wall", "ghost_mirror", "repulsive_force"}) {
    INFO(boundary);
    const double worst = worst_window_residual(std::string("\"") + boundary + "\"", 0.1);
    INFO("worst window residual " << worst);
    CHECK(worst < 0.02);
  }
}

TEST_CASE("boundary_force observer writes the force the boundary applies, without changing the run") {
  json scene = test::small_scene();
  scene["models"]["boundary"] = "dynamic_particles";
  // A layer at rest across the whole tank: the walls carry its weight.
  scene["fluid"][0] = {{"min", {0, 0}}, {"max", {1, 0.2}}, {"spacing", 0.02}, {"initial_density", "hydrostatic"}};
  scene["run"]["t_end"] = 0.01;
  scene["output"] = {{"interval", 0.002}, {"formats", {"csv"}}};
  scene["models"]["observers"] = {"energy", "boundary_force"};
  const auto with = test::fresh_folder("force_with"), without = test::fresh_folder("force_without");
  const auto path = test::write_scene("force", scene);
  REQUIRE(test::run_sphlab("run " + path.string() + " --out " + with.string() + " -q").exit_code == 0);
  REQUIRE(test::run_sphlab("run " + path.string() + " --out " + without.string() +
                           " --set 'models.observers=[\"energy\"]' -q")
              .exit_code == 0);
  CHECK(test::read_text(with / "energy.csv") == test::read_text(without / "energy.csv"));
  const std::string csv = test::read_text(with / "boundary_force.csv");
  CHECK(csv.rfind("t [s],fx_N,fy_N\n", 0) == 0);
  // 500 particles of 0.4 kg.
  const std::string last = csv.substr(csv.rfind('\n', csv.size() - 2) + 1);
  const double fy = std::stod(last.substr(last.rfind(',') + 1));
  CHECK(fy == Approx(500 * 0.4 * 9.81).epsilon(0.02));
}

TEST_CASE("the boundary force of the corrected pressure gradient holds the weight of a tank at rest") {
  // L_i applies after the sweep (finish_sweep): the force of each body's pairs must still get it.
  for (const bool corrected : {false, true}) {
    std::vector<std::string> overrides = {"models.observers=[]"};
    if (corrected) {
      overrides.push_back("models.corrections=[\"kernel_gradient_correction\"]");
      overrides.push_back("models.pressure_gradient={\"type\": \"symmetric\", \"corrected_gradient\": true}");
    }
    Simulation s(load_scene(std::string(SPHLAB_SOURCE_DIR) + "/scenes/hydrostatic_tank.json", overrides));
    s.initialise();
    for (int k = 0; k < 200; ++k) s.advance();
    double mass = 0;
    for (std::size_t i = 0; i < s.particles().fluid_count(); ++i) mass += s.particles().field("mass")[i];
    const auto F = s.compute_boundary_force();  // after a step: the last rates were of another state
    const double weight = -mass * s.context().gravity[1];
    if (corrected) {  // kgc_L stays that of this state: M^-1 of a symmetric M, as its halos' copies
      const ParticleSet& p = s.particles();
      const double *xy = p.field("kgc_L_xy"), *yx = p.field("kgc_L_yx");
      for (std::size_t i = 0; i < p.total_count(); ++i) REQUIRE(xy[i] == yx[i]);
    }
    INFO((corrected ? "corrected" : "plain") << ": F = (" << F[0] << ", " << F[1] << "), weight " << weight);
    CHECK(std::abs(F[1] - weight) < 0.05 * weight);
    CHECK(std::abs(F[0]) < 0.05 * weight);
  }
}
