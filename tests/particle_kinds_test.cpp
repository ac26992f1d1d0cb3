// Particle kinds: persistent fluid and wall ranges, rebuilt halos with roles, removal of
// escaped fluid particles and the integrated state each kind declares.
#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>

#include "helpers.hpp"

using namespace sphlab;

namespace {

ParticleSet numbered_set(std::size_t fluid, std::size_t wall) {
  ParticleSet p(2);
  p.add_field("x");
  p.resize_persistent(fluid, wall);
  for (std::size_t i = 0; i < p.persistent_count(); ++i) p.field("x")[i] = static_cast<double>(i);
  return p;
}

}  // namespace

TEST_CASE("persistent kinds are contiguous ranges with their roles, and halos follow") {
  ParticleSet p = numbered_set(3, 2);
  CHECK(p.first(Kind::fluid) == 0);
  CHECK(p.first(Kind::wall) == 3);
  CHECK(p.persistent_count() == 5);
  for (std::size_t i = 0; i < 5; ++i) CHECK(p.kind()[i] == (i < 3 ? 0 : 1));
  p.resize_halos(2);
  p.copy_particles({4, 1}, 5);  // an image of a wall particle and of a fluid particle
  CHECK(p.kind()[5] == std::uint8_t(Kind::wall));
  CHECK(p.kind()[6] == std::uint8_t(Kind::fluid));
  CHECK(p.halo_source()[0] == 4);
  CHECK(p.field("x")[6] == 1.0);
}

TEST_CASE("removing persistent particles keeps the order of the rest and shifts the wall range") {
  ParticleSet p = numbered_set(4, 3);
  p.resize_halos(2);
  const std::size_t removed = p.remove_persistent({0, 1, 0, 1, 0, 0, 0});
  CHECK(removed == 2);
  CHECK(p.fluid_count() == 2);
  CHECK(p.wall_count() == 3);
  CHECK(p.halo_count() == 0);
  const std::vector<double> expected{0, 2, 4, 5, 6};
  for (std::size_t i = 0; i < expected.size(); ++i) CHECK(p.field("x")[i] == expected[i]);
  for (std::size_t i = 0; i < 5; ++i) CHECK(p.kind()[i] == (i < 2 ? 0 : 1));
}

TEST_CASE("reordering keeps every kind in its range") {
  json scene = test::small_scene();
  scene["models"]["boundary"] = "dynamic_particles";
  auto s = test::make_simulation(scene);
  const ParticleSet& p = s->particles();
  const std::size_t fluid = p.fluid_count(), wall = p.wall_count();
  REQUIRE(wall > 0);
  for (std::size_t k = 0; k < kReorderEvery; ++k) s->advance();  // reorders once
  CHECK(p.fluid_count() == fluid);
  CHECK(p.wall_count() == wall);
  const double* id = p.field("id");
  for (std::size_t i = 0; i < p.persistent_count(); ++i) {
    INFO(i);
    CHECK((id[i] < static_cast<double>(fluid)) == (i < fluid));  // wall ids follow the fluid's
  }
}

TEST_CASE("reordering keeps the halos with their values and renumbers their sources") {
  ParticleSet p = numbered_set(4, 1);
  p.resize_halos(3);
  p.copy_particles({3, 1, 4}, 5);                   // images of fluid 3 and 1, and of the wall particle
  p.halo_source()[2] = ParticleSet::kRemoteSource;  // the last stands for another rank's particle
  p.field("x")[7] = 70.0;
  std::vector<double> scratch;
  const std::uint32_t order[5] = {2, 0, 3, 1, 4};  // old 3 is now 2, old 1 is now 3
  p.permute_persistent(order, scratch);
  REQUIRE(p.halo_count() == 3);
  CHECK(p.halo_source()[0] == 2);
  CHECK(p.halo_source()[1] == 3);
  CHECK(p.halo_source()[2] == ParticleSet::kRemoteSource);
  const double* x = p.field("x");
  for (std::size_t h = 0; h < 2; ++h) {
    INFO(h);
    CHECK(x[5 + h] == x[p.halo_source()[h]]);  // still a copy of its (moved) source
  }
  CHECK(x[7] == 70.0);
  CHECK(p.kind()[7] == static_cast<std::uint8_t>(Kind::wall));  // the roles stay too
}

TEST_CASE("vector and matrix fields are component fields that reordering, removal and halos carry") {
  ParticleSet p(2);
  p.resize_persistent(4, 1);
  const auto n = p.add_vector_field("normal");
  const auto L = p.add_matrix_field("L");
  CHECK(p.has_field("normal_x"));
  CHECK(p.has_field("normal_y"));
  CHECK_FALSE(p.has_field("normal_z"));  // components beyond the dimension are not stored
  CHECK(n[2] == nullptr);
  for (const char* name : {"L_xx", "L_xy", "L_yx", "L_yy"}) CHECK(p.has_field(name));
  CHECK_FALSE(p.has_field("L_xz"));
  for (std::size_t i = 0; i < 5; ++i) {
    n[0][i] = static_cast<double>(i);
    n[1][i] = 10.0 + static_cast<double>(i);
    for (int c = 0; c < 4; ++c) L[3 * (c / 2) + c % 2][i] = 100.0 * static_cast<double>(i) + c;
  }
  std::vector<double> scratch;
  const std::uint32_t order[5] = {2, 0, 3, 1, 4};  // fluid permuted, the wall stays
  p.permute_persistent(order, scratch);
  p.remove_persistent({0, 1, 0, 0, 0});  // drops old particle 0
  p.resize_halos(1);
  p.copy_particles({0}, p.persistent_count());  // an image of old particle 2
  const auto moved = p.matrix_field("L");
  const auto normal = p.vector_field(ParticleSet::vector_component_names("normal"));
  const double expected_old[5] = {2, 3, 1, 4, 2};  // persistent rows, then the halo
  for (std::size_t i = 0; i < 5; ++i) {
    INFO(i);
    const double old = expected_old[i];
    CHECK(normal[0][i] == old);
    CHECK(normal[1][i] == 10.0 + old);
    CHECK(moved[1][i] == 100.0 * old + 1);  // L_xy
    CHECK(moved[3][i] == 100.0 * old + 2);  // L_yx
  }
}

namespace {

/// Counts, for the fluid it acts on, the neighbours of each role it is handed.
class RoleCounter : public PairTerm {
 public:
  explicit RoleCounter(bool fluid_only) : fluid_only_(fluid_only) {}
  bool reads_from(Kind kind) const override { return !fluid_only_ || kind == Kind::fluid; }
  void prepare(const SweepView& view) override { role_ = view.particles.kind(); }
  void accumulate(const PairBlock& block) const override {
    for (std::size_t i = block.first; i < block.last; ++i)
      for (std::uint32_t k = block.begin(i); k < block.end(i); ++k) ++seen[role_[block.j[k]]];
  }
  mutable std::array<std::atomic<std::size_t>, 2> seen{0, 0};  // blocks run concurrently

 private:
  bool fluid_only_;
  const std::uint8_t* role_ = nullptr;
};

}  // namespace

TEST_CASE("a sweep whose terms read only fluid gathers only fluid neighbours") {
  json scene = test::small_scene();
  scene["models"]["boundary"] = "dynamic_particles";
  auto s = test::make_simulation(scene);
  RoleCounter all(false), fluid(true);
  s->sweep({&all});
  s->sweep({&fluid});
  CHECK(all.seen[1] > 0);  // the fluid next to the walls has wall neighbours
  CHECK(fluid.seen[0] == all.seen[0]);
  CHECK(fluid.seen[1] == 0);
  RoleCounter both(true), mixed(false);
  s->sweep({&both, &mixed});  // a term reading every kind shares the sweep: it sees walls
  CHECK(mixed.seen[1] == all.seen[1]);
}

TEST_CASE("a fluid particle that leaves the domain is removed, counted and recorded at once") {
  json scene = test::small_scene();
  scene["run"]["monitor"] = {{"action", "record"}};
  auto s = test::make_simulation(scene);
  ParticleSet& p = s->particles();
  const std::size_t n = p.fluid_count();
  // Particle 7 moves out through the open top within one step.
  p.field("y")[7] = 0.9999;
  p.field("vy")[7] = 10.0;
  s->refresh();
  s->advance();
  CHECK(p.fluid_count() == n - 1);
  CHECK(s->escaped_count() == 1);
  REQUIRE(s->escapes().size() == 1);
  CHECK(s->escapes()[0].step == 1);
  for (std::size_t i = 0; i < p.fluid_count(); ++i) CHECK(p.field("id")[i] != 7.0);
  // The grid holds only what is inside: the step after costs what one without the particle costs.
  CHECK(p.total_count() == p.persistent_count() + p.halo_count());
}

TEST_CASE("a run with escaped particles reports them in run_summary.json and escaped_particles.csv") {
  json scene = test::small_scene();
  scene["fluid"][0]["velocity"] = {0.0, 20.0};  // the block shoots out through the open top
  scene["run"]["t_end"] = 0.06;
  scene["run"]["time_step"]["dt"] = 2e-5;  // c0 = 10 v_max grows with the block's speed
  scene["run"]["monitor"] = {{"action", "record"}};
  const auto path = test::write_scene("escape", scene);
  const auto out = test::fresh_folder("escape_run");
  const auto r = test::run_sphlab("run " + path.string() + " --out " + out.string() + " -q");
  CHECK(r.exit_code == 3);  // finished, but with the left_domain breach recorded
  const json summary = json::parse(test::read_text(out / "run_summary.json"));
  CHECK(summary["verdict"] == "completed with breaches");
  CHECK_THAT(r.output, Catch::Contains("completed with breaches"));
  CHECK(summary["escaped_particles"].get<std::size_t>() > 0);
  CHECK(summary["fluid_particles"].get<std::size_t>() + summary["escaped_particles"].get<std::size_t>() == 100);
  bool recorded = false;
  for (const auto& b : summary["breaches"]) recorded |= b["criterion"] == "left_domain";
  CHECK(recorded);
  const std::string csv = test::read_text(out / "escaped_particles.csv");
  CHECK(csv.rfind("t [s],step,removed,removed_total\n", 0) == 0);
  CHECK_THAT(r.output, Catch::Contains("left the domain and were removed"));
  CHECK_THAT(r.output, Catch::Contains("fluid particle left the domain through the "));  // names the face
}

TEST_CASE("escaped particles in every thread's share are all removed", "[threads]") {
  json scene = test::small_scene();
  scene["run"]["monitor"] = {{"action", "record"}};
  for (const int threads : {1, 2, 3}) {
    INFO(threads << " threads");
    const test::ScopedThreads team(threads);
    auto s = test::make_simulation(scene);
    ParticleSet& p = s->particles();
    const std::size_t n = p.fluid_count();
    REQUIRE(n == 100);
    // Particles 7 and 60 leave through the open top in one step: on 2 or 3 threads they lie
    // in different threads' chunks of the search for the first one outside.
    for (const std::size_t i : {std::size_t{7}, std::size_t{60}}) {
      p.field("y")[i] = 0.9999;
      p.field("vy")[i] = 10.0;
    }
    s->refresh();
    s->advance();
    CHECK(p.fluid_count() == n - 2);
    REQUIRE(s->escapes().size() == 1);
    CHECK(s->escapes()[0].count == 2);
    for (std::size_t i = 0; i < p.fluid_count(); ++i) {
      CHECK(p.field("id")[i] != 7.0);
      CHECK(p.field("id")[i] != 60.0);
    }
  }
}

TEST_CASE("a particle leaving at a reordering step is recorded with the neighbours around it") {
  json scene = test::small_scene();
  scene["domain"]["max"] = {1.0, 0.21};  // the open top just above the block's top row (y = 0.19)
  scene["run"]["monitor"] = {{"action", "record"}};
  auto s = test::make_simulation(scene);
  ParticleSet& p = s->particles();
  for (std::size_t k = 0; k + 1 < kReorderEvery; ++k) s->advance();
  // The top row's particle nearest x = 0.1 (away from the side walls' ghosts) leaves through
  // the top in the next step, the one that reorders the particles first.
  const double *x = p.field("x"), *y = p.field("y");
  std::size_t leaving = 0;
  for (std::size_t i = 0; i < p.fluid_count(); ++i)
    if (y[i] > 0.18 && std::abs(x[i] - 0.1) < std::abs(x[leaving] - 0.1)) leaving = i;
  p.field("y")[leaving] = 0.2099;
  p.field("vy")[leaving] = 10.0;
  s->refresh();
  s->advance();
  REQUIRE(s->steps() % kReorderEvery == 0);
  REQUIRE(s->escaped_count() == 1);
  // The step put the rows in cell order (removal alone keeps the ids increasing): the grid of
  // before names other particles.
  REQUIRE(!std::is_sorted(p.field("id"), p.field("id") + p.fluid_count()));
  const json breaches = s->stability_record()["breaches"];
  REQUIRE(breaches.size() == 1);
  CHECK(breaches[0]["criterion"] == "left_domain");
  // Its neighbours where it left, counted over the particles that stay (none moved since).
  const auto at = breaches[0]["position"].get<std::array<double, 3>>();
  const double R = s->context().support_radius;
  std::size_t expected = 0;
  for (std::size_t j = 0; j < p.total_count(); ++j) {
    const double dx = p.field("x")[j] - at[0], dy = p.field("y")[j] - at[1];
    expected += dx * dx + dy * dy < R * R;
  }
  REQUIRE(expected >= 3);
  CHECK(breaches[0]["neighbours"].get<std::size_t>() == expected);
}

TEST_CASE("known defect: inviscid ghost walls let the fluid through the bottom, and the message says which wall") {
  json scene = test::small_scene();
  scene["models"]["viscosity"] = json::array();  // the default scheme: no viscosity, ghost walls
  scene["fluid"][0]["max"] = {0.3, 0.6};
  scene["run"]["t_end"] = 0.2;
  const auto out = test::fresh_folder("ghost_leak");
  const auto r = test::run_sphlab("run " + test::write_scene("ghost_leak", scene).string() + " --out " + out.string() +
                                  " -q --set models.observers=[]");
  CHECK(r.exit_code == 3);
  CHECK_THAT(r.output, Catch::Contains("through the wall 'bottom' (the boundary model let it through)"));
}

TEST_CASE("kinds declare the integrated state: fluid moves and integrates rho, DBC walls integrate rho") {
  auto ghost = test::make_simulation(test::small_scene());
  CHECK(ghost->state_layout().of(Kind::fluid).moves);
  CHECK(ghost->state_layout().integrates(Kind::fluid, "rho"));
  CHECK_FALSE(ghost->state_layout().integrates(Kind::wall, "rho"));
  json scene = test::small_scene();
  scene["models"]["boundary"] = "dynamic_particles";
  auto dbc = test::make_simulation(scene);
  CHECK_FALSE(dbc->state_layout().of(Kind::wall).moves);
  CHECK(dbc->state_layout().integrates(Kind::wall, "rho"));
}
