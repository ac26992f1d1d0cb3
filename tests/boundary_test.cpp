#include <catch2/catch.hpp>
#include <cmath>
#include <set>

#include "helpers.hpp"

using namespace sphlab;

namespace {

/// One fluid particle at (x, y) with velocity (u, v) in a 1 x 1 tank; ghosts refreshed.
std::unique_ptr<Simulation> one_particle(double x, double y, double u, double v, const std::string& slip,
                                         const std::string& pressure = "mirror") {
  json scene = test::small_scene();
  scene["fluid"][0] = {{"min", {0.5, 0.5}}, {"max", {0.52, 0.52}}, {"spacing", 0.02}};
  scene["models"]["boundary"] = {{"type", "ghost_mirror"}, {"slip", slip}, {"pressure", pressure}};
  auto simulation = test::make_simulation(scene);
  auto& p = simulation->particles();
  p.field("x")[0] = x;
  p.field("y")[0] = y;
  p.field("vx")[0] = u;
  p.field("vy")[0] = v;
  p.field("rho")[0] = 1002.0;
  simulation->refresh();
  return simulation;
}

struct GhostState {
  double x, y, u, v, p, rho;
};

std::vector<GhostState> ghosts(const Simulation& s) {
  const auto& p = s.particles();
  std::vector<GhostState> list;
  for (std::size_t g = p.fluid_count(); g < p.total_count(); ++g)
    list.push_back(
        {p.field("x")[g], p.field("y")[g], p.field("vx")[g], p.field("vy")[g], p.field("p")[g], p.field("rho")[g]});
  return list;
}

}  // namespace

TEST_CASE("a particle far from walls has no ghosts") {
  auto s = one_particle(0.5, 0.5, 1, 2, "no_slip");
  CHECK(s->particles().halo_count() == 0);
}

TEST_CASE("the ghost search's wall distance is exact at the reach, on the left and right walls") {
  // A particle gets a ghost through a wall when 0 <= distance < reach (2h, about 0.052
  // here). At the reach itself, and one ulp on either side of it, the answer must come from
  // that test, not from the quick interior box that skips most particles.
  const double reach = one_particle(0.5, 0.5, 0, 0, "no_slip")->context().support_radius;
  for (const int side : {0, 1}) {
    const double wall = side == 0 ? 0.0 : 1.0, inward = side == 0 ? 1.0 : -1.0;
    const double at_reach = wall + inward * reach;
    for (const double x : {std::nextafter(at_reach, wall), at_reach, std::nextafter(at_reach, 0.5)}) {
      INFO("side " << side << ", x = " << x);
      auto s = one_particle(x, 0.5, 0, 0, "no_slip");
      const double distance = (x - wall) * inward;
      CHECK(s->particles().halo_count() == (distance >= 0 && distance < reach ? 1u : 0u));
    }
  }
}

TEST_CASE("the ghosts, their sources and their order are the same on 1, 2 and 3 threads", "[threads]") {
  // Each thread searches its share of the fluid and fills its ghosts after those of the
  // threads before it: the halo range must be the serial one. The block fills the corner of
  // the left and bottom walls, so every share has ghosts (side and corner ones).
  std::vector<std::size_t> sources[3];
  std::vector<GhostState> states[3];
  for (int threads = 1; threads <= 3; ++threads) {
    const test::ScopedThreads team(threads);
    auto s = test::make_simulation(test::small_scene());
    const std::size_t first = s->particles().persistent_count();
    const auto& source = s->particles().halo_source();
    for (std::size_t g = 0; g < s->particles().halo_count(); ++g) REQUIRE(source[g] < first);
    sources[threads - 1] = source;
    states[threads - 1] = ghosts(*s);
  }
  REQUIRE(sources[0].size() > 30);
  CHECK(sources[0].front() < 33);  // ghosts from the first of three shares of the 100 particles...
  CHECK(sources[0].back() >= 67);  // ...and from the last
  for (int t = 1; t < 3; ++t) {
    INFO(t + 1 << " threads");
    CHECK(sources[t] == sources[0]);
    REQUIRE(states[t].size() == states[0].size());
    for (std::size_t g = 0; g < states[0].size(); ++g) {
      CHECK(states[t][g].x == states[0][g].x);
      CHECK(states[t][g].y == states[0][g].y);
      CHECK(states[t][g].v == states[0][g].v);
      CHECK(states[t][g].p == states[0][g].p);
    }
  }
}

TEST_CASE("near one wall: mirror position and reversed velocity and equal pressure (eqs. 31-35)") {
  auto s = one_particle(0.03, 0.5, 0.4, -0.7, "no_slip");  // 0.03 < 2h = 0.052 from the left wall
  const auto g = ghosts(*s);
  REQUIRE(g.size() == 1);
  CHECK(g[0].x == Approx(-0.03));
  CHECK(g[0].y == Approx(0.5));
  CHECK(g[0].u == Approx(-0.4));
  CHECK(g[0].v == Approx(0.7));
  CHECK(g[0].p == Approx(s->particles().field("p")[0]));
  CHECK(g[0].p > 0);
  CHECK(g[0].rho == 1002.0);
  CHECK(s->particles().halo_source()[0] == 0);
}

TEST_CASE("free slip reverses only the wall-normal velocity") {
  auto s = one_particle(0.03, 0.5, 0.4, -0.7, "free_slip");
  const auto g = ghosts(*s);
  REQUIRE(g.size() == 1);
  CHECK(g[0].u == Approx(-0.4));
  CHECK(g[0].v == Approx(-0.7));
}

TEST_CASE("near a corner: two side ghosts and a corner ghost through both walls") {
  auto s = one_particle(0.97, 0.02, 0.3, 0.1, "no_slip");  // right wall (x = 1) and floor
  auto g = ghosts(*s);
  REQUIRE(g.size() == 3);
  std::sort(g.begin(), g.end(), [](auto& a, auto& b) { return a.x + 10 * a.y < b.x + 10 * b.y; });
  // corner (1.03, -0.02), floor ghost (0.97, -0.02), right-wall ghost (1.03, 0.02)
  CHECK(g[0].x == Approx(0.97));
  CHECK(g[0].y == Approx(-0.02));
  CHECK(g[1].x == Approx(1.03));
  CHECK(g[1].y == Approx(-0.02));
  CHECK(g[2].x == Approx(1.03));
  CHECK(g[2].y == Approx(0.02));
  for (const auto& ghost : g) {
    CHECK(ghost.u == Approx(-0.3));
    CHECK(ghost.v == Approx(-0.1));
  }
  auto free = ghosts(*one_particle(0.97, 0.02, 0.3, 0.1, "free_slip"));
  std::sort(free.begin(), free.end(), [](auto& a, auto& b) { return a.x + 10 * a.y < b.x + 10 * b.y; });
  CHECK(free[0].u == Approx(0.3));  // floor ghost: tangential kept
  CHECK(free[0].v == Approx(-0.1));
  CHECK(free[1].u == Approx(-0.3));  // corner ghost: both normals reversed
  CHECK(free[1].v == Approx(-0.1));
  CHECK(free[2].u == Approx(-0.3));  // right-wall ghost
  CHECK(free[2].v == Approx(0.1));
}

TEST_CASE("hydrostatic ghost pressure adds rho0 g across the wall") {
  auto s = one_particle(0.5, 0.02, 0, 0, "no_slip", "hydrostatic");
  const auto g = ghosts(*s);
  REQUIRE(g.size() == 1);
  CHECK(g[0].p == Approx(s->particles().field("p")[0] + 1000 * 9.81 * 0.04));
}

TEST_CASE("a uniform lattice at rest gets the full kernel sum up to the wall and corner") {
  json scene = test::small_scene();
  scene["fluid"][0] = {{"min", {0, 0}}, {"max", {0.4, 0.4}}, {"spacing", 0.02}};
  auto s = test::make_simulation(scene);
  const auto& p = s->particles();
  const auto rows = test::swept_neighbours(*s);
  const double w0 = s->kernel().value(0);
  auto summed_density = [&](std::size_t i) {
    double rho = p.field("mass")[i] * w0;
    for (const auto& pair : rows[i]) rho += p.field("mass")[pair.j] * pair.W;
    return rho;
  };
  auto index_of = [](int ix, int iy) { return static_cast<std::size_t>(iy * 20 + ix); };
  const double interior = summed_density(index_of(10, 10));
  CHECK(interior == Approx(1000).epsilon(0.01));
  CHECK(summed_density(index_of(0, 10)) == Approx(interior).epsilon(1e-12));  // left wall
  CHECK(summed_density(index_of(10, 0)) == Approx(interior).epsilon(1e-12));  // floor
  CHECK(summed_density(index_of(0, 0)) == Approx(interior).epsilon(1e-12));   // corner
  CHECK(summed_density(index_of(1, 1)) == Approx(interior).epsilon(1e-12));
}

TEST_CASE("crossing = reflect puts a particle that crossed a wall back and crossing = none does not") {
  for (const char* crossing : {"none", "reflect"}) {
    json scene = test::small_scene();
    scene["fluid"][0] = {{"min", {0.5, 0.5}}, {"max", {0.52, 0.52}}, {"spacing", 0.02}};
    scene["models"]["boundary"] = {{"type", "ghost_mirror"}, {"crossing", crossing}};
    auto s = test::make_simulation(scene);
    auto& p = s->particles();
    p.field("x")[0] = 0.3;
    p.field("y")[0] = -0.004;  // below the floor
    p.field("vx")[0] = 1.0;
    p.field("vy")[0] = -2.0;
    s->refresh();
    if (std::string(crossing) == "reflect") {
      CHECK(p.field("y")[0] == Approx(0.004));
      CHECK(p.field("vy")[0] == Approx(2.0));
      CHECK(p.field("vx")[0] == Approx(1.0));
      CHECK(s->wall_corrections() == 1);
    } else {
      CHECK(p.field("y")[0] == Approx(-0.004));
      CHECK(s->wall_corrections() == 0);
    }
  }
}

TEST_CASE("3D: a particle near three walls gets 3 side, 3 edge and 1 corner ghost") {
  json scene = test::small_scene();
  scene["dimension"] = 3;
  scene["domain"] = {{"min", {0, 0, 0}}, {"max", {1, 1, 1}}, {"walls", {"left", "bottom", "back"}}};
  scene["fluid"][0] = {{"min", {0.5, 0.5, 0.5}}, {"max", {0.52, 0.52, 0.52}}, {"spacing", 0.02}};
  auto s = test::make_simulation(scene);
  auto& p = s->particles();
  p.field("x")[0] = 0.01;
  p.field("y")[0] = 0.02;
  p.field("z")[0] = 0.03;
  s->refresh();
  REQUIRE(p.halo_count() == 7);
  std::set<std::array<long, 3>> positions;
  for (std::size_t g = p.fluid_count(); g < p.total_count(); ++g)
    positions.insert(
        {std::lround(p.field("x")[g] * 100), std::lround(p.field("y")[g] * 100), std::lround(p.field("z")[g] * 100)});
  const std::set<std::array<long, 3>> expected = {{-1, 2, 3},  {1, -2, 3},  {1, 2, -3},  {-1, -2, 3},
                                                  {-1, 2, -3}, {1, -2, -3}, {-1, -2, -3}};
  CHECK(positions == expected);
}
