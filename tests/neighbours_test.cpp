#include "sphlab/neighbours.hpp"

#include <omp.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <random>
#include <set>

using namespace sphlab;

namespace {

using PairSet = std::set<std::pair<std::uint32_t, std::uint32_t>>;

ParticleSet make_particles(int dimension, const std::vector<std::array<double, 3>>& points) {
  ParticleSet p(dimension);
  for (int d = 0; d < dimension; ++d) p.add_field(ParticleSet::position_names()[d]);
  p.resize_fluid(points.size());
  auto x = p.vector_field(ParticleSet::position_names());
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int d = 0; d < dimension; ++d) x[d][i] = points[i][d];
  return p;
}

PairSet brute_force(const ParticleSet& p, double radius) {
  PairSet pairs;
  const auto x = p.vector_field(ParticleSet::position_names());
  for (std::size_t i = 0; i < p.total_count(); ++i)
    for (std::size_t j = 0; j < p.total_count(); ++j) {
      if (i == j) continue;
      double r2 = 0;
      for (int d = 0; d < p.dimension(); ++d) r2 += (x[d][i] - x[d][j]) * (x[d][i] - x[d][j]);
      if (r2 < radius * radius) pairs.insert({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
    }
  return pairs;
}

PairSet cell_search(const ParticleSet& p, double radius, std::array<double, 3> lo, std::array<double, 3> hi) {
  CellGrid grid;
  grid.configure(p.dimension(), lo, hi, radius);
  grid.build(p, p.total_count());
  NeighbourList list;
  build_neighbour_list(grid, p, p.total_count(), radius, list);
  PairSet pairs;
  for (std::size_t i = 0; i < list.owner_count(); ++i)
    for (std::uint32_t k = list.offsets[i]; k < list.offsets[i + 1]; ++k)
      pairs.insert({static_cast<std::uint32_t>(i), list.index[k]});
  CHECK(pairs.size() == list.pair_count());  // no duplicates
  return pairs;
}

std::vector<std::array<double, 3>> random_points(std::size_t n, int dimension, double lo, double hi, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<std::array<double, 3>> points(n, {0, 0, 0});
  for (auto& point : points)
    for (int d = 0; d < dimension; ++d) point[d] = u(rng);
  return points;
}

}  // namespace

TEST_CASE("cell search matches brute force on random particles in 2D and 3D") {
  for (int dimension : {2, 3}) {
    INFO("dimension " << dimension);
    const auto p = make_particles(dimension, random_points(dimension == 2 ? 800 : 600, dimension, 0.0, 1.0, 7));
    const double radius = 0.09;
    const auto expected = brute_force(p, radius);
    REQUIRE(expected.size() > 1000);
    CHECK(cell_search(p, radius, {0, 0, 0}, {1, 1, 1}) == expected);
  }
}

TEST_CASE("particles outside the grid bounds are clamped and still found") {
  for (int dimension : {2, 3}) {
    const auto p = make_particles(dimension, random_points(400, dimension, -0.5, 1.5, 11));
    CHECK(cell_search(p, 0.15, {0, 0, 0}, {1, 1, 1}) == brute_force(p, 0.15));
  }
}

TEST_CASE("degenerate inputs") {
  SECTION("no particles") {
    const auto p = make_particles(2, {});
    CHECK(cell_search(p, 0.1, {0, 0, 0}, {1, 1, 1}).empty());
  }
  SECTION("one particle") {
    const auto p = make_particles(3, {{0.5, 0.5, 0.5}});
    CHECK(cell_search(p, 0.1, {0, 0, 0}, {1, 1, 1}).empty());
  }
  SECTION("all particles in one cell") {
    const auto p = make_particles(2, random_points(50, 2, 0.40, 0.45, 3));
    const auto pairs = cell_search(p, 0.1, {0, 0, 0}, {1, 1, 1});
    CHECK(pairs.size() == 50 * 49);
    CHECK(pairs == brute_force(p, 0.1));
  }
  SECTION("particles exactly on cell faces") {
    std::vector<std::array<double, 3>> points;
    for (int i = 0; i <= 10; ++i)
      for (int j = 0; j <= 10; ++j) points.push_back({i * 0.1, j * 0.1, 0});
    const auto p = make_particles(2, points);
    // Radius equal to the lattice step: face neighbours at exactly r are excluded (r < radius).
    CHECK(cell_search(p, 0.1, {0, 0, 0}, {1, 1, 1}) == brute_force(p, 0.1));
    CHECK(cell_search(p, 0.1000001, {0, 0, 0}, {1, 1, 1}) == brute_force(p, 0.1000001));
  }
  SECTION("NaN positions are binned without crashing and find no neighbours") {
    auto points = random_points(20, 2, 0, 1, 5);
    points[3] = {std::nan(""), 0.5, 0};
    const auto p = make_particles(2, points);
    const auto pairs = cell_search(p, 0.3, {0, 0, 0}, {1, 1, 1});
    CHECK(std::none_of(pairs.begin(), pairs.end(), [](auto pr) { return pr.first == 3 || pr.second == 3; }));
  }
}

TEST_CASE("neighbour rows are ordered the same for any thread count") {
  const auto p = make_particles(2, random_points(2000, 2, 0, 1, 13));
  CellGrid grid;
  grid.configure(2, {0, 0, 0}, {1, 1, 1}, 0.05);
  grid.build(p, p.total_count());
  NeighbourList a, b;
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  build_neighbour_list(grid, p, p.total_count(), 0.05, a);
  omp_set_num_threads(2);
  build_neighbour_list(grid, p, p.total_count(), 0.05, b);
  omp_set_num_threads(threads);
  CHECK(a.index == b.index);
  CHECK(a.offsets == b.offsets);
}
