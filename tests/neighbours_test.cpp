#include "sphlab/neighbours.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <span>
#include <stdexcept>
#include <thread>

#include "helpers.hpp"
#include "sphlab/interfaces.hpp"
#include "sphlab/pair_pass.hpp"

using namespace sphlab;

namespace {

using PairSet = std::set<std::pair<std::uint32_t, std::uint32_t>>;

ParticleSet make_particles(int dimension, const std::vector<std::array<double, 3>>& points) {
  ParticleSet p(dimension);
  for (int d = 0; d < dimension; ++d) p.add_field(ParticleSet::position_names()[d]);
  p.resize_persistent(points.size());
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

/// A "kernel" that reports the distance: W = r, F = 1, so the sweep's values can be checked.
class DistanceKernel : public Kernel {
 public:
  double support_factor() const override { return 1; }
  double value(double r) const override { return r; }
  double gradient_factor(double) const override { return 1; }
  void evaluate(const double* r2, double* W, double* F, std::size_t n) const override {
    for (std::size_t k = 0; k < n; ++k) {
      W[k] = std::sqrt(r2[k]);
      F[k] = 1;
    }
  }
};

/// Whether pair k of a sweep's block (PairBlock or PairOnceBlock, W from DistanceKernel) holds
/// other values than those of particles i and j: x_ij, r^2 and W = r.
template <class Block>
bool pair_values_wrong(const ParticleSet& p, const Block& block, std::uint32_t k, std::size_t i, std::uint32_t j) {
  const auto x = p.vector_field(ParticleSet::position_names());
  double r2 = 0;
  bool wrong = false;
  for (int d = 0; d < p.dimension(); ++d) {
    r2 += block.dx[d][k] * block.dx[d][k];
    wrong |= block.dx[d][k] != x[d][i] - x[d][j];
  }
  // r^2 may be summed with fused multiply-adds in one build and not in another.
  return wrong || std::abs(r2 - block.r2[k]) > 1e-14 * r2 ||
         std::abs(block.W[k] - std::sqrt(r2)) > 1e-14 * std::sqrt(r2);
}

/// Every particle's neighbour row from sweep_pairs, in order; checks x_ij, r^2 and W per pair.
std::vector<std::vector<std::uint32_t>> sweep_rows(const ParticleSet& p, const CellGrid& grid, double radius) {
  std::vector<std::vector<std::uint32_t>> rows(p.fluid_count());
  SweepScratch scratch;
  const DistanceKernel kernel;
  std::atomic<std::size_t> bad_values{0};
  sweep_pairs(grid, p, 0, p.fluid_count(), radius, kernel, false, scratch, [&](const PairBlock& block) {
    for (std::size_t i = block.first; i < block.last; ++i)
      for (std::uint32_t k = block.begin(i); k < block.end(i); ++k) {
        const std::uint32_t j = block.j[k];
        rows[i].push_back(j);
        bad_values += pair_values_wrong(p, block, k, i, j);
      }
  });
  CHECK(bad_values == 0);
  return rows;
}

PairSet cell_search(const ParticleSet& p, double radius, std::array<double, 3> lo, std::array<double, 3> hi,
                    int subdivisions = 2) {
  CellGrid grid;
  grid.configure(p.dimension(), lo, hi, radius, subdivisions);
  grid.build(p, p.total_count());
  PairSet pairs;
  std::size_t count = 0;
  const auto rows = sweep_rows(p, grid, radius);
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (const std::uint32_t j : rows[i]) {
      pairs.insert({static_cast<std::uint32_t>(i), j});
      ++count;
    }
  CHECK(pairs.size() == count);  // no duplicates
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

/// One label in [0, values) per particle, at random.
std::vector<std::uint8_t> random_labels(std::size_t n, unsigned values, unsigned seed) {
  std::vector<std::uint8_t> labels(n);
  std::mt19937 rng(seed);
  for (auto& label : labels) label = static_cast<std::uint8_t>(rng() % values);
  return labels;
}

}  // namespace

TEST_CASE("cell search matches brute force on random particles in 2D and 3D") {
  for (int dimension : {2, 3}) {
    INFO("dimension " << dimension);
    const auto p = make_particles(dimension, random_points(dimension == 2 ? 800 : 600, dimension, 0.0, 1.0, 7));
    const double radius = 0.09;
    const auto expected = brute_force(p, radius);
    REQUIRE(expected.size() > 1000);
    for (int subdivisions = 1; subdivisions <= CellGrid::kMaxSubdivisions; ++subdivisions) {
      INFO("subdivisions " << subdivisions);  // up to 9 rows of cells per particle in 2D, 81 in 3D
      CHECK(cell_search(p, radius, {0, 0, 0}, {1, 1, 1}, subdivisions) == expected);
    }
  }
  CellGrid grid;
  CHECK_THROWS_WITH(grid.configure(2, {0, 0, 0}, {1, 1, 1}, 0.1, CellGrid::kMaxSubdivisions + 1),
                    Catch::Contains("subdivisions in [1, 4]"));
  CHECK_THROWS(grid.configure(2, {0, 0, 0}, {1, 1, 1}, 0.1, 0));
}

TEST_CASE("a filtered sweep keeps exactly the in-support neighbours with the wanted label") {
  for (int dimension : {2, 3}) {
    INFO("dimension " << dimension);
    const auto p = make_particles(dimension, random_points(dimension == 2 ? 800 : 600, dimension, 0.0, 1.0, 13));
    const double radius = 0.09;
    const auto labels = random_labels(p.total_count(), 3, 5);
    const std::uint8_t wanted = 2;
    PairSet expected;
    for (const auto& pair : brute_force(p, radius))
      if (labels[pair.second] == wanted) expected.insert(pair);
    REQUIRE(expected.size() > 100);  // enough pairs for the check to mean something

    CellGrid grid;
    grid.configure(dimension, {0, 0, 0}, {1, 1, 1}, radius);
    grid.build(p, p.total_count());
    std::vector<std::vector<std::uint32_t>> rows(p.fluid_count());
    SweepScratch scratch;
    const DistanceKernel kernel;
    sweep_pairs(
        grid, p, 0, p.fluid_count(), radius, kernel, false, scratch,
        [&](const PairBlock& block) {
          for (std::size_t i = block.first; i < block.last; ++i)
            for (std::uint32_t k = block.begin(i); k < block.end(i); ++k) rows[i].push_back(block.j[k]);
        },
        SourceFilter{labels.data(), wanted});
    PairSet found;
    for (std::size_t i = 0; i < rows.size(); ++i)
      for (const std::uint32_t j : rows[i]) found.insert({static_cast<std::uint32_t>(i), j});
    CHECK(found == expected);
  }
}

TEST_CASE(
    "every candidate compaction of this build keeps the same pairs, in the same order, with the same values, "
    "gathered from records or field by field") {
  // Each pair as (i, j, x_ij, r^2, v_ij, two gathered fields): the compactions must agree bit
  // for bit (no FMA contraction), and the carried values must be those of j. With v_ij, the
  // two fields are 4 values per pair in 2D (records of 4) and 5 in 3D (records of 8).
  using Record = std::array<double, 11>;
  for (int dimension : {2, 3}) {
    INFO("dimension " << dimension);
    auto p = make_particles(dimension, random_points(dimension == 2 ? 900 : 1400, dimension, 0.0, 1.0, 17));
    for (int d = 0; d < dimension; ++d) p.add_field(ParticleSet::velocity_names()[d]);
    p.add_field("a_scalar");
    p.add_field("b_scalar");
    std::mt19937 rng(23);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const auto v = p.vector_field(ParticleSet::velocity_names());
    double *a_field = p.field("a_scalar"), *b_field = p.field("b_scalar");
    for (std::size_t i = 0; i < p.total_count(); ++i) {
      for (int d = 0; d < dimension; ++d) v[d][i] = u(rng);
      a_field[i] = u(rng);
      b_field[i] = u(rng);
    }
    const std::array<const double*, 2> fields{b_field, a_field};
    const double radius = 0.09;
    const auto labels = random_labels(p.total_count(), 2, 3);
    CellGrid grid;
    grid.configure(dimension, {0, 0, 0}, {1, 1, 1}, radius);
    grid.build(p, p.total_count());
    std::map<std::pair<int, bool>, SweepScratch> scratches;
    for (const bool filtered : {false, true}) {
      for (const bool with_values : {false, true}) {
        INFO("filtered " << filtered << ", with v_ij and fields " << with_values);
        const auto collect = [&](int lanes, bool from_records) {
          // kept across sweeps with and without values
          SweepScratch& scratch = scratches[{lanes, from_records}];
          scratch.compaction_lanes = lanes;
          scratch.gather_from_records = from_records;
          std::vector<std::vector<Record>> rows(p.fluid_count());
          sweep_pairs(
              grid, p, 0, p.fluid_count(), radius, DistanceKernel{}, with_values, scratch,
              [&](const PairBlock& block) {
                const double* a_j = with_values ? block.at_neighbours(a_field) : nullptr;
                const double* b_j = with_values ? block.at_neighbours(b_field) : nullptr;
                for (std::size_t i = block.first; i < block.last; ++i)
                  for (std::uint32_t k = block.begin(i); k < block.end(i); ++k) {
                    Record r{
                        static_cast<double>(i), static_cast<double>(block.j[k]), 0, 0, 0, block.r2[k], 0, 0, 0, 0, 0};
                    for (int d = 0; d < dimension; ++d) {
                      r[2 + d] = block.dx[d][k];
                      if (with_values) r[6 + d] = block.dv[d][k];
                    }
                    if (with_values) {
                      r[9] = a_j[k];
                      r[10] = b_j[k];
                    }
                    rows[i].push_back(r);
                  }
              },
              filtered ? SourceFilter{labels.data(), 1} : SourceFilter{},
              with_values ? std::span<const double* const>(fields) : std::span<const double* const>{});
          std::vector<Record> records;
          for (const auto& row : rows) records.insert(records.end(), row.begin(), row.end());
          return records;
        };
        const std::vector<Record> scalar = collect(1, false);
        PairSet expected, found;  // the scalar compaction against brute force and the fields
        for (const auto& pair : brute_force(p, radius))
          if (!filtered || labels[pair.second] == 1) expected.insert(pair);
        std::size_t wrong_values = 0;
        for (const Record& r : scalar) {
          const auto i = static_cast<std::uint32_t>(r[0]), j = static_cast<std::uint32_t>(r[1]);
          found.insert({i, j});
          if (!with_values) continue;
          for (int d = 0; d < dimension; ++d) wrong_values += r[6 + d] != v[d][i] - v[d][j];
          wrong_values += (r[9] != a_field[j]) + (r[10] != b_field[j]);
        }
        REQUIRE(expected.size() > 1000);
        CHECK(found == expected);
        CHECK(wrong_values == 0);
        for (const int lanes : available_compaction_lanes())
          for (const bool from_records : {false, true}) {
            INFO("lanes " << lanes << ", gathered from records " << from_records);
            CHECK(collect(lanes, from_records) == scalar);
          }
      }
    }
  }
  SweepScratch scratch;
  scratch.compaction_lanes = 2;
  const auto p = make_particles(2, random_points(10, 2, 0.0, 1.0, 1));
  CellGrid grid;
  grid.configure(2, {0, 0, 0}, {1, 1, 1}, 0.1);
  grid.build(p, p.total_count());
  CHECK_THROWS_WITH(
      sweep_pairs(grid, p, 0, p.fluid_count(), 0.1, DistanceKernel{}, false, scratch, [](const PairBlock&) {}),
      Catch::Contains("available_compaction_lanes"));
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
    for (int dimension : {2, 3}) {
      auto points = random_points(40, dimension, 0, 1, 5);
      points[3] = {std::nan(""), 0.5, 0.5};
      points[4] = {0.5, std::nan(""), 0.5};
      if (dimension == 3) points[5] = {0.5, 0.5, std::nan("")};
      const auto p = make_particles(dimension, points);
      const auto pairs = cell_search(p, 0.3, {0, 0, 0}, {1, 1, 1});
      const std::uint32_t last_nan = dimension == 3 ? 5 : 4;
      CHECK(std::none_of(pairs.begin(), pairs.end(), [&](auto pr) {
        return (pr.first >= 3 && pr.first <= last_nan) || (pr.second >= 3 && pr.second <= last_nan);
      }));
      CHECK(pairs == brute_force(p, 0.3));
    }
  }
}

TEST_CASE("neighbour rows are ordered the same for any thread count", "[threads]") {
  const auto p = make_particles(2, random_points(2000, 2, 0, 1, 13));
  CellGrid grid;
  grid.configure(2, {0, 0, 0}, {1, 1, 1}, 0.05);
  grid.build(p, p.total_count());
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto one = sweep_rows(p, grid, 0.05);
  omp_set_num_threads(2);
  const auto two = sweep_rows(p, grid, 0.05);
  omp_set_num_threads(threads);
  CHECK(one == two);
  std::size_t pairs = 0;
  for (const auto& row : one) pairs += row.size();
  CHECK(pairs > 2000 * 5);  // about pi (0.05)^2 2000 = 15.7 per particle
}

/// Whether each thread's blocks (in the order it ran them) follow sweep_pairs' work sharing:
/// first a run of its own share from the front (consecutive, from the share's first block),
/// then only blocks of other shares, from each share's back (decreasing).
bool follows_work_sharing(const std::vector<std::vector<std::size_t>>& order, std::size_t share) {
  for (std::size_t t = 0; t < order.size(); ++t) {
    std::size_t k = 0;
    for (; k < order[t].size() && order[t][k] / share == t; ++k)
      if (order[t][k] != t * share + k) return false;
    std::vector<std::size_t> last_taken(order.size(), SIZE_MAX);
    for (; k < order[t].size(); ++k) {
      const std::size_t b = order[t][k], owner = b / share;
      if (owner == t || b >= last_taken[owner]) return false;
      last_taken[owner] = b;
    }
  }
  return true;
}

TEST_CASE("a sweep runs every block once: each thread its static share first, a slow thread's rest taken by others",
          "[threads]") {
  const auto p = make_particles(2, random_points(3000, 2, 0, 1, 5));
  CellGrid grid;
  grid.configure(2, {0, 0, 0}, {1, 1, 1}, 0.05);
  grid.build(p, p.total_count());
  const std::size_t blocks = (p.fluid_count() + kPairBlockSize - 1) / kPairBlockSize;
  const int threads = omp_get_max_threads(), active_levels = omp_get_max_active_levels();
  omp_set_num_threads(4);
  SweepScratch scratch;
  // The thread that ran each block, how often it ran, the order in which each thread ran its
  // blocks, and the team size.
  std::vector<int> runner(blocks, -1), runs(blocks, 0);
  std::vector<std::vector<std::size_t>> order(4);
  int team = 0;
  const auto sweep = [&](bool slow_thread_0) {
    std::fill(runner.begin(), runner.end(), -1);
    std::fill(runs.begin(), runs.end(), 0);
    for (auto& o : order) o.clear();
    team = 0;
    sweep_pairs(grid, p, 0, p.fluid_count(), 0.05, DistanceKernel{}, false, scratch, [&](const PairBlock& block) {
      const int t = omp_get_thread_num();
      const std::size_t b = block.first / kPairBlockSize;
      if (slow_thread_0 && t == 0 && order[0].empty()) std::this_thread::sleep_for(std::chrono::milliseconds(300));
#pragma omp critical
      {
        runner[b] = t;
        ++runs[b];
        order[static_cast<std::size_t>(t)].push_back(b);
        team = std::max(team, omp_get_num_threads());
      }
    });
  };
  const std::size_t share = blocks / 4;  // blocks % 4 == 0 below, so every share has this size
  REQUIRE(blocks % 4 == 0);
  sweep(true);
  CHECK(std::all_of(runs.begin(), runs.end(), [](int n) { return n == 1; }));
  CHECK(follows_work_sharing(order, share));
  std::size_t taken = 0;  // blocks of thread 0's share that the others ran
  for (std::size_t b = 0; b < share; ++b) taken += runner[b] != 0;
  if (team > 1) CHECK(taken > 0);  // (a team of one where the runtime limits threads)
  sweep(false);
  CHECK(std::all_of(runs.begin(), runs.end(), [](int n) { return n == 1; }));
  CHECK(follows_work_sharing(order, share));
  // A team smaller than the shares: one thread, in a nested region kept inactive; it runs the
  // shares of the absent threads too.
  omp_set_max_active_levels(1);
#pragma omp parallel num_threads(2)
  {
#pragma omp single
    sweep(false);
  }
  CHECK(team == 1);
  CHECK(std::all_of(runs.begin(), runs.end(), [](int n) { return n == 1; }));
  CHECK(follows_work_sharing(order, share));
  omp_set_max_active_levels(active_levels);
  omp_set_num_threads(threads);
}

TEST_CASE("the grid's counting sort is stable and its ranks invert it") {
  const auto p = make_particles(3, random_points(500, 3, -0.2, 1.2, 21));  // some clamped
  CellGrid grid;
  grid.configure(3, {0, 0, 0}, {1, 1, 1}, 0.2);
  grid.build(p, p.total_count());
  const auto& sorted = grid.sorted();
  REQUIRE(sorted.size() == 500);
  for (std::size_t k = 0; k < sorted.size(); ++k) {
    CHECK(grid.rank_of(sorted[k]) == k);
    CHECK(grid.sorted_position(1)[k] == p.field("y")[sorted[k]]);
    if (k > 0) {
      const bool same_cell = grid.cell_of(sorted[k]) == grid.cell_of(sorted[k - 1]);
      CHECK(grid.cell_of(sorted[k]) >= grid.cell_of(sorted[k - 1]));
      if (same_cell) CHECK(sorted[k] > sorted[k - 1]);  // stable: particle order within a cell
    }
  }
  const auto& start = grid.cell_start();
  CHECK(start.front() == 0);
  CHECK(start.back() == 500);
  for (std::size_t k = 0; k < sorted.size(); ++k) {
    const std::uint32_t c = grid.cell_of(sorted[k]);
    CHECK(start[c] <= k);
    CHECK(k < start[c + 1]);
  }
}

TEST_CASE("the count of a role before each position of the cell order, on any thread count", "[threads]") {
  // Roles at random, so that runs of one role start and end at every sort of position.
  const auto p = make_particles(2, random_points(3000, 2, 0.0, 1.0, 5));
  CellGrid grid;
  grid.configure(2, {0, 0, 0}, {1, 1, 0}, 0.05);
  grid.build(p, p.total_count());
  std::mt19937 rng(3);
  std::vector<std::uint8_t> role(p.total_count());
  for (auto& r : role) r = static_cast<std::uint8_t>(rng() % 3);
  const auto& sorted = grid.sorted();
  std::vector<std::uint32_t> expected(sorted.size() + 1, 0);
  for (std::size_t k = 0; k < sorted.size(); ++k) expected[k + 1] = expected[k] + (role[sorted[k]] == 1);
  REQUIRE(expected.back() > 500);
  for (int threads = 1; threads <= 3; ++threads) {
    INFO("threads " << threads);
    const test::ScopedThreads team(threads);
    RoleCountInCellOrder count;
    count.build(grid, role.data(), 1);
    bool all_equal = true;
    for (std::uint32_t k = 0; k <= sorted.size(); ++k) all_equal &= count.before(k) == expected[k];
    CHECK(all_equal);
    // A range holds the role iff one of its particles has it: each single position, and rows of cells.
    std::size_t mismatches = 0;
    for (std::uint32_t k = 0; k < sorted.size(); ++k) mismatches += count.any(k, k + 1) != (role[sorted[k]] == 1);
    CHECK(mismatches == 0);
    const double centre[3] = {0.5, 0.5, 0};
    grid.for_each_candidate_row(centre, [&](std::uint32_t begin, std::uint32_t end) {
      bool holds = false;
      for (std::uint32_t k = begin; k < end; ++k) holds |= role[sorted[k]] == 1;
      CHECK(count.any(begin, end) == holds);
    });
  }
}

TEST_CASE(
    "gather_near finds every particle within the radius of a point (or those of a role), in the cell order, on every "
    "compaction") {
  for (int dimension : {2, 3}) {
    const auto p = make_particles(dimension, random_points(dimension == 2 ? 3000 : 4000, dimension, 0.0, 1.0, 9));
    const double radius = dimension == 2 ? 0.06 : 0.15;
    CellGrid grid;
    grid.configure(dimension, {0, 0, 0}, {1, 1, dimension == 3 ? 1.0 : 0.0}, radius, 2);
    grid.build(p, p.total_count());
    const auto x = p.vector_field(ParticleSet::position_names());
    std::vector<std::uint8_t> role(p.total_count());  // the role on the left only: rows to its right hold none
    for (std::size_t i = 0; i < role.size(); ++i) role[i] = static_cast<std::uint8_t>(x[0][i] < 0.3 && i % 3 == 0);
    RoleCountInCellOrder of_role_1;
    of_role_1.build(grid, role.data(), 1);
    std::size_t fewer = 0;  // searches that left particles out
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-0.05, 1.05);  // points near and beyond the grid's edges too
    for (int trial = 0; trial < 40; ++trial) {
      const double point[3] = {u(rng), u(rng), dimension == 3 ? u(rng) : 0.0};
      std::vector<std::uint32_t> expected, expected_of_role;  // in the cell order
      for (std::uint32_t k = 0; k < grid.sorted().size(); ++k) {
        const std::uint32_t j = grid.sorted()[k];
        double r2 = 0;
        for (int d = 0; d < dimension; ++d) r2 += (point[d] - x[d][j]) * (point[d] - x[d][j]);
        if (r2 < radius * radius) expected.push_back(j);
        if (r2 < radius * radius && role[j] == 1) expected_of_role.push_back(j);
      }
      for (const int lanes : available_compaction_lanes()) {
        INFO("dimension " << dimension << ", trial " << trial << ", lanes " << lanes);
        SweepScratch::Arrays a;
        const std::size_t n = gather_near(grid, point, radius * radius, a, nullptr, lanes);
        CHECK(std::vector<std::uint32_t>(a.j.data(), a.j.data() + n) == expected);
        bool values = true;  // point - x_j and its square, as the sweeps compute them
        for (std::size_t q = 0; q < n; ++q) {
          double r2 = 0;
          for (int d = 0; d < dimension; ++d) {
            values &= a.dx[d][q] == point[d] - x[d][a.j[q]];
            r2 += a.dx[d][q] * a.dx[d][q];
          }
          values &= a.r2[q] == r2;
        }
        CHECK(values);
        // Only the particles of the role, each within the radius, none missed.
        const std::size_t m = gather_near(grid, point, radius * radius, a, &of_role_1, lanes);
        CHECK(std::vector<std::uint32_t>(a.j.data(), a.j.data() + m) == expected_of_role);
        fewer += m < n;
      }
    }
    CHECK(fewer > 0);
  }
}

TEST_CASE("the grid's parallel counting sort gives the serial order on any thread count", "[threads]") {
  // 2000 particles in 40 x 40 cells: 2 and 3 threads split both passes of the sort.
  const auto p = make_particles(2, random_points(2000, 2, 0, 1, 17));
  std::vector<double> keys(p.total_count());
  std::mt19937 random(5);
  for (auto& key : keys) key = std::uniform_real_distribution<double>(0, 1)(random);
  const int threads = omp_get_max_threads();
  for (const double* order_keys : {static_cast<const double*>(nullptr), static_cast<const double*>(keys.data())}) {
    std::vector<std::vector<std::uint32_t>> sorted, starts;
    for (int t : {1, 2, 3}) {
      omp_set_num_threads(t);
      CellGrid grid;
      grid.configure(2, {0, 0, 0}, {1, 1, 1}, 0.05);
      grid.build(p, p.total_count(), order_keys);
      sorted.push_back(grid.sorted());
      starts.push_back(grid.cell_start());
      for (std::size_t k = 0; k < grid.sorted().size(); ++k) CHECK(grid.rank_of(grid.sorted()[k]) == k);
    }
    omp_set_num_threads(threads);
    CHECK(sorted[0] == sorted[1]);
    CHECK(sorted[0] == sorted[2]);
    CHECK(starts[0] == starts[1]);
    CHECK(starts[0] == starts[2]);
  }
}

TEST_CASE("the grid's sort equals a stable sort by cell and order key in a grid of mostly empty lines", "[threads]") {
  // Water in the bottom corner of a tall tank (most lines of cells empty, so a thread's share
  // of the particles covers few lines), some particles clamped, and keys with ties. The
  // threads cut the persistent particles and the halos each into chunks: all persistent, a
  // third of them halos, all halos, and a binned prefix shorter than the persistent range.
  struct Layout {
    double persistent_fraction, binned_fraction;
  };
  for (const int dimension : {2, 3})
    for (const Layout layout : {Layout{1, 1}, Layout{2.0 / 3, 1}, Layout{0, 1}, Layout{2.0 / 3, 0.5}}) {
      const std::size_t all = dimension == 2 ? 3000 : 4000;
      const auto persistent = static_cast<std::size_t>(layout.persistent_fraction * static_cast<double>(all));
      const auto count = static_cast<std::size_t>(layout.binned_fraction * static_cast<double>(all));
      INFO("dimension " << dimension << ", " << persistent << " persistent of " << all << ", " << count << " binned");
      auto points = random_points(all, dimension, -0.05, 0.3, 29);
      for (std::size_t i = 0; i < all; i += 7) points[i][1] = 0.01;  // crowded bottom line
      ParticleSet p(dimension);
      for (int d = 0; d < dimension; ++d) p.add_field(ParticleSet::position_names()[d]);
      p.resize_persistent(persistent, 0);
      p.resize_halos(all - persistent);
      for (std::size_t i = 0; i < all; ++i)
        for (int d = 0; d < dimension; ++d) p.field(ParticleSet::position_names()[d])[i] = points[i][d];
      std::vector<double> keys(all);
      for (std::size_t i = 0; i < all; ++i) keys[i] = static_cast<double>((i * 7919) % 1000);
      const double radius = dimension == 2 ? 0.02 : 0.06;
      const int threads = omp_get_max_threads();
      for (const double* order_keys : {static_cast<const double*>(nullptr), static_cast<const double*>(keys.data())}) {
        CellGrid grid;
        grid.configure(dimension, {0, 0, 0}, {1, 2, 1}, radius);
        std::vector<std::uint32_t> expected(count);
        for (std::uint32_t i = 0; i < count; ++i) expected[i] = i;
        auto cell = [&](std::uint32_t i) {
          std::size_t c = 0;
          for (int d = dimension - 1; d >= 0; --d) c = c * grid.cells(d) + grid.cell_coordinate(d, points[i][d]);
          return c;
        };
        std::stable_sort(expected.begin(), expected.end(), [&](std::uint32_t a, std::uint32_t b) {
          if (cell(a) != cell(b)) return cell(a) < cell(b);
          return order_keys != nullptr && order_keys[a] < order_keys[b];
        });
        for (int t : {1, 2, 3, 4}) {
          omp_set_num_threads(t);
          grid.build(p, count, order_keys);
          CHECK(grid.sorted() == expected);
          const auto& start = grid.cell_start();
          REQUIRE(start.back() == count);
          std::size_t wrong_starts = 0, wrong_ranks = 0;
          for (std::size_t k = 0; k < count; ++k) {
            const std::size_t c = cell(expected[k]);
            wrong_starts += !(start[c] <= k && k < start[c + 1]);
            wrong_ranks += grid.rank_of(expected[k]) != k;
          }
          for (std::size_t c = 0; c + 1 < start.size(); ++c) wrong_starts += start[c] > start[c + 1];
          CHECK(wrong_starts == 0);
          CHECK(wrong_ranks == 0);
        }
        omp_set_num_threads(threads);
      }
    }
}

namespace {

/// What a block's row_groups must be: the groups of four of its longest row (rows of up to 32
/// pairs), else 0.
std::uint32_t longest_row_groups(const std::uint32_t* offsets, std::size_t rows) {
  std::uint32_t longest = 0;
  for (std::size_t r = 0; r < rows; ++r) longest = std::max(longest, offsets[r + 1] - offsets[r]);
  return longest <= 32 ? (longest + 3) / 4 : 0;
}

}  // namespace

TEST_CASE("sweep blocks start at multiples of the block size, on fields that start on cache lines") {
  // So that two threads never write one cache line of a field (false sharing).
  ParticleSet p = make_particles(2, {});
  p.add_field("rho");
  p.resize_persistent(100);
  for (const char* name : {"x", "y", "rho"}) CHECK(reinterpret_cast<std::uintptr_t>(p.field(name)) % 64 == 0);
  auto x = p.vector_field(ParticleSet::position_names());
  for (std::size_t i = 0; i < 100; ++i) {
    x[0][i] = 0.1 * static_cast<double>(i % 10);
    x[1][i] = 0.1 * static_cast<double>(i / 10);
  }
  CellGrid grid;
  grid.configure(2, {0, 0, 0}, {1, 1, 0}, 0.25);
  grid.build(p, p.total_count());
  const DistanceKernel kernel;
  SweepScratch scratch;
  std::vector<std::pair<std::size_t, std::size_t>> blocks;
  bool padding_valid = true;
  sweep_pairs(grid, p, 5, 40, 0.25, kernel, false, scratch, [&](const PairBlock& block) {
    const std::uint32_t pairs = block.end(block.last - 1);
    bool valid = block.row_groups == longest_row_groups(block.offsets, block.last - block.first);
    for (std::size_t k = pairs; k < pairs + pair_padding(block.row_groups); ++k) valid &= block.j[k] == block.first;
#pragma omp critical
    {
      blocks.emplace_back(block.first, block.last);
      padding_valid &= valid;
    }
  });
  std::sort(blocks.begin(), blocks.end());
  static_assert(kPairBlockSize == 16, "the expected blocks below assume 16 particles per block");
  const std::vector<std::pair<std::size_t, std::size_t>> expected{{5, 16}, {16, 32}, {32, 40}};
  CHECK(blocks == expected);
  CHECK(padding_valid);  // the block's first particle: a term's groups of four past a row read fields at j there
  // Each pair once too: the row groups of its half-stencil rows, the padding at its first particle.
  bool once_padding_valid = true;
  std::size_t once_blocks = 0;
  sweep_pairs_once(grid, p, 0.25, p.total_count(), kernel, false, scratch, [&](const PairOnceBlock& block) {
    const std::uint32_t pairs = block.end(block.count - 1);
    bool valid = block.row_groups == longest_row_groups(block.offsets, block.count);
    for (std::size_t k = pairs; k < pairs + pair_padding(block.row_groups); ++k)
      valid &= block.j[k] == block.particles[0];
#pragma omp critical
    {
      ++once_blocks;
      once_padding_valid &= valid;
    }
  });
  CHECK(once_blocks > 0);
  CHECK(once_padding_valid);
}

TEST_CASE("every per-pair array of a sweep block starts on a cache line") {
  // SIMD loops from pair 0 then load and store aligned registers (docs/benchmarks.md,
  // "Scratch alignment and records"). Several sweeps with a growing field count, so that arrays
  // reallocated as the scratch grows are checked too.
  auto p = make_particles(2, random_points(2000, 2, 0.0, 1.0, 5));
  for (int d = 0; d < 2; ++d) p.add_field(ParticleSet::velocity_names()[d]);
  std::vector<const double*> fields;
  for (const char* name : {"a", "b", "c", "d", "e", "f", "g"}) {
    p.add_field(name);
    fields.push_back(p.field(name));
  }
  CellGrid grid;
  grid.configure(2, {0, 0, 0}, {1, 1, 0}, 0.06);
  grid.build(p, p.total_count());
  SweepScratch scratch;
  for (std::size_t count = 1; count <= fields.size(); count += 3) {
    INFO(count << " gathered fields");
    std::atomic<std::size_t> blocks{0}, misaligned{0};
    const auto offset = [](const void* pointer) { return reinterpret_cast<std::uintptr_t>(pointer) % 64; };
    sweep_pairs(
        grid, p, 0, p.fluid_count(), 0.06, DistanceKernel{}, true, scratch,
        [&](const PairBlock& block) {
          std::size_t off = offset(block.j) + offset(block.offsets) + offset(block.r2) + offset(block.W) +
                            offset(block.F) + offset(block.work);
          for (int d = 0; d < 2; ++d) off += offset(block.dx[d]) + offset(block.dv[d]);
          for (std::size_t s = 0; s < block.gathered_count; ++s) off += offset(block.gathered[s]);
          misaligned += off != 0;
          ++blocks;
        },
        {}, std::span<const double* const>(fields.data(), count));
    REQUIRE(blocks > 100);
    CHECK(misaligned == 0);
  }
}

namespace {

/// sweep_pairs_once's bands of several strips wherever the strips are thin enough (0) and
/// never (SIZE_MAX).
constexpr std::size_t kBandings[] = {0, SIZE_MAX};

/// The box of the pairs-once tests' points: in 2D a channel 0.1 wide and 1 tall, so that with
/// the radii of 0.007 below (fewer than 1 / 128) its strips are thin enough for bands of
/// several strips (sweep_bands), at every subdivision; in 3D the unit cube (one-strip bands).
std::array<double, 3> once_box(int dimension) {
  return dimension == 2 ? std::array<double, 3>{0.1, 1, 1} : std::array<double, 3>{1, 1, 1};
}

/// Whether `bands` ran in two colours with a band of more than reach strips (the banded layout).
bool bands_of_several_strips(const SweepBands& bands, int reach) {
  bool longer = false;
  for (std::size_t b = 0; b + 1 < bands.first_strips.size(); ++b)
    longer |= bands.first_strips[b + 1] - bands.first_strips[b] > static_cast<std::uint32_t>(reach);
  return bands.colours == 2 && longer;
}

/// random_points scaled into once_box.
std::vector<std::array<double, 3>> once_points(std::size_t n, int dimension, double lo, double hi, unsigned seed) {
  auto points = random_points(n, dimension, lo, hi, seed);
  const auto box = once_box(dimension);
  for (auto& point : points)
    for (int d = 0; d < dimension; ++d) point[d] *= box[d];
  return points;
}

/// The pairs of sweep_pairs_once, each as (smaller index, larger index), and how many times
/// they came (a set counts each once); checks x_ij, r^2 and W per pair as sweep_rows does.
/// Rows of a sweep whose search was skipped (SweepScratch::Arrays::searches_skipped).
std::size_t searches_skipped(const SweepScratch& scratch) {
  std::size_t skipped = 0;
  for (const auto& a : scratch.per_thread) skipped += a.searches_skipped;
  return skipped;
}

/// Each row particle's neighbours j in the order a sweep gave them.
using RowOrder = std::map<std::uint32_t, std::vector<std::uint32_t>>;

std::pair<PairSet, std::size_t> pairs_once(const ParticleSet& p, const CellGrid& grid, double radius,
                                           std::size_t first_passive, int lanes, std::size_t banded_from,
                                           const std::uint8_t* rigid_body = nullptr, std::size_t* skipped = nullptr,
                                           RowOrder* rows = nullptr) {
  SweepScratch scratch;
  scratch.compaction_lanes = lanes;
  scratch.banded_from = banded_from;
  const DistanceKernel kernel;
  PairSet pairs;
  std::size_t count = 0, bad_values = 0;
  sweep_pairs_once(
      grid, p, radius, first_passive, kernel, false, scratch,
      [&](const PairOnceBlock& block) {
#pragma omp critical(pairs_once_test)
        for (std::size_t b = 0; b < block.count; ++b) {
          const std::uint32_t i = block.particles[b];
          for (std::uint32_t k = block.offsets[b]; k < block.offsets[b + 1]; ++k) {
            const std::uint32_t j = block.j[k];
            pairs.insert({std::min(i, j), std::max(i, j)});
            if (rows != nullptr) (*rows)[i].push_back(j);
            ++count;
            // i comes before j in the cell order
            if (grid.rank_of(i) >= grid.rank_of(j)) ++bad_values;
            bad_values += pair_values_wrong(p, block, k, i, j);
          }
        }
      },
      {}, {}, {}, rigid_body);
  CHECK(bad_values == 0);
  if (skipped != nullptr) *skipped = searches_skipped(scratch);
  return {pairs, count};
}

}  // namespace

TEST_CASE("the pairs-once sweep finds every pair within the radius once, but none of two passive particles",
          "[threads]") {
  for (int dimension : {2, 3}) {
    const std::size_t n = dimension == 2 ? 3000 : 700, first_passive = n * 3 / 4;
    // points beyond the grid too (clamped into its border cells)
    const auto p = make_particles(dimension, once_points(n, dimension, -0.05, 1.05, 21));
    const double radius = dimension == 2 ? 0.007 : 0.15;
    PairSet expected;
    for (const auto& [i, j] : brute_force(p, radius))
      if (i < j && (i < first_passive || j < first_passive)) expected.insert({i, j});
    REQUIRE(expected.size() > 1000);
    for (int subdivisions = 1; subdivisions <= CellGrid::kMaxSubdivisions; ++subdivisions) {
      CellGrid grid;
      grid.configure(dimension, {0, 0, 0}, once_box(dimension), radius, subdivisions);
      grid.build(p, p.total_count());
      for (const int lanes : available_compaction_lanes())
        for (const std::size_t banded_from : kBandings)
          for (int threads = 1; threads <= 3; ++threads) {
            INFO("dimension " << dimension << ", subdivisions " << subdivisions << ", lanes " << lanes
                              << ", banded from " << banded_from << ", threads " << threads);
            const test::ScopedThreads team(threads);
            const auto [pairs, count] = pairs_once(p, grid, radius, first_passive, lanes, banded_from);
            CHECK(count == pairs.size());  // no pair twice
            CHECK(pairs == expected);
          }
    }
  }
}

TEST_CASE("both sweeps leave out the pairs within one rigid body and keep every other pair") {
  // Labels at random (neighbours of every sort everywhere), and by region along the last axis
  // (body 1, body 2, none), whose insides have stencils of one body: their searches are skipped.
  for (const bool regions : {false, true})
    for (int dimension : {2, 3}) {
      INFO("dimension " << dimension << (regions ? ", bodies by region" : ", bodies at random"));
      const std::size_t n = dimension == 2 ? 3000 : 700, first_passive = n * 3 / 4;
      const auto p = make_particles(dimension, once_points(n, dimension, 0, 1, 17));
      const double radius = dimension == 2 ? 0.007 : 0.15;
      auto bodies = random_labels(p.total_count(), 3, 11);  // 0: of no rigid body
      if (regions) {
        const double* last_axis = p.field(ParticleSet::position_names()[dimension - 1]);
        for (std::size_t i = 0; i < p.total_count(); ++i)
          bodies[i] = last_axis[i] < 0.35 ? 1 : last_axis[i] < 0.65 ? 2 : 0;
      }
      const auto apart = [&](std::uint32_t i, std::uint32_t j) { return bodies[i] == 0 || bodies[i] != bodies[j]; };
      PairSet per_particle, once;
      std::size_t left_out = 0;
      for (const auto& [i, j] : brute_force(p, radius)) {
        left_out += !apart(i, j);
        if (i < p.fluid_count() && apart(i, j)) per_particle.insert({i, j});
        if (i < j && apart(i, j) && (i < first_passive || j < first_passive)) once.insert({i, j});
      }
      REQUIRE(left_out > 1000);  // labels shared by neighbours: the filter has work
      CellGrid grid;
      grid.configure(dimension, {0, 0, 0}, once_box(dimension), radius);
      grid.build(p, p.total_count());
      // Each compaction's rows in the scalar one's order (the filters run inside the compactions).
      RowOrder scalar_once, scalar_rows;
      {
        const int lanes = 1;
        pairs_once(p, grid, radius, first_passive, lanes, 0, bodies.data(), nullptr, &scalar_once);
        SweepScratch scratch;
        scratch.compaction_lanes = lanes;
        sweep_pairs(
            grid, p, 0, p.fluid_count(), radius, DistanceKernel{}, false, scratch,
            [&](const PairBlock& block) {
#pragma omp critical(rigid_sweep_test)
              for (std::size_t i = block.first; i < block.last; ++i)  // rows with pairs, as below
                if (block.end(i) > block.begin(i))
                  scalar_rows[static_cast<std::uint32_t>(i)].assign(block.j + block.begin(i), block.j + block.end(i));
            },
            {}, {}, bodies.data());
      }
      for (const int lanes : available_compaction_lanes()) {
        INFO("lanes " << lanes);
        std::size_t skipped_once = 0;
        RowOrder once_rows;
        const auto [pairs, count] =
            pairs_once(p, grid, radius, first_passive, lanes, 0, bodies.data(), &skipped_once, &once_rows);
        CHECK(count == pairs.size());
        CHECK(pairs == once);
        CHECK(once_rows == scalar_once);
        if (regions) CHECK(skipped_once > n / 10);  // the regions' insides
        SweepScratch scratch;
        scratch.compaction_lanes = lanes;
        const DistanceKernel kernel;
        PairSet found;
        RowOrder rows;
        std::size_t wrong_distance = 0;
        const auto x = p.vector_field(ParticleSet::position_names());
        sweep_pairs(
            grid, p, 0, p.fluid_count(), radius, kernel, false, scratch,
            [&](const PairBlock& block) {
#pragma omp critical(rigid_sweep_test)
              for (std::size_t i = block.first; i < block.last; ++i)
                for (std::uint32_t k = block.begin(i); k < block.end(i); ++k) {
                  const std::uint32_t j = block.j[k];
                  found.insert({static_cast<std::uint32_t>(i), j});
                  rows[static_cast<std::uint32_t>(i)].push_back(j);
                  double r2 = 0;  // the compaction moved x_ij and r^2 with j
                  for (int d = 0; d < dimension; ++d) {
                    wrong_distance += block.dx[d][k] != x[d][i] - x[d][j];
                    r2 += block.dx[d][k] * block.dx[d][k];
                  }
                  wrong_distance += std::abs(block.r2[k] - r2) > 1e-15;
                }
            },
            {}, {}, bodies.data());
      CHECK(found == per_particle);
      CHECK(rows == scalar_rows);
      CHECK(wrong_distance == 0);
      if (regions) CHECK(searches_skipped(scratch) > n / 10);
    }
  }
}

TEST_CASE("sums over the pairs-once sweep, added to i and j, are the same on 1, 2 and 3 threads", "[threads]") {
  // Blocks that run at the same time never share a particle, and each particle sees its
  // blocks in one order: adding to both rows is race-free and thread-count independent.
  for (int dimension : {2, 3}) {
    const std::size_t n = 6000;
    const auto p = make_particles(dimension, once_points(n, dimension, 0, 1, 5));
    const double radius = dimension == 2 ? 0.007 : 0.1;
    CellGrid grid;
    grid.configure(dimension, {0, 0, 0}, once_box(dimension), radius);
    grid.build(p, p.total_count());
    const DistanceKernel kernel;
    const auto sums_on = [&](int threads, std::size_t banded_from) {
      const test::ScopedThreads team(threads);
      SweepScratch scratch;
      scratch.banded_from = banded_from;
      std::vector<double> sum(n, 0.0);
      sweep_pairs_once(grid, p, radius, n, kernel, false, scratch, [&](const PairOnceBlock& block) {
        for (std::size_t b = 0; b < block.count; ++b) {
          const std::uint32_t i = block.particles[b];
          for (std::uint32_t k = block.offsets[b]; k < block.offsets[b + 1]; ++k) {
            sum[i] += block.W[k] * block.dx[0][k];  // an antisymmetric pair term, as a pressure force
            sum[block.j[k]] -= block.W[k] * block.dx[0][k];
          }
        }
      });
      if (dimension == 2 && banded_from == 0) CHECK(bands_of_several_strips(scratch.bands, grid.reach()));
      if (dimension == 3) CHECK(scratch.bands.tiles > 1);  // few strips: tiles, and bands that wait for others
      return sum;
    };
    const auto one = sums_on(1, SIZE_MAX);
    CHECK(sums_on(2, SIZE_MAX) == one);
    CHECK(sums_on(3, SIZE_MAX) == one);
    const auto banded = sums_on(1, 0);
    CHECK(sums_on(2, 0) == banded);
    CHECK(sums_on(3, 0) == banded);
    // and they are the sums over every neighbour, in another order
    const auto x = p.vector_field(ParticleSet::position_names());
    std::vector<double> direct(n, 0.0);
    for (const auto& [i, j] : brute_force(p, radius)) {
      double r2 = 0;
      for (int d = 0; d < dimension; ++d) r2 += (x[d][i] - x[d][j]) * (x[d][i] - x[d][j]);
      direct[i] += std::sqrt(r2) * (x[0][i] - x[0][j]);
    }
    double worst = 0, scale = 0;
    for (std::size_t i = 0; i < n; ++i) {
      worst = std::max({worst, std::abs(one[i] - direct[i]), std::abs(banded[i] - direct[i])});
      scale = std::max(scale, std::abs(direct[i]));
    }
    CHECK(worst < 1e-12 * scale);
  }
}

TEST_CASE("merged sums: terms with one pair vector and scale into one field summed once, the others as alone") {
  // add_antisymmetric of terms that add to one vector field of merged_fields: those with the
  // same pair vector, scale and rows go to one Sum (its shares and row sums computed once,
  // the same up to round-off); every other Sum adds what its term alone adds, bit for bit.
  const test::ScopedThreads team(1);  // the scratch's first Arrays saw every block
  for (int dimension : {2, 3}) {
    const std::size_t n = 3000, first_passive = n - 200;
    auto p = make_particles(dimension, once_points(n, dimension, 0, 1, 11));
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> speed(-1.0, 1.0);
    for (int d = 0; d < dimension; ++d) {
      p.add_field(ParticleSet::velocity_names()[d]);
      p.add_field(ParticleSet::vector_component_names("t")[d]);
    }
    const auto v = p.vector_field(ParticleSet::velocity_names());
    for (int d = 0; d < dimension; ++d) std::generate_n(v[d], n, [&] { return speed(rng); });
    const auto target = p.vector_field(ParticleSet::vector_component_names("t"));
    const double radius = dimension == 2 ? 0.007 : 0.2;  // 3D: rows of more than 32 pairs too (row_groups 0)
    CellGrid grid;
    grid.configure(dimension, {0, 0, 0}, once_box(dimension), radius);
    grid.build(p, p.total_count());
    const DistanceKernel kernel;
    std::vector<double*> shared(target.begin(), target.begin() + dimension);
    bool long_rows = false;
    const auto sums_of = [&](bool merge, bool twin, std::size_t& sums) {
      for (double* t : shared) std::fill_n(t, n, 0.0);
      SweepScratch scratch;
      sweep_pairs_once(
          grid, p, radius, first_passive, kernel, true, scratch,
          [&](const PairOnceBlock& block) {
            long_rows |= block.row_groups == 0;
            with_dimension(dimension, [&](auto dim) {
              constexpr int D = decltype(dim)::value;
              const auto shares = vector_shares(block, target);
              const double *W = block.W, *F = block.F;
              const std::uint32_t* j = block.j;
              const auto add = [&](const PairOnceBlock& b, const std::array<const double*, 3>& c, double scale,
                                   double weight) {
                add_antisymmetric<D>(b, c, scale, target, shares, [&](std::uint32_t k) {
                  return PairWeights{weight * W[k] * (1.0 + j[k] % 3), weight * F[k] + W[k]};
                });
              };
              add(block, block.dx, -1.0, 1.0);
              if (twin) add(block, block.dx, -1.0, 0.3);  // the same Sum as the first
              add(block, block.dv, -1.0, 1.0);            // another pair vector
              add(block, block.dx, 0.5, 2.0);             // another scale
              PairOnceBlock fewer_rows = block;           // other rows, shares to passive j dropped
              fewer_rows.first_passive = first_passive - 200;
              fewer_rows.drop_passive_shares = true;
              add(fewer_rows, block.dx, -1.0, 1.5);
              fewer_rows.drop_passive_shares = false;  // other rows alone
              add(fewer_rows, block.dx, -1.0, 0.7);
            });
          },
          {}, shared, {}, nullptr, merge ? std::span<double* const>(shared.data(), 1) : std::span<double* const>{});
      sums = scratch.per_thread[0].merged.used;
      std::vector<double> all;
      for (double* t : shared) all.insert(all.end(), t, t + n);
      return all;
    };
    std::size_t sums = 0;
    const auto alone = sums_of(false, false, sums);
    CHECK(sums == 0);
    CHECK(sums_of(true, false, sums) == alone);  // five Sums, each as its term alone
    CHECK(sums == 5);
    const auto twins_alone = sums_of(false, true, sums);
    const auto twins_merged = sums_of(true, true, sums);
    CHECK(sums == 5);  // the twin's weights in the first term's Sum
    double worst = 0, scale = 0;
    for (std::size_t k = 0; k < alone.size(); ++k) {
      worst = std::max(worst, std::abs(twins_merged[k] - twins_alone[k]));
      scale = std::max(scale, std::abs(twins_alone[k]));
    }
    CHECK(scale > 0);
    CHECK(worst < 1e-13 * scale);
    if (dimension == 3) CHECK(long_rows);
  }
}

TEST_CASE("blocks of the pairs-once sweep that run at the same time share no particle", "[threads]") {
  // What makes adding to the rows of i and j race-free: each block marks its particles and
  // their neighbours as in use while it runs; a mark found set is a particle two running
  // blocks share. The first block of each thread but the one that starts the cell order runs
  // long, so that the thread before it reaches the bands next to it meanwhile (in other
  // colours only, if the bands are coloured right). Every subdivision (reach 1-4 cells), with
  // one-strip bands (2-5 colours) and, in 2D, bands of several strips (2 colours).
  for (int dimension : {2, 3}) {
    const std::size_t n = dimension == 2 ? 6000 : 4000;
    const auto p = make_particles(dimension, once_points(n, dimension, 0, 1, 9));
    const double radius = dimension == 2 ? 0.007 : 0.08;
    for (int subdivisions = 1; subdivisions <= CellGrid::kMaxSubdivisions; ++subdivisions) {
      CellGrid grid;
      grid.configure(dimension, {0, 0, 0}, once_box(dimension), radius, subdivisions);
      grid.build(p, p.total_count());
      for (const std::size_t banded_from : kBandings)
        for (int threads = 2; threads <= 3; ++threads) {
          INFO("dimension " << dimension << ", subdivisions " << subdivisions << ", banded from " << banded_from
                            << ", threads " << threads);
          const test::ScopedThreads team(threads);
          const DistanceKernel kernel;
          SweepScratch scratch;
          scratch.banded_from = banded_from;
          std::vector<std::atomic<int>> in_use(n);
          std::vector<std::atomic<int>> started(static_cast<std::size_t>(threads));
          std::atomic<std::size_t> shared{0}, blocks{0};
          sweep_pairs_once(grid, p, radius, n, kernel, false, scratch, [&](const PairOnceBlock& block) {
            std::vector<std::uint32_t> touched(block.particles, block.particles + block.count);
            touched.insert(touched.end(), block.j, block.j + block.offsets[block.count]);
            std::sort(touched.begin(), touched.end());
            touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
            for (const std::uint32_t k : touched)
              if (in_use[k].exchange(1) != 0) ++shared;
            const bool first = started[static_cast<std::size_t>(omp_get_thread_num())].exchange(1) == 0;
            const bool long_block = first && grid.rank_of(block.particles[0]) > 0;
            std::this_thread::sleep_for(std::chrono::microseconds(long_block ? 30000 : 10));
            for (const std::uint32_t k : touched) in_use[k].store(0);
            ++blocks;
          });
          CHECK(blocks > 50);
          if (dimension == 2 && banded_from == 0) CHECK(bands_of_several_strips(scratch.bands, grid.reach()));
          CHECK(shared == 0);
        }
    }
  }
}

TEST_CASE("what a block throws inside a sweep reaches the caller, on 1 and 2 threads", "[threads]") {
  // An exception leaving an OpenMP region would terminate the process instead.
  const auto p = make_particles(2, random_points(3000, 2, 0, 1, 11));
  CellGrid grid;
  grid.configure(2, {0, 0, 0}, {1, 1, 1}, 0.05);
  grid.build(p, p.total_count());
  const DistanceKernel kernel;
  for (int threads = 1; threads <= 2; ++threads) {
    INFO("threads " << threads);
    const test::ScopedThreads team(threads);
    SweepScratch scratch;
    std::atomic<int> blocks{0};
    const auto throw_at_block_20 = [&] {
      if (blocks.fetch_add(1) == 20) throw std::domain_error("a term refused its block");
    };
    CHECK_THROWS_AS(sweep_pairs(grid, p, 0, p.fluid_count(), 0.05, kernel, false, scratch,
                                [&](const PairBlock&) { throw_at_block_20(); }),
                    std::domain_error);
    const int per_particle_blocks = blocks.exchange(0);
    CHECK_THROWS_WITH(sweep_pairs_once(grid, p, 0.05, p.total_count(), kernel, false, scratch,
                                       [&](const PairOnceBlock&) { throw_at_block_20(); }),
                      "a term refused its block");
    // The sweeps stop taking work once a block threw (all of the 188 blocks would run otherwise).
    const int total = static_cast<int>((p.fluid_count() + kPairBlockSize - 1) / kPairBlockSize);
    CHECK(per_particle_blocks < total);
    CHECK(blocks.load() < total);
    // The scratch serves the next sweep: one that throws after writing j's shares leaves none
    // of them behind for the next (each pair adds 1 to j's count of neighbours before it).
    std::vector<double> shared(p.total_count(), 0.0);
    double* const target[] = {shared.data()};
    const auto count_neighbours_before = [&](const PairOnceBlock& block) {
      double* share = block.shares_of(shared.data());
      for (std::uint32_t k = 0; k < block.offsets[block.count]; ++k) share[k] += 1;
    };
    blocks = 0;
    CHECK_THROWS_AS(sweep_pairs_once(
                        grid, p, 0.05, p.total_count(), kernel, false, scratch,
                        [&](const PairOnceBlock& block) {
                          count_neighbours_before(block);
                          throw_at_block_20();
                        },
                        {}, target),
                    std::domain_error);
    std::fill(shared.begin(), shared.end(), 0.0);
    sweep_pairs_once(grid, p, 0.05, p.total_count(), kernel, false, scratch, count_neighbours_before, {}, target);
    double neighbours_before = 0;
    for (const double count : shared) neighbours_before += count;
    CHECK(neighbours_before == static_cast<double>(brute_force(p, 0.05).size() / 2));
  }
  // Tiled (3D, few strips), where bands wait for others in place of barriers: the bands a
  // failure skips are marked finished all the same, so the sweep returns (no band waits for
  // ever), and the next sweep on the same scratch waits for its own bands and finds every pair.
  const auto q = make_particles(3, random_points(6000, 3, 0, 1, 11));
  CellGrid tiled;
  tiled.configure(3, {0, 0, 0}, {1, 1, 1}, 0.1);
  tiled.build(q, q.total_count());
  const std::size_t pairs = brute_force(q, 0.1).size() / 2;
  for (int threads = 1; threads <= 2; ++threads) {
    INFO("tiled, threads " << threads);
    const test::ScopedThreads team(threads);
    SweepScratch scratch;
    std::atomic<int> blocks{0};
    CHECK_THROWS_AS(sweep_pairs_once(tiled, q, 0.1, q.total_count(), kernel, false, scratch,
                                     [&](const PairOnceBlock&) {
                                       if (blocks.fetch_add(1) == 20)
                                         throw std::domain_error("a term refused its block");
                                     }),
                    std::domain_error);
    REQUIRE(scratch.bands.tiles > 1);
    std::atomic<std::size_t> found{0};
    sweep_pairs_once(tiled, q, 0.1, q.total_count(), kernel, false, scratch,
                     [&](const PairOnceBlock& block) { found += block.offsets[block.count]; });
    CHECK(found.load() == pairs);
  }
}

TEST_CASE("a slow thread's bands of the pairs-once sweep are taken by the other thread", "[threads]") {
  const auto p = make_particles(2, once_points(6000, 2, 0, 1, 13));
  CellGrid grid;
  grid.configure(2, {0, 0, 0}, once_box(2), 0.007);
  grid.build(p, p.total_count());
  const test::ScopedThreads team(2);
  for (const std::size_t banded_from : kBandings) {
    INFO("banded from " << banded_from);
    SweepScratch scratch;
    scratch.banded_from = banded_from;
    const std::size_t half = grid.sorted().size() / 2;  // thread 0's share: the bands that start before
    std::atomic<int> taken{0}, team_size{0};
    std::atomic<bool> slept{false};
    sweep_pairs_once(grid, p, 0.007, p.total_count(), DistanceKernel{}, false, scratch,
                     [&](const PairOnceBlock& block) {
                       team_size = std::max(team_size.load(), omp_get_num_threads());
                       if (omp_get_thread_num() == 0 && !slept.exchange(true))
                         std::this_thread::sleep_for(std::chrono::milliseconds(300));
                       if (omp_get_thread_num() == 1 && grid.rank_of(block.particles[0]) < half) ++taken;
                     });
    if (team_size == 2) CHECK(taken > 0);  // (a team of one where the runtime limits threads)
  }
}

TEST_CASE("bands of the pairs-once sweep: consecutive strips, apart by their colours, cut by particle count") {
  for (int dimension : {2, 3}) {
    const std::size_t n = dimension == 2 ? 20000 : 12000;
    const auto p = make_particles(dimension, once_points(n, dimension, 0, 1, 17));
    for (int subdivisions = 1; subdivisions <= CellGrid::kMaxSubdivisions; ++subdivisions) {
      CellGrid grid;
      // 2D: thin strips (more than reach x kSweepBands), each of fewer particles than a band's
      // target, so bands of more than reach strips; 3D: at most 17 x reach strips, too few for bands.
      grid.configure(dimension, {0, 0, 0}, once_box(dimension), dimension == 2 ? 0.004 : 0.06, subdivisions);
      grid.build(p, p.total_count());
      const auto strips = static_cast<std::uint32_t>(grid.cells(dimension - 1));
      const std::size_t per_layer = (grid.cell_start().size() - 1) / strips;
      const auto strip_start = [&](std::uint32_t s) { return grid.cell_start()[s * per_layer]; };
      const auto reach = static_cast<std::uint32_t>(grid.reach());
      INFO("dimension " << dimension << ", subdivisions " << subdivisions << ", strips " << strips);
      std::vector<std::uint32_t> each_strip(strips + 1), each_start(strips + 1);
      std::iota(each_strip.begin(), each_strip.end(), 0u);
      for (std::uint32_t s = 0; s <= strips; ++s) each_start[s] = strip_start(s);
      SweepBands bands;
      // Below the particle threshold, and in 3D at any count: every strip a run, reach + 1
      // colours, each run cut into tiles (twice the colours) where that brings the bands nearer
      // kSweepBands (the test "bands of one colour share no particle ..." checks that they share none).
      for (const std::size_t banded_from : {n + 1, dimension == 2 ? SIZE_MAX : n}) {
        sweep_bands(grid, bands, banded_from);
        CHECK(bands.first_strips == each_strip);
        const std::uint32_t tiles = bands.tiles;
        CHECK(tiles >= 1);
        CHECK(tiles * strips <= std::max<std::size_t>(kSweepBands, strips));
        if (tiles > 1) CHECK(static_cast<std::size_t>(grid.cells(dimension - 2)) / tiles >= 2 * reach);
        if (tiles > 1) CHECK(n / (strips * tiles) >= kLeastTileParticles);
        CHECK(bands.colours == static_cast<int>(reach + 1) * (tiles > 1 ? 2 : 1));
        REQUIRE(bands.starts.size() == strips * tiles + 1);
        for (std::uint32_t s = 0; s <= strips; ++s) CHECK(bands.starts[s * tiles] == each_start[s]);
        CHECK(std::is_sorted(bands.starts.begin(), bands.starts.end()));
        if (dimension == 3 && subdivisions == 1) CHECK(tiles > 1);  // 12 000 particles in 17 strips
      }
      if (dimension == 3) continue;
      // From it on: 2 colours, so each band but the last holds at least reach strips (its pairs
      // reach no farther than the next band), cut at the first strip that brings it to the
      // target count of particles.
      REQUIRE(strips > reach * kSweepBands);
      sweep_bands(grid, bands, n);
      CHECK(bands.colours == 2);
      const std::vector<std::uint32_t>& first = bands.first_strips;
      const std::size_t target = (n + kSweepBands - 1) / kSweepBands;
      REQUIRE(first.size() > 50);
      CHECK(first.front() == 0);
      CHECK(first.back() == strips);
      std::size_t longer = 0;  // bands of more than reach strips
      for (std::size_t b = 0; b + 1 < first.size(); ++b) {
        CHECK(bands.starts[b] == strip_start(first[b]));
        CHECK(first[b + 1] - first[b] >= reach);
        longer += first[b + 1] - first[b] > reach;
        if (b + 2 < first.size()) {  // the last band takes what is left
          CHECK(strip_start(first[b + 1]) - strip_start(first[b]) >= target);
          if (first[b + 1] - first[b] > reach) CHECK(strip_start(first[b + 1] - 1) - strip_start(first[b]) < target);
        }
      }
      CHECK(longer > first.size() / 2);
    }
  }
}

/// The cell-order positions the pairs of a band can touch: of each cell of the band, the
/// particles of its cell and of the cells of the half stencil after it (sweep_pairs_once's
/// gather: the rest of its row of cells, the later rows of its plane, the later planes).
std::vector<std::uint32_t> positions_touched(const CellGrid& grid, std::uint32_t begin, std::uint32_t end) {
  const int D = grid.dimension(), reach = grid.reach();
  const int nx = grid.cells(0), ny = grid.cells(1), nz = grid.cells(2);
  const std::vector<std::uint32_t>& start = grid.cell_start();
  std::set<std::uint32_t> cells;
  for (std::uint32_t k = begin; k < end; ++k) cells.insert(grid.cell_of(grid.sorted()[k]));
  std::set<std::uint32_t> touched_cells;
  for (const std::uint32_t cell : cells) {
    const int x = static_cast<int>(cell % nx), y = static_cast<int>(cell / nx % ny),
              z = static_cast<int>(cell / nx / ny);
    const auto add = [&](int cx, int cy, int cz) {
      if (cx >= 0 && cx < nx && cy >= 0 && cy < ny && cz >= 0 && cz < nz)
        touched_cells.insert(static_cast<std::uint32_t>((cz * ny + cy) * nx + cx));
    };
    for (int dz = 0; dz <= (D == 3 ? reach : 0); ++dz)
      for (int dy = (dz == 0 ? 0 : -reach); dy <= reach; ++dy)
        for (int dx = (dz == 0 && dy == 0 ? 0 : -reach); dx <= reach; ++dx) add(x + dx, y + dy, z + dz);
  }
  std::vector<std::uint32_t> positions;
  for (const std::uint32_t cell : touched_cells)
    for (std::uint32_t k = start[cell]; k < start[cell + 1]; ++k) positions.push_back(k);
  return positions;
}

TEST_CASE(
    "bands of one colour share no particle (tiles of strips too) and of two colours that do the later waits for the "
    "earlier") {
  struct Layout {
    int dimension;
    std::size_t n;
    std::array<double, 3> box;
    double radius;
  };
  // A wide 2D channel and the 3D unit cube: few strips, so that they are cut into tiles; a flat
  // 3D box, a few cells across, so that the tiles' least width sets their count; the tall 2D
  // channel of the banded layout.
  const Layout layouts[] = {{2, 20000, {1, 0.1, 1}, 0.007},
                            {3, 12000, {1, 1, 1}, 0.06},
                            {3, 12000, {1, 0.36, 0.24}, 0.06},
                            {2, 20000, once_box(2), 0.004}};
  bool tiled = false, banded = false;
  for (const Layout& layout : layouts) {
    auto points = random_points(layout.n, layout.dimension, 0.0, 1.0, 29);
    for (auto& point : points)
      for (int d = 0; d < layout.dimension; ++d) point[d] *= layout.box[d];
    const auto p = make_particles(layout.dimension, points);
    for (int subdivisions = 1; subdivisions <= CellGrid::kMaxSubdivisions; ++subdivisions) {
      CellGrid grid;
      grid.configure(layout.dimension, {0, 0, 0}, layout.box, layout.radius, subdivisions);
      grid.build(p, p.total_count());
      for (const std::size_t banded_from : kBandings) {
        INFO("dimension " << layout.dimension << ", subdivisions " << subdivisions << ", banded from " << banded_from);
        SweepBands bands;
        sweep_bands(grid, bands, banded_from);
        tiled |= bands.tiles > 1;
        banded |= bands_of_several_strips(bands, grid.reach());
        const std::size_t count = bands.starts.size() - 1;
        REQUIRE(bands.colour_starts.size() == static_cast<std::size_t>(bands.colours) + 1);
        REQUIRE(bands.of_colour.size() == count);
        std::vector<int> seen(count, 0);
        for (const std::uint32_t b : bands.of_colour) ++seen[b];
        CHECK(std::all_of(seen.begin(), seen.end(), [](int times) { return times == 1; }));
        // Per position, the bands that touch it: of one colour, at most one; of two, tiled, the
        // later colour's waits for the earlier one's (untiled, barriers part the colours).
        std::vector<int> colour_of(count);
        for (int colour = 0; colour < bands.colours; ++colour)
          for (std::uint32_t m = bands.colour_starts[colour]; m < bands.colour_starts[colour + 1]; ++m) {
            colour_of[bands.of_colour[m]] = colour;
            if (m > bands.colour_starts[colour]) CHECK(bands.of_colour[m] > bands.of_colour[m - 1]);  // cell order
          }
        std::vector<std::vector<std::uint32_t>> touching(p.total_count());
        for (std::uint32_t b = 0; b < count; ++b)
          for (const std::uint32_t k : positions_touched(grid, bands.starts[b], bands.starts[b + 1]))
            touching[k].push_back(b);
        REQUIRE(bands.wait_starts.size() == count + 1);
        const auto waits = [&](std::uint32_t later, std::uint32_t earlier) {
          return std::find(bands.waits_for.begin() + bands.wait_starts[later],
                           bands.waits_for.begin() + bands.wait_starts[later + 1],
                           earlier) != bands.waits_for.begin() + bands.wait_starts[later + 1];
        };
        std::size_t same_colour = 0, unordered = 0, orders = 0;
        for (const auto& bands_at : touching)
          for (const std::uint32_t b1 : bands_at)
            for (const std::uint32_t b2 : bands_at) {
              if (b1 == b2) continue;
              same_colour += colour_of[b1] == colour_of[b2];
              if (colour_of[b1] < colour_of[b2]) {
                unordered += !waits(b2, b1);
                ++orders;
              }
            }
        CHECK(same_colour == 0);
        if (bands.tiles > 1) {
          CHECK(unordered == 0);
          CHECK(orders > 0);
        } else {
          CHECK(bands.waits_for.empty());
        }
        for (std::uint32_t b = 0; b < count; ++b)  // and only for earlier colours
          for (std::uint32_t w = bands.wait_starts[b]; w < bands.wait_starts[b + 1]; ++w)
            CHECK(colour_of[bands.waits_for[w]] < colour_of[b]);
      }
    }
  }
  CHECK(tiled);
  CHECK(banded);
}

TEST_CASE("the last run of strips too short for a band of its own joins the band before it") {
  // One particle in each of 301 strips (cells of 1 / 300.5, reach 2): a band's target is
  // ceil(301 / 128) = 3 particles, so 100 bands of 3 strips and one strip left, which alone
  // would be nearer than reach strips to the band two before it.
  const double cell = 1.0 / 300.5;
  std::vector<std::array<double, 3>> points;
  for (int s = 0; s < 301; ++s) points.push_back({0.5, (s + 0.5) * cell, 0});
  const auto p = make_particles(2, points);
  CellGrid grid;
  grid.configure(2, {0, 0, 0}, {1, 1, 1}, 2 * cell, 2);
  grid.build(p, p.total_count());
  REQUIRE(grid.cells(1) == 301);
  SweepBands bands;
  sweep_bands(grid, bands, 0);
  REQUIRE(bands.first_strips.size() == 101);
  CHECK(bands.colours == 2);
  CHECK(bands.first_strips[99] == 297);
  CHECK(bands.first_strips[100] == 301);  // the last band: strips 297-300
  // One layer of cells: one band, one colour, whatever the threshold.
  CellGrid flat;
  flat.configure(2, {0, 0, 0}, {1, 0.001, 1}, 0.01, 4);
  flat.build(p, p.total_count());
  REQUIRE(flat.cells(1) == 1);
  for (const std::size_t banded_from : kBandings) {
    sweep_bands(flat, bands, banded_from);
    CHECK(bands.first_strips == std::vector<std::uint32_t>{0, 1});
    // 301 particles: two tiles of at least kLeastTileParticles on average, in two colours.
    CHECK(bands.tiles == 2);
    CHECK(bands.colours == 2);
  }
}

namespace {
/// small_scene() (a 0.2-wide block, dx 0.02, in a tank walled left, right and at the bottom),
/// in 3D a 0.2 m cube of fluid in a tank of `tank_max`.
json small_scene_in(int dimension, const std::array<double, 3>& tank_max = {1, 1, 0.4}) {
  json raw = test::small_scene();
  if (dimension == 3) {
    raw["dimension"] = 3;
    raw["domain"]["min"] = {0, 0, 0};
    raw["domain"]["max"] = tank_max;
    raw["fluid"][0]["min"] = {0, 0, 0};
    raw["fluid"][0]["max"] = {0.2, 0.2, 0.2};
  }
  return raw;
}

/// small_scene_in(dimension) with run.cell_size `cell_size` and run.pair_sweep `pair_sweep`,
/// advanced `steps` steps.
std::unique_ptr<Simulation> small_run(int dimension, const std::string& cell_size, const std::string& pair_sweep,
                                      int steps) {
  json raw = small_scene_in(dimension);
  raw["run"]["pair_sweep"] = pair_sweep;
  raw["run"]["cell_size"] = cell_size;
  auto simulation = test::make_simulation(raw);
  for (int k = 0; k < steps; ++k) simulation->advance();
  return simulation;
}
}  // namespace

TEST_CASE("run.cell_size: auto bins by the support in 2D and half of it in 3D and every size gives the same rates") {
  for (const auto& [dimension, pair_sweep] : std::vector<std::pair<int, std::string>>{
           {2, "each_pair_once"}, {2, "per_particle"}, {3, "each_pair_once"}, {3, "per_particle"}}) {
    INFO("dimension " << dimension << ", " << pair_sweep);
    // A moved state (the column has begun to fall), the rates evaluated again on it with every cell size.
    auto reference = small_run(dimension, "auto", pair_sweep, 30);
    const double support = reference->context().support_radius;
    CHECK(reference->grid().reach() == (dimension == 2 ? 1 : 2));
    CHECK(reference->composition()["derived"]["cell_size"] == reference->grid().cell_size());
    reference->compute_rates();
    const ParticleSet& from = reference->particles();
    for (const auto& [cell_size, reach] : std::vector<std::pair<std::string, int>>{
             {"support", 1}, {"support/2", 2}, {"support/3", 3}, {"support/4", 4}}) {
      INFO("cell_size " << cell_size);
      auto run = small_run(dimension, cell_size, pair_sweep, 0);
      REQUIRE(run->grid().reach() == reach);
      CHECK(run->grid().cell_size() >= support / reach);
      CHECK(run->grid().cell_size() < 1.01 * support / reach);
      ParticleSet& to = run->particles();
      REQUIRE(to.persistent_count() == from.persistent_count());
      for (const std::string& name : from.field_names())
        std::copy_n(from.field(name), from.persistent_count(), to.field(name));
      run->refresh();
      run->compute_rates();
      for (const char* name : {"drho", "ax", "ay", "az"}) {
        if (std::string(name) == "az" && dimension == 2) continue;
        const double *expected = from.field(name), *actual = to.field(name);
        double largest = 0, difference = 0;
        for (std::size_t i = 0; i < from.fluid_count(); ++i) {
          largest = std::max(largest, std::abs(expected[i]));
          difference = std::max(difference, std::abs(actual[i] - expected[i]));
        }
        INFO(name << ": largest " << largest << ", difference " << difference);
        CHECK(largest > 0);
        CHECK(difference <= 1e-12 * largest);
      }
    }
  }
  json raw = test::small_scene();
  raw["run"]["cell_size"] = "support/5";
  CHECK_THROWS_WITH(resolve_scene(raw), Catch::Contains("/run/cell_size"));
  // Cells too many for the grid are bad input naming the setting, not an internal error.
  raw = small_scene_in(3, {400, 400, 400});
  raw["run"]["cell_size"] = "support/4";
  CHECK_THROWS_AS(test::make_simulation(raw), InputError);
  CHECK_THROWS_WITH(test::make_simulation(raw), Catch::Contains("/run/cell_size") && Catch::Contains("2^31"));
}
