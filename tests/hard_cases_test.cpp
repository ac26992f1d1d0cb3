// Short versions of issue 4's hard cases, asserting the figures measured on them (the long
// runs and their commands are in docs/stability.md).
#include <catch2/catch.hpp>
#include <cmath>

#include "helpers.hpp"

using namespace sphlab;

namespace {

std::unique_ptr<Simulation> scene_file(const std::string& name, const std::vector<std::string>& overrides) {
  auto simulation =
      std::make_unique<Simulation>(load_scene(std::string(SPHLAB_SOURCE_DIR) + "/scenes/" + name, overrides));
  simulation->initialise();
  return simulation;
}

struct TankFigures {
  double bottom_error;  ///< mean p of the bottom row minus rho0 g (H - y), over rho0 g H
  double max_drift;     ///< largest displacement over dx
  std::size_t outside;  ///< particles beyond the walls
};

TankFigures hydrostatic_tank(std::vector<std::string> overrides, double t_end) {
  overrides.push_back("models.observers=[]");
  auto s = scene_file("hydrostatic_tank.json", overrides);
  const ParticleSet& p = s->particles();
  const std::vector<double> x0(p.field("x"), p.field("x") + p.fluid_count());
  const std::vector<double> y0(p.field("y"), p.field("y") + p.fluid_count());
  while (s->time() < t_end - 1e-9) s->advance();
  const double rho0 = 1000, g = 9.81, H = 1.0, dx = 0.04;
  const double *x = p.field("x"), *y = p.field("y"), *pr = p.field("p"), *id = p.field("id");
  TankFigures f{0, 0, 0};
  std::size_t bottom = 0;
  for (std::size_t i = 0; i < p.fluid_count(); ++i) {
    if (y[i] < dx) {
      f.bottom_error += pr[i] - rho0 * g * (H - y[i]);
      ++bottom;
    }
    const auto start = static_cast<std::size_t>(id[i]);  // the solver reorders particles by cell
    f.max_drift = std::max(f.max_drift, std::hypot(x[i] - x0[start], y[i] - y0[start]) / dx);
    f.outside += (x[i] < 0 || x[i] > 2 || y[i] < 0) ? 1 : 0;
  }
  f.bottom_error /= static_cast<double>(bottom) * rho0 * g * H;
  return f;
}

}  // namespace

TEST_CASE("hydrostatic tank for 1 s: hydrostatic ghost pressure holds the water at rest", "[long]") {
  const TankFigures f = hydrostatic_tank({"models.boundary.pressure=hydrostatic"}, 1.0);
  CHECK(std::abs(f.bottom_error) < 0.005);  // measured -0.0003 (1 s), +0.045 over 10 s
  CHECK(f.max_drift < 0.05);                // measured 0.000 (1 s), 1.17 over 10 s
  CHECK(f.outside == 0);
}

// Pins a known defect of the paper's ghost walls (re-baseline from this test's figures when the
// ghost walls change): with P_g = P_i the wall carries no hydrostatic pressure difference.
TEST_CASE("known defect: hydrostatic tank for 1 s, the paper's P_g = P_i ghost walls let the bottom row sink",
          "[long]") {
  const TankFigures f = hydrostatic_tank({"models.boundary.pressure=mirror"}, 1.0);
  CHECK(f.bottom_error == Approx(0.030).margin(0.012));  // measured +0.030 (1 s), +0.40 over 10 s
  CHECK(f.max_drift > 0.05);                             // measured 0.119 dx (1 s), 7.4 over 10 s
  CHECK(f.outside == 0);                                 // the first leaves at 2.36 s
}

// The Riemann-solver continuity diffuses pressure differences; less their hydrostatic part, a
// column at rest keeps its hydrostatic pressure. Measured (1 s, DBC walls): bottom error
// +0.0010 and largest drift 0.57 dx with the correction, -0.066 and 0.81 dx without it; for
// comparison, delta-SPH (Fourtakas) with alpha 0.01 on the same walls: -0.0020 and 0.19 dx.
// Wall particles settle by a fraction of a spacing at the start (the DBC gap), so the drift
// bound is one spacing, not the ghost walls' 0.05.
TEST_CASE("hydrostatic tank for 1 s: the Riemann-solver terms on DBC walls hold the water at rest", "[long]") {
  std::vector<std::string> riemann = {"models.boundary=\"dynamic_particles\"", "models.viscosity=[]",
                                      "models.pressure_gradient=\"riemann\"", "models.density_rate=\"riemann\""};
  const TankFigures corrected = hydrostatic_tank(riemann, 1.0);
  INFO("bottom error " << corrected.bottom_error << ", drift " << corrected.max_drift << " dx");
  CHECK(std::abs(corrected.bottom_error) < 0.01);
  CHECK(corrected.max_drift < 1.0);
  CHECK(corrected.outside == 0);
  riemann.back() = "models.density_rate={\"type\": \"riemann\", \"hydrostatic_correction\": false}";
  const TankFigures uncorrected = hydrostatic_tank(riemann, 1.0);
  INFO("without the correction: bottom error " << uncorrected.bottom_error);
  CHECK(uncorrected.bottom_error < -0.03);  // the diffusion against gravity lowers the bottom pressure
}

namespace {

/// Runs a scene to t_end with the monitor in record mode; returns run_summary.json.
json monitored_run(const std::string& name, const std::vector<std::string>& overrides) {
  const auto out = test::fresh_folder("hard_" + name);
  std::string arguments =
      "run " + std::string(SPHLAB_SOURCE_DIR) + "/scenes/" + name + ".json --out " + out.string() + " -q";
  for (const auto& o : overrides) arguments += " --set '" + o + "'";
  const auto r = test::run_sphlab(arguments);
  REQUIRE((r.exit_code == 0 || r.exit_code == 3));
  return json::parse(test::read_text(out / "run_summary.json"));
}

double first_breach(const json& summary, const std::string& criterion) {
  for (const auto& b : summary["breaches"])
    if (b["criterion"] == criterion) return b["time"];
  return -1;
}

}  // namespace

// Pins a known defect of the ghost walls: the impact drives a particle through the wall (it is
// removed when it leaves the domain). Re-baseline from run_summary.json's left_domain breach.
TEST_CASE(
    "known defect: hard impact, a 4 m column in the 4 m tank loses its first particle through a ghost wall near 0.31 "
    "s",
    "[long]") {
  const json s = monitored_run("dam_break_tall_impact", {"run.t_end=0.35", "models.observers=[]"});
  CHECK(first_breach(s, "left_domain") == Approx(0.307).margin(0.05));  // measured 0.3068 s, left wall
  CHECK(first_breach(s, "not_finite") < 0);
  CHECK(first_breach(s, "density") < 0);  // first density breach measured at 0.60 s
}

TEST_CASE("time step beyond the acoustic limit: Courant 1.16 diverges within 0.06 s, Courant 0.19 does not") {
  const std::vector<std::string> common = {"run.t_end=0.06", "run.time_step.max_courant=10",
                                           "models.observers=[\"energy\"]"};
  auto with = [&](const std::string& dt) {
    auto o = common;
    o.push_back("run.time_step.dt=" + dt);
    return monitored_run("dam_break_paper_800_alpha0.06", o);
  };
  const json unstable = with("1.2e-3");
  CHECK(first_breach(unstable, "energy_rise") == Approx(0.0396).margin(0.01));  // measured 0.0396 s
  CHECK(first_breach(unstable, "density") > 0);
  const json stable = with("2e-4");
  CHECK(stable["breaches"].empty());
}
