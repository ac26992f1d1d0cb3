// The pair-term plumbing of pair_pass.hpp: weighted sums over rows of a block, which load
// the block's row_groups groups of four from every row's start, and blend away the lanes
// past the row's end.
#include "sphlab/pair_pass.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <tuple>
#include <vector>

#include "sphlab/neighbours.hpp"  // PairBlock, uniform_row_groups, pair_padding

using namespace sphlab;

namespace {

/// A block of rows of 0 to `longest` pairs with random per-pair values; the padding past the
/// last pair holds NaN (j: a valid index), as a PairBlock may.
struct SyntheticBlock {
  std::vector<std::uint32_t> offsets, j;
  std::vector<double> dx, dy, dz, F, work, field;
  PairBlock block;
  explicit SyntheticBlock(unsigned seed, std::uint32_t longest = 9) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> value(-1.0, 1.0);
    const std::size_t rows = longest + 3, particles = 50;
    offsets.push_back(0);
    for (std::size_t r = 0; r < rows; ++r)
      offsets.push_back(offsets.back() + static_cast<std::uint32_t>(r % (longest + 1)));
    block.row_groups = uniform_row_groups(offsets.data(), rows);
    const std::size_t pairs = offsets.back(), padded = pairs + pair_padding(block.row_groups);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (auto* a : {&dx, &dy, &dz, &F}) {
      a->assign(padded, nan);
      for (std::size_t k = 0; k < pairs; ++k) (*a)[k] = value(rng);
    }
    work.assign(padded, nan);
    j.assign(padded, 0);
    for (std::size_t k = 0; k < pairs; ++k) j[k] = static_cast<std::uint32_t>(rng() % particles);
    field.resize(particles);
    for (double& f : field) f = value(rng);
    block.dimension = 2;
    block.first = 0;
    block.last = rows;
    block.offsets = offsets.data();
    block.j = j.data();
    block.dx = {dx.data(), dy.data(), dz.data()};
    block.F = F.data();
    block.work = work.data();
  }
};

/// The documented order of the row sums: pair l, l + 4, l + 8, ... of the row summed in lane
/// l, then (lane 0 + lane 1) + (lane 2 + lane 3).
template <class Value>
double in_lane_order(std::size_t n, Value&& value) {
  double lanes[4] = {0, 0, 0, 0};
  for (std::size_t k = 0; k < n; ++k) lanes[k % 4] += value(k);
  return (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
}

}  // namespace

TEST_CASE("uniform_row_groups: the longest row's groups of four, up to kMostUniformRowGroups, else 0") {
  const auto groups_of = [](std::vector<std::uint32_t> lengths) {
    std::vector<std::uint32_t> offsets{0};
    for (std::uint32_t n : lengths) offsets.push_back(offsets.back() + n);
    return uniform_row_groups(offsets.data(), lengths.size());
  };
  static_assert(kMostUniformRowGroups == 8, "the lengths below assume a bound of 32 pairs");
  CHECK(groups_of({}) == 0);
  CHECK(groups_of({0, 0}) == 0);
  CHECK(groups_of({3, 1, 0}) == 1);
  CHECK(groups_of({4, 5, 2}) == 2);
  CHECK(groups_of({10, 32, 7}) == 8);
  CHECK(groups_of({10, 33, 7}) == 0);  // one row past the bound: every row its own groups
  CHECK(pair_padding(0) == kPairPadding);
  CHECK(pair_padding(8) == 32);
}

TEST_CASE("weighted_sum and weighted_total equal the sums over each row, whatever its length") {
  // Rows of up to 9 pairs: every row runs the block's 3 groups; up to 40: each its own.
  for (const auto& [seed, longest, row_groups] : {std::tuple{1u, 9u, 3u}, {2u, 9u, 3u}, {3u, 40u, 0u}}) {
    SyntheticBlock s(seed, longest);
    const PairBlock& block = s.block;
    CHECK(block.row_groups == row_groups);
    for (std::size_t i = block.first; i < block.last; ++i) {
      const std::uint32_t begin = block.begin(i), end = block.end(i);
      const auto weight = [&](std::uint32_t k) { return s.field[block.j[k]] * block.F[k]; };
      double expected_x = 0, expected_y = 0, expected_total = 0;
      const auto own_groups = (end - begin + 3) / 4;
      std::vector<double> w(4 * std::max(block.row_groups, own_groups), std::numeric_limits<double>::quiet_NaN());
      for (std::uint32_t k = begin; k < end; ++k) {
        expected_x += weight(k) * s.dx[k];
        expected_y += weight(k) * s.dy[k];
        expected_total += weight(k);
        w[k - begin] = weight(k);
      }
      const Vector<2> sum = weighted_sum<2>(block, block.dx, begin, end, weight);
      const double total = weighted_total(block, begin, end, weight);
      INFO("row " << i << " of " << end - begin << " pairs");
      // Past the row the weights see the next row or the NaN padding: blended away.
      CHECK(sum[0] == Approx(expected_x).margin(1e-14));
      CHECK(sum[1] == Approx(expected_y).margin(1e-14));
      CHECK(total == Approx(expected_total).margin(1e-14));
      // Bit for bit the documented order of the partial sums.
      CHECK(sum[0] == in_lane_order(end - begin, [&](std::size_t k) { return w[k] * s.dx[begin + k]; }));
      CHECK(sum[1] == in_lane_order(end - begin, [&](std::size_t k) { return w[k] * s.dy[begin + k]; }));
      CHECK(total == in_lane_order(end - begin, [&](std::size_t k) { return w[k]; }));
      // The same from lane_sum and lane_total of these weights, whether they run the block's
      // groups, the row's own (0), or as many explicitly.
      const std::array<const double*, 3> shifted{s.dx.data() + begin, s.dy.data() + begin, nullptr};
      for (std::uint32_t groups : {block.row_groups, 0u, own_groups}) {
        INFO(groups << " groups");
        const Vector<2> lanes = lane_sum<2>(shifted, 0, end - begin, groups, w.data());
        CHECK(sum[0] == lanes[0]);
        CHECK(sum[1] == lanes[1]);
        CHECK(total == lane_total(0, end - begin, groups, w.data()));
      }
    }
  }
}

namespace {

template <int D>
void check_outer_sums(unsigned seed, std::uint32_t longest) {
  SyntheticBlock s(seed, longest);
  PairBlock block = s.block;
  block.dimension = D;
  for (std::size_t i = block.first; i < block.last; ++i) {
    const std::uint32_t begin = block.begin(i), end = block.end(i);
    const auto weight = [&](std::uint32_t k) { return s.field[block.j[k]] * block.F[k]; };
    Matrix<D> expected = Matrix<D>::Zero();
    for (std::uint32_t k = begin; k < end; ++k)
      expected += weight(k) * row<D>(block.dx, k) * row<D>(block.dx, k).transpose();
    const Matrix<D> sum = weighted_outer_sum<D>(block, block.dx, begin, end, weight);
    INFO(D << "D, row " << i << " of " << end - begin << " pairs, " << block.row_groups << " row groups");
    for (int a = 0; a < D; ++a)
      for (int b = 0; b < D; ++b) {
        CHECK(sum(a, b) == Approx(expected(a, b)).margin(1e-14));
        // Bit for bit the documented order of the partial sums (lane_sum's).
        CHECK(sum(a, b) == in_lane_order(end - begin, [&](std::size_t k) {
                return weight(begin + k) * block.dx[std::min(a, b)][begin + k] * block.dx[std::max(a, b)][begin + k];
              }));
      }
  }
}

}  // namespace

TEST_CASE("weighted_outer_sum equals the sum of w c c^T over each row, whatever its length (2D, 3D)") {
  for (std::uint32_t longest : {9u, 40u})  // the block's groups on every row; each row its own
    for (unsigned seed : {4u, 5u}) {
      check_outer_sums<2>(seed, longest);
      check_outer_sums<3>(seed, longest);
    }
}
