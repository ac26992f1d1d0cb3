// run.pair_sweep: the rate terms evaluated each pair once (sweep_pairs_once, the terms' once
// forms, j's shares scattered) against every particle summing all its pairs, on the same
// state; each pair once bit-identical on 1 and 2 threads; where it cannot run, auto falls back
// and each_pair_once is refused naming /run/pair_sweep.
#include <omp.h>

#include <catch2/catch.hpp>
#include <cmath>

#include "helpers.hpp"
#include "sphlab/diagnostics.hpp"
#include "sphlab/threads.hpp"

using namespace sphlab;

namespace {

std::unique_ptr<Simulation> make_simulation(json raw, const std::string& pair_sweep) {
  raw["run"]["pair_sweep"] = pair_sweep;
  auto simulation = std::make_unique<Simulation>(resolve_scene(raw));
  simulation->initialise();
  return simulation;
}

json shipped_scene(const std::string& name) {
  return json::parse(test::read_text(std::filesystem::path(SPHLAB_SOURCE_DIR) / "scenes" / name));
}

/// The fields the rate terms write, by name, on the persistent particles.
std::vector<std::string> rate_field_names(const ParticleSet& p) {
  std::vector<std::string> names = {"drho"};
  for (int d = 0; d < p.dimension(); ++d) {
    names.push_back(ParticleSet::acceleration_names()[d]);
    if (p.has_field(ParticleSet::position_correction_names()[d]))
      names.push_back(ParticleSet::position_correction_names()[d]);
  }
  return names;
}

/// Advances a per-particle run `steps` steps (so that the flow moves), copies its particles into
/// an each-pair-once run of the same scene, evaluates the rates in both and returns, per rate
/// field, the largest difference over the field's largest magnitude on the persistent particles
/// (fluid, and wall particles, which only some terms write). The halos' rows, which no term
/// writes, must be the same in both (and exist where the scene has no wall particles).
/// `once_sweep` (each_pair_once, or auto where the stages before the rates have no once form)
/// must run the rates each pair once. With `wall_speed` > 0 the wall particles move (velocity
/// components up to it, the same in both runs), so that pairs of two walls add to DBC's
/// continuity.
std::map<std::string, double> once_against_per_particle(const json& raw, int steps, const std::string& once_sweep,
                                                        double wall_speed = 0) {
  auto per_particle = make_simulation(raw, "per_particle");
  auto once = make_simulation(raw, once_sweep);
  REQUIRE(!per_particle->pairs_once());
  REQUIRE(once->pairs_once());
  for (int k = 0; k < steps; ++k) per_particle->advance();
  const ParticleSet& from = per_particle->particles();
  ParticleSet& to = once->particles();
  REQUIRE(to.persistent_count() == from.persistent_count());
  for (const std::string& name : from.field_names())
    std::copy_n(from.field(name), from.persistent_count(), to.field(name));
  std::map<std::string, double> differences;
  for (Simulation* s : {per_particle.get(), once.get()}) {
    ParticleSet& p = s->particles();
    for (std::size_t i = p.first(Kind::wall); i < p.persistent_count() && wall_speed > 0; ++i)
      for (int d = 0; d < p.dimension(); ++d)
        p.field(ParticleSet::velocity_names()[d])[i] = wall_speed * std::sin(0.7 * static_cast<double>(i) + d);
    s->refresh();
    s->compute_rates();
  }
  if (wall_speed > 0) {  // the walls still move after the refresh
    const ParticleSet& p = once->particles();
    REQUIRE(p.count(Kind::wall) > 0);
    CHECK(std::abs(p.field("vx")[p.first(Kind::wall)]) > 0);
  }
  for (const std::string& name : rate_field_names(from)) {
    const double *expected = per_particle->particles().field(name), *actual = once->particles().field(name);
    double largest = 0, difference = 0;
    for (std::size_t i = 0; i < from.persistent_count(); ++i) {
      largest = std::max(largest, std::abs(expected[i]));
      difference = std::max(difference, std::abs(actual[i] - expected[i]));
    }
    INFO(name);
    REQUIRE(largest > 0);  // the comparison is not of zeros
    differences[name] = difference / largest;
    const std::size_t first_halo = from.persistent_count(), total = once->particles().total_count();
    REQUIRE(per_particle->particles().total_count() == total);
    if (from.count(Kind::wall) == 0) REQUIRE(total > first_halo);  // ghost and periodic scenes: halos compared
    CHECK(std::equal(expected + first_halo, expected + total, actual + first_halo));
  }
  return differences;
}

/// The paper's 800-particle dam break with the delta-plus SPH composition (the corrected
/// pressure gradient, delta-SPH, laminar viscosity) and particle shifting of `form`: nine
/// fields take shares of j in 2D.
json delta_plus_scene(const char* form) {
  json raw = shipped_scene("dam_break_paper_800_alpha0.06.json");
  raw["models"]["corrections"] =
      json::array({"kernel_gradient_correction", {{"type", "particle_shifting"}, {"form", form}}});
  raw["models"]["density_diffusion"] = json::array({{{"type", "delta_sph"}, {"delta", 0.1}}});
  raw["models"]["pressure_gradient"] = {{"type", "symmetric"}, {"corrected_gradient", true}};
  raw["models"]["viscosity"] = json::array({{{"type", "laminar"}, {"nu", 1e-4}}});
  return raw;
}

void check_agreement(const json& raw, int steps, const std::string& once_sweep = "each_pair_once",
                     double wall_speed = 0) {
  for (const auto& [name, difference] : once_against_per_particle(raw, steps, once_sweep, wall_speed)) {
    INFO(name << ": " << difference);
    CHECK(difference <= 1e-12);
  }
}

}  // namespace

TEST_CASE("each pair once gives the per-particle rates of the paper's dam break (ghost walls, XSPH)") {
  check_agreement(shipped_scene("dam_break_paper_800_alpha0.06.json"), 300);
}

TEST_CASE("each pair once gives the per-particle rates with Monaghan's beta term and XSPH's pair mean density") {
  json raw = shipped_scene("dam_break_paper_800_alpha0.06.json");
  raw["models"]["viscosity"] = json::parse(
      R"([{"type": "monaghan_artificial", "alpha": 0.1, "beta": 0.2}, {"type": "xsph", "density": "pair_mean"}])");
  check_agreement(raw, 300);
}

TEST_CASE("each pair once gives the per-particle rates with delta-SPH in each of its forms") {
  for (const char* form : {"molteni_colagrossi", "fourtakas", "antuono"}) {
    INFO(form);
    json raw = shipped_scene("dam_break_paper_800_alpha0.06.json");
    raw["models"]["viscosity"] = json::array({{{"type", "monaghan_artificial"}, {"alpha", 0.01}}});
    raw["models"]["density_diffusion"] = json::array({{{"type", "delta_sph"}, {"delta", 0.1}, {"form", form}}});
    if (std::string(form) == "antuono")  // the correction and the gradient each pair once too
      raw["models"]["corrections"] = json::array({"kernel_gradient_correction", "renormalised_density_gradient"});
    check_agreement(raw, 300);
  }
}

TEST_CASE("each pair once gives the per-particle rates with the corrected pressure gradient (L_i after the sweep)") {
  json raw = shipped_scene("dam_break_paper_800_alpha0.06.json");
  raw["models"]["corrections"] = json::array({"kernel_gradient_correction"});
  raw["models"]["pressure_gradient"] = {{"type", "symmetric"}, {"corrected_gradient", true}};
  check_agreement(raw, 300);
}

TEST_CASE("each pair once gives the per-particle rates of delta-plus SPH: Fickian shifting, DBC walls, 3D") {
  json walls = delta_plus_scene("delta_plus");  // the corrections act on the wall particles too
  walls["models"]["boundary"] = "dynamic_particles";
  json box = delta_plus_scene("delta_plus");  // 13 fields take shares of j
  box["dimension"] = 3;
  box["domain"] = {
      {"min", {0, 0, 0}}, {"max", {0.3, 0.2, 0.1}}, {"walls", {"left", "right", "bottom", "back", "front"}}};
  box["fluid"] = {{{"min", {0, 0, 0}}, {"max", {0.1, 0.1, 0.1}}, {"spacing", 0.01}}};
  box["material"]["gravity"] = {0, -9.81, 0};
  for (const json& raw : {delta_plus_scene("delta_plus"), delta_plus_scene("fickian"), walls, box}) {
    INFO(raw["models"]["corrections"][1]["form"] << ", " << raw["models"]["boundary"] << ", " << raw["dimension"]
                                                 << "D");
    const auto differences = once_against_per_particle(raw, raw["dimension"] == 3 ? 60 : 300, "each_pair_once");
    REQUIRE(differences.count("vcorr_x") == 1);  // the shift is compared too
    for (const auto& [name, difference] : differences) {
      INFO(name << ": " << difference);
      CHECK(difference <= 1e-12);
    }
  }
}

TEST_CASE("each pair once gives the per-particle rates with wall particles (DBC, mDBC, generalised wall)") {
  // DBC's continuity acts on the wall particles too: they are rows of the sweep for it only.
  for (const char* boundary : {"dynamic_particles", "modified_dynamic", "generalised_wall"}) {
    INFO(boundary);
    json raw = shipped_scene("dam_break_paper_800_alpha0.06.json");
    raw["models"]["boundary"] = boundary;
    check_agreement(raw, 300, "auto");  // mDBC's and the generalised wall's wall state: per particle
  }
}

TEST_CASE("each pair once gives the per-particle rates of DBC's moving walls, and of walls beside periodic images") {
  // Moving walls: pairs of two wall particles add to their continuity (at rest they add 0).
  json raw = shipped_scene("dam_break_paper_800_alpha0.06.json");
  raw["models"]["boundary"] = "dynamic_particles";
  raw["models"]["density_diffusion"] = json::array({{{"type", "delta_sph"}, {"form", "fourtakas"}}});
  check_agreement(raw, 300, "auto", 0.05);
  // The channel's plates of wall particles, periodic along x: the walls' images are halos.
  json channel = shipped_scene("poiseuille_startup.json");
  channel["models"]["boundary"] = "dynamic_particles";
  check_agreement(channel, 50, "auto");
}

TEST_CASE("each pair once gives the per-particle rates with delta-SPH beside wall particles (DBC, mDBC)") {
  // With DBC, continuity adds to the walls' drho and delta-SPH must not: its shares to walls are dropped.
  for (const char* boundary : {"dynamic_particles", "modified_dynamic"})
    for (const char* form : {"molteni_colagrossi", "fourtakas"}) {
      INFO(boundary << ", " << form);
      json raw = shipped_scene("dam_break_paper_800_alpha0.06.json");
      raw["models"]["boundary"] = boundary;
      raw["models"]["viscosity"] = json::array({{{"type", "monaghan_artificial"}, {"alpha", 0.01}}});
      raw["models"]["density_diffusion"] = json::array({{{"type", "delta_sph"}, {"form", form}}});
      check_agreement(raw, 300, "auto");
    }
}

TEST_CASE("each pair once gives the per-particle rates of the Riemann-solver pressure gradient and continuity") {
  // P* is symmetric in i and j; continuity's pressure diffusion changes sign seen from j.
  for (const char* boundary : {"ghost_mirror", "dynamic_particles", "modified_dynamic"})
    for (const bool hydrostatic_correction : {true, false}) {
      INFO(boundary << ", hydrostatic correction " << hydrostatic_correction);
      json raw = shipped_scene("dam_break_paper_800_alpha0.06.json");
      raw["models"]["boundary"] = boundary;
      raw["models"]["viscosity"] = json::array();
      raw["models"]["pressure_gradient"] = {{"type", "riemann"}, {"eta", 3}};
      raw["models"]["density_rate"] = {{"type", "riemann"}, {"hydrostatic_correction", hydrostatic_correction}};
      check_agreement(raw, 300, "auto");
    }
}

TEST_CASE("each pair once gives the per-particle rates in 3D") {
  const json raw = json::parse(R"({
    "name": "once_3d", "dimension": 3,
    "domain": {"min": [0, 0, 0], "max": [0.6, 0.5, 0.3], "walls": ["left", "right", "bottom", "back", "front"]},
    "fluid": [{"min": [0, 0, 0], "max": [0.2, 0.3, 0.3], "spacing": 0.025}],
    "models": {"viscosity": [{"type": "monaghan_artificial", "alpha": 0.06}, {"type": "xsph"}]},
    "run": {"t_end": 1, "time_step": {"type": "fixed", "dt": 1e-4}}})");
  check_agreement(raw, 200);
  json riemann = raw;  // the Riemann-solver terms in 3D, with a z part of gravity in rho0 g . x_ij
  riemann["material"]["gravity"] = {0, -9.81, -2.0};
  riemann["models"]["viscosity"] = json::array();
  riemann["models"]["pressure_gradient"] = {{"type", "riemann"}, {"eta", 3}};
  riemann["models"]["density_rate"] = "riemann";
  check_agreement(riemann, 200);
}

TEST_CASE("each pair once gives the per-particle rates with periodic images and laminar viscosity") {
  for (const char* form : {"morris", "lo_shao"}) {
    INFO(form);
    json raw = shipped_scene("taylor_green_re100.json");
    for (auto& model : raw["models"]["viscosity"])
      if (model.is_object() && model["type"] == "laminar") model["form"] = form;
    check_agreement(raw, 20);
  }
}

TEST_CASE("each pair once is bit-identical on 1 and 2 threads", "[threads]") {
  json walls = shipped_scene("dam_break_paper_800_alpha0.06.json");  // DBC: walls are rows for continuity only
  walls["models"]["boundary"] = "dynamic_particles";
  walls["models"]["density_diffusion"] = json::array({"delta_sph"});
  for (const json& raw : {shipped_scene("dam_break_paper_800_alpha0.06.json"), walls, delta_plus_scene("delta_plus")}) {
    INFO(raw["models"]["boundary"] << ", " << raw["models"].value("corrections", json::array()));
    std::vector<std::vector<double>> fields[2];
    for (int threads = 1; threads <= 2; ++threads) {
      const test::ScopedThreads team(threads);
      auto s = make_simulation(raw, "each_pair_once");
      for (int k = 0; k < 200; ++k) s->advance();
      const ParticleSet& p = s->particles();
      for (const std::string& name : p.field_names())
        fields[threads - 1].emplace_back(p.field(name), p.field(name) + p.persistent_count());
    }
    CHECK(fields[0] == fields[1]);
  }
}

TEST_CASE("a run whose team changes between steps (LoadFollower) is bit-identical to one thread", "[threads]") {
  json walls = shipped_scene("dam_break_paper_800_alpha0.06.json");
  walls["models"]["boundary"] = "dynamic_particles";
  json modified = walls;  // mDBC: its wall-state sweep per particle, per-thread buffers of its own
  modified["models"]["boundary"] = "modified_dynamic";
  for (const json& raw :
       {shipped_scene("dam_break_paper_800_alpha0.06.json"), walls, modified, delta_plus_scene("delta_plus")}) {
    INFO(raw["models"]["boundary"] << ", " << raw["models"].value("corrections", json::array()));
    std::vector<std::vector<double>> fields[2];
    for (int changing = 0; changing <= 1; ++changing) {
      const test::ScopedThreads team(1);
      auto s = make_simulation(raw, "auto");
      for (int k = 0; k < 200; ++k) {
        if (changing) omp_set_num_threads(1 + (k / 7) % 3);  // 1, 2, 3 threads, 7 steps each
        s->advance();
      }
      int flushing = 0;  // threads made as the team grew keep the subnormal mode (run.flush_subnormals)
#pragma omp parallel num_threads(3) reduction(+ : flushing)
      flushing += flush_subnormals_enabled() ? 1 : 0;
      CHECK(flushing == 3);
      const ParticleSet& p = s->particles();
      for (const std::string& name : p.field_names())
        fields[changing].emplace_back(p.field(name), p.field(name) + p.persistent_count());
    }
    CHECK(fields[0] == fields[1]);
  }
}

TEST_CASE("auto falls back to the per-particle sweep where each pair once cannot run, each_pair_once is refused") {
  json corrected = shipped_scene("dam_break_paper_800_alpha0.06.json");
  corrected["models"]["density_rate"] = {{"type", "continuity"}, {"corrected_gradient", true}};
  corrected["models"]["corrections"] = json::array({"kernel_gradient_correction"});
  const std::pair<json, std::string> cases[] = {{corrected, "the term at /models/density_rate"}};
  for (const auto& [raw, reason] : cases) {
    INFO(reason);
    json scene = raw;
    scene["run"]["pair_sweep"] = "auto";
    const Simulation fallback(resolve_scene(scene));
    CHECK(!fallback.pairs_once());
    CHECK_THAT(fallback.pair_sweep_description(), Catch::StartsWith("per_particle (") && Catch::Contains(reason));
    scene["run"]["pair_sweep"] = "each_pair_once";
    try {
      Simulation refused(resolve_scene(scene));
      FAIL("accepted");
    } catch (const InputError& e) {
      const std::string what = e.what();
      CHECK(what.find("/run/pair_sweep") != std::string::npos);
      CHECK(what.find(reason) != std::string::npos);
    }
  }
  json paper = shipped_scene("dam_break_paper_800_alpha0.06.json");
  paper["run"]["pair_sweep"] = "per_particle";
  CHECK(Simulation(resolve_scene(paper)).pair_sweep_description() == "per_particle");
}
