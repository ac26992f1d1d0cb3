// sphlab-bench: speed of the paper's scheme (docs/benchmarks.md).
//
//   sphlab-bench [--quick] [--reps N] [--csv FILE] [--markdown FILE]
//       runs the standard set, each case in a child process (its own peak memory), for 1
//       and 2 threads, and prints a table; --csv / --markdown also write it to files.
//   sphlab-bench case --particles N [--dimension 2|3] [--variant V] [--threads T] [--reps R]
//       runs one case and prints one JSON line (what the driver collects).
//
// A case is the dam break of the paper (cubic spline, h = 1.3 dx, continuity, Tait gamma 7,
// symmetric pressure gradient, alpha = 0.06 + XSPH eps = 0.03, ghost walls, improved Euler,
// dt at Courant number 0.24 like the paper's 5000-particle run) scaled to N fluid particles.
// Variants: "solver" (no trackers, no observers), "solver_verlet" (the same with the Verlet
// integrator: one rate evaluation per step, as DualSPHysics' Verlet), "solver_dynamic_particles",
// "solver_modified_dynamic" and "solver_generalised_wall" (wall particles in place of the ghost
// walls), "solver_delta_plus" (the delta+ SPH composition of scenes/taylor_green_delta_plus.json:
// kernel gradient correction in the pressure gradient, delta-SPH diffusion, delta-plus shifting,
// laminar viscosity in place of alpha and XSPH), "solver_jittered" (the solver with every fluid
// particle moved by up to kJitter spacings along each axis at the start: rows of pairs whose
// lengths vary as a moving flow's, not a lattice's), "paper" (+ free-surface tracker and four observers every 10
// steps), "paper_no_xsph", "paper_no_tracker", "paper_no_observers". Times are medians over repetitions (the observed
// run of a "paper" variant is timed once); particle-steps count fluid particles only.
#include <fmt/format.h>
#include <omp.h>
#include <spdlog/spdlog.h>
#if defined(__AVX2__)
#include <immintrin.h>
#endif
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "bench_machine.hpp"
#include "sphlab/diagnostics.hpp"
#include "sphlab/output.hpp"
#include "sphlab/pair_pass.hpp"
#include "sphlab/scene.hpp"
#include "sphlab/simulation.hpp"
#include "sphlab/threads.hpp"
#include "sphlab/version.hpp"

namespace fs = std::filesystem;
using namespace sphlab;

namespace {

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

/// The paper's dam break with about `particles` fluid particles: a 1 x 2 m column (x 0.5 m in
/// 3D) in a 4 m wide tank, 3 m high (the benchmark runs a few steps; the jet never gets there).
json bench_scene(std::size_t particles, int dimension, const std::string& variant) {
  const double volume = dimension == 2 ? 2.0 : 1.0;
  // A whole number of spacings along every edge (1 m, 2 m and, in 3D, 0.5 m).
  const double estimate = std::pow(volume / static_cast<double>(particles), 1.0 / dimension);
  const double dx = 0.5 / std::max(1.0, std::round(0.5 / estimate));
  const double h = 1.3 * dx, c0 = 10 * std::sqrt(2 * 9.81 * 2.0);
  json scene = {
      {"name", fmt::format("bench_{}d_{}", dimension, particles)},
      {"dimension", dimension},
      {"domain", {{"min", {0, 0}}, {"max", {4, 3}}, {"walls", {"left", "right", "bottom"}}}},
      {"fluid", {{{"min", {0, 0}}, {"max", {1, 2}}, {"spacing", dx}}}},
      {"material", {{"rho0", 1000}, {"gravity", {0, -9.81}}, {"c0_factor", 10}}},
      {"models",
       {{"kernel", {{"type", "cubic_spline"}, {"h_factor", 1.3}}},
        {"equation_of_state", "tait"},
        {"density_rate", "continuity"},
        {"pressure_gradient", "symmetric"},
        {"viscosity", {{{"type", "monaghan_artificial"}, {"alpha", 0.06}}, {{"type", "xsph"}, {"epsilon", 0.03}}}},
        {"boundary", "ghost_mirror"},
        {"trackers", json::array({"free_surface"})},
        {"integrator", "improved_euler"},
        {"observers",
         {"mean_density", "energy", {{"type", "wall_pressure_integral"}, {"wall", "right"}}, "surge_front"}}}},
      {"run",
       {{"t_end", 1.0},
        {"time_step", {{"type", "fixed"}, {"dt", 0.24 * h / c0}}},
        {"monitor", {{"action", "record"}}}}},
      {"output", {{"interval", 10 * 0.24 * h / c0}}}};
  if (dimension == 3) {
    scene["domain"]["min"] = {0, 0, 0};
    scene["domain"]["max"] = {4, 3, 0.5};
    scene["domain"]["walls"] = {"left", "right", "bottom", "back", "front"};
    scene["fluid"][0]["min"] = {0, 0, 0};
    scene["fluid"][0]["max"] = {1, 2, 0.5};
    scene["material"]["gravity"] = {0, -9.81, 0};
  }
  json& models = scene["models"];
  if (variant == "solver" || variant == "solver_verlet" || variant == "solver_dynamic_particles" ||
      variant == "solver_modified_dynamic" || variant == "solver_generalised_wall" || variant == "solver_delta_plus" ||
      variant == "solver_jittered") {
    models["trackers"] = json::array();
    models["observers"] = json::array();
    if (variant == "solver_verlet") models["integrator"] = "verlet";
    if (variant == "solver_dynamic_particles") models["boundary"] = "dynamic_particles";
    if (variant == "solver_modified_dynamic") models["boundary"] = "modified_dynamic";
    if (variant == "solver_generalised_wall") models["boundary"] = "generalised_wall";
    if (variant == "solver_delta_plus") {
      models["corrections"] = {"kernel_gradient_correction", {{"type", "particle_shifting"}, {"form", "delta_plus"}}};
      models["density_diffusion"] = {{{"type", "delta_sph"}, {"delta", 0.1}}};
      models["pressure_gradient"] = {{"type", "symmetric"}, {"corrected_gradient", true}};
      models["viscosity"] = {{{"type", "laminar"}, {"nu", 1e-6}}};
    }
  } else if (variant == "paper_no_xsph") {
    models["viscosity"].erase(1);
  } else if (variant == "paper_no_tracker") {
    models["trackers"] = json::array();
  } else if (variant == "paper_no_observers") {
    models["observers"] = json::array();
  } else if (variant != "paper") {
    throw InputError("--variant", "unknown variant '" + variant + "'",
                     "use solver, solver_verlet, solver_dynamic_particles, solver_modified_dynamic, "
                     "solver_generalised_wall, solver_delta_plus, solver_jittered, paper, "
                     "paper_no_xsph, paper_no_tracker or paper_no_observers");
  }
  return scene;
}

/// The paper's rates (cubic spline, continuity, symmetric pressure, Monaghan AV with beta = 0,
/// XSPH with rho_j) hand-fused: what the composed sweep is compared with. It uses the same
/// technique as the composed sweep (the framework's sweep_pairs gathers the neighbours, the
/// kernel and the j values once per block; per-pair weights in unit-stride loops over whole
/// groups of four, as pair_weights; 4-lane sums), but computes all four terms in one loop over each particle's pairs,
/// with no virtual call and no term boundary. 2D only.
void fused_paper_rates(Simulation& s, double alpha, double epsilon) {
  ParticleSet& p = s.particles();
  const SceneContext& c = s.context();
  const std::size_t total = p.total_count();
  const double *rho = p.field("rho"), *pr = p.field("p"), *mass = p.field("mass"), *snd = p.field("c");
  double *ax = p.field("ax"), *ay = p.field("ay"), *drho = p.field("drho");
  double *cx_out = p.field("vcorr_x"), *cy_out = p.field("vcorr_y");
  const double* volume = p.field("volume");  // m / rho, refreshed by the solver as the composed terms read it
  static std::vector<double> p_over_rho2;
  p_over_rho2.resize(total);
  const auto count = static_cast<std::ptrdiff_t>(total);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < count; ++i) p_over_rho2[i] = pr[i] / (rho[i] * rho[i]);
  const double* gathered[] = {mass, rho, snd, p_over_rho2.data(), volume};
  const double h = c.h, eta2 = 0.01 * h * h;
  static SweepScratch scratch;
  sweep_pairs(
      s.grid(), p, 0, p.fluid_count(), c.support_radius, s.kernel(), true, scratch,
      [&](const PairBlock& b) {
        thread_local std::vector<double> w_rho, w_a;
        const std::size_t padded = b.end(b.last - 1) + pair_padding(b.row_groups);
        if (w_rho.size() < padded) {  // padded like the block's arrays (lane_sum)
          w_rho.resize(2 * padded);
          w_a.resize(2 * padded);
        }
        const double *m_j = b.gathered[0], *rho_j = b.gathered[1], *c_j = b.gathered[2], *pr_j = b.gathered[3],
                     *vol_j = b.gathered[4];
        const double *dx = b.dx[0], *dy = b.dx[1], *dvx = b.dv[0], *dvy = b.dv[1], *F = b.F, *W = b.W, *r2 = b.r2;
        double* __restrict wr = w_rho.data(), * __restrict wa = w_a.data(), * __restrict wx = b.work;
        // The constants as locals: read through the lambda's captures, they are loads of
        // pointers in the loop, and it does not vectorise.
        const double smoothing = h, eta = eta2, viscosity = alpha;
        for (std::size_t i = b.first; i < b.last; ++i) {
          const std::uint32_t begin = b.begin(i), end = b.end(i);
          const double rhoi = rho[i], ci = snd[i], pi_term = p_over_rho2[i];
          const std::uint32_t groups_end = lane_groups_end(begin, end);  // as pair_weights
#pragma omp simd
          for (std::uint32_t k = begin; k < groups_end; ++k) {
            const double v_dot_x = dvx[k] * dx[k] + dvy[k] * dy[k];
            wr[k] = vol_j[k] * v_dot_x * F[k];
            const double phi = smoothing * v_dot_x / (r2[k] + eta);
            const double viscous =
                v_dot_x < 0 ? -viscosity * 0.5 * (ci + c_j[k]) * phi / (0.5 * (rhoi + rho_j[k])) : 0.0;
            wa[k] = m_j[k] * (pi_term + pr_j[k] + viscous) * F[k];
            wx[k] = vol_j[k] * W[k];
          }
          const Vector<2> a = lane_sum<2>(b.dx, begin, end, b.row_groups, wa),
                          xsph = lane_sum<2>(b.dv, begin, end, b.row_groups, wx);
          drho[i] = rhoi * lane_total(begin, end, b.row_groups, wr);
          ax[i] = c.gravity[0] - a[0];
          ay[i] = c.gravity[1] - a[1];
          cx_out[i] = -epsilon * xsph[0];
          cy_out[i] = -epsilon * xsph[1];
        }
      },
      {}, gathered);
}

/// The paper's rates with every pair evaluated once, hand-fused with the composed sweep's
/// technique (what the composed each-pair-once evaluation is compared with): sweep_pairs_once
/// gathers j's values (from records) and i's (at_rows) into per-pair arrays; one loop over
/// the block's pairs, in whole groups of four (as add_symmetric and add_antisymmetric), computes
/// every term's weights for i and j's shares, unit stride; then i's sums row by row (lane_total,
/// lane_sum), and the sweep adds j's shares to the fields. All four terms in one loop, with no
/// virtual call and no term boundary. 2D and 3D.
template <int D>
void fused_once_paper_rates(Simulation& s, double alpha, double epsilon) {
  ParticleSet& p = s.particles();
  const SceneContext& c = s.context();
  const std::size_t total = p.total_count(), fluid = p.fluid_count();
  const double *rho = p.field("rho"), *pr = p.field("p"), *mass = p.field("mass"), *snd = p.field("c"),
               *volume = p.field("volume");
  double* drho = p.field("drho");
  const auto a = p.vector_field(ParticleSet::acceleration_names());
  const auto correction = p.vector_field(ParticleSet::position_correction_names());
  static std::vector<double> p_over_rho2;
  p_over_rho2.resize(total);
  const auto count = static_cast<std::ptrdiff_t>(total);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    p_over_rho2[i] = pr[i] / (rho[i] * rho[i]);
    if (static_cast<std::size_t>(i) >= fluid) continue;
    drho[i] = 0;
    for (int d = 0; d < D; ++d) {
      a[d][i] = c.gravity[d];
      correction[d][i] = 0;
    }
  }
  const double* gathered[] = {mass, rho, snd, p_over_rho2.data(), volume};
  // j's shares: continuity's, the acceleration's and XSPH's (fluid rows only).
  std::array<double*, 1 + 2 * D> shared{drho};
  for (int d = 0; d < D; ++d) {
    shared[1 + d] = a[d];
    shared[1 + D + d] = correction[d];
  }
  std::array<std::size_t, 1 + 2 * D> share_rows;
  share_rows.fill(fluid);
  const double h = c.h, eta2 = 0.01 * h * h;
  static SweepScratch scratch;
  sweep_pairs_once(
      s.grid(), p, c.support_radius, p.persistent_count(), s.kernel(), true, scratch,
      [&](const PairOnceBlock& b) {
        // The weights of the block's pairs in whole groups of four; the row sums read up to
        // pair_padding(row_groups) past the last pair (lane_sum), so the arrays are padded so.
        const std::uint32_t pairs = lane_groups_end(0, b.end(b.count - 1));
        const std::size_t padded = b.end(b.count - 1) + pair_padding(b.row_groups);
        thread_local ScratchArray<double> w_rho, w_a;
        if (w_rho.size() < padded) {
          w_rho.resize(2 * padded);
          w_a.resize(2 * padded);
        }
        const double *m_j = b.gathered[0], *rho_j = b.gathered[1], *c_j = b.gathered[2], *p_over_rho2_j = b.gathered[3],
                     *vol_j = b.gathered[4];
        const double *m_i = b.at_i[0], *rho_i = b.at_i[1], *c_i = b.at_i[2], *p_over_rho2_i = b.at_i[3],
                     *vol_i = b.at_i[4];
        const double *F = b.F, *W = b.W, *r2 = b.r2;
        double* __restrict wr = w_rho.data(), * __restrict wa = w_a.data(), * __restrict wx = b.work;
        // The constants as locals, as fused_paper_rates' (the loop vectorises).
        const double smoothing = h, eta = eta2, viscosity = alpha, xsph_epsilon = epsilon;
        // The components as pointers of their own (kept in registers); in 2D the third ones are
        // null, and the loop does not touch them.
        const double *dx0 = b.dx[0], *dx1 = b.dx[1], *dx2 = D == 3 ? b.dx[2] : nullptr;
        const double *dv0 = b.dv[0], *dv1 = b.dv[1], *dv2 = D == 3 ? b.dv[2] : nullptr;
        double* __restrict share_rho = b.shares[0];
        double* __restrict share_a0 = b.shares[1], * __restrict share_a1 = b.shares[2], * __restrict share_a2 = D == 3 ? b.shares[3] : nullptr;
        double* __restrict share_x0 = b.shares[1 + D], * __restrict share_x1 = b.shares[2 + D], * __restrict share_x2 = D == 3 ? b.shares[3 + D] : nullptr;
#pragma omp simd
        for (std::uint32_t k = 0; k < pairs; ++k) {
          const double v_dot_x = dv0[k] * dx0[k] + dv1[k] * dx1[k] + (D == 3 ? dv2[k] * dx2[k] : 0.0);
          const double g = v_dot_x * F[k];
          wr[k] = vol_j[k] * g;
          share_rho[k] += rho_j[k] * vol_i[k] * g;
          const double phi = smoothing * v_dot_x / (r2[k] + eta);
          const double viscous =
              v_dot_x < 0 ? -viscosity * 0.5 * (c_i[k] + c_j[k]) * phi / (0.5 * (rho_i[k] + rho_j[k])) : 0.0;
          const double w = (p_over_rho2_i[k] + p_over_rho2_j[k] + viscous) * F[k];
          wa[k] = m_j[k] * w;
          wx[k] = vol_j[k] * W[k];
          // j's shares: x_ji = -x_ij, v_ji = -v_ij
          const double w_a = m_i[k] * w, w_x = xsph_epsilon * vol_i[k] * W[k];
          share_a0[k] += w_a * dx0[k];
          share_a1[k] += w_a * dx1[k];
          share_x0[k] += w_x * dv0[k];
          share_x1[k] += w_x * dv1[k];
          if constexpr (D == 3) {
            share_a2[k] += w_a * dx2[k];
            share_x2[k] += w_x * dv2[k];
          }
        }
        for (std::size_t row = 0; row < b.count; ++row) {
          const std::size_t i = b.particles[row];
          if (i >= fluid) continue;
          const std::uint32_t begin = b.begin(row), end = b.end(row);
          drho[i] += rho[i] * lane_total(begin, end, b.row_groups, wr);
          const Vector<D> acceleration = lane_sum<D>(b.dx, begin, end, b.row_groups, wa),
                          xsph = lane_sum<D>(b.dv, begin, end, b.row_groups, wx);
          for (int d = 0; d < D; ++d) {
            a[d][i] -= acceleration[d];
            correction[d][i] -= epsilon * xsph[d];
          }
        }
      },
      gathered, shared, share_rows);
}

/// The same paper rates with every pair evaluated once, to measure that direction of issue 17
/// (docs/benchmarks.md, "Each pair once"): the framework's sweep_pairs_once finds each pair
/// once (half of the stencil, SIMD compaction as the sweep's), and its terms go to both
/// particles (continuity and XSPH by their symmetry, pressure and viscosity by Newton's third
/// law: grad_j W_ji = -grad_i W_ij), j's shares scattered. A ghost's own sums are dropped.
/// Deterministic on any thread count (the sweep's strips). 2D and 3D.
template <int D>
void pairs_once_paper_rates(Simulation& s, double alpha, double epsilon) {
  ParticleSet& p = s.particles();
  const SceneContext& c = s.context();
  const std::size_t binned = s.grid().sorted().size();
  const auto v = p.vector_field(ParticleSet::velocity_names());
  const double *rho = p.field("rho"), *pr = p.field("p"), *mass = p.field("mass"), *snd = p.field("c"),
               *volume = p.field("volume");
  const double h = c.h, eta2 = 0.01 * h * h;
  // One cache line per particle for what a pair reads of j (v, rho, c, P / rho^2, m, V: 7
  // values in 2D, 8 in 3D) and one for what it adds to j: continuity's sum, the pressure and
  // viscous acceleration (subtracted from gravity), the XSPH sum (5 values in 2D, 7 in 3D).
  constexpr int kRho = D, kC = D + 1, kPOverRho2 = D + 2, kMass = D + 3, kVolume = D + 4, kValues = 8;
  constexpr int kSumRho = 0, kSumA = 1, kSumX = 1 + D, kSums = 8;
  static std::vector<double, CacheLineAllocator<double>> values, sums;
  values.resize(binned * kValues);
  sums.resize(binned * kSums);
  const auto count = static_cast<std::ptrdiff_t>(binned);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    double* record = &values[static_cast<std::size_t>(i) * kValues];
    std::fill_n(record, kValues, 0.0);
    for (int d = 0; d < D; ++d) record[d] = v[d][i];
    record[kRho] = rho[i];
    record[kC] = snd[i];
    record[kPOverRho2] = pr[i] / (rho[i] * rho[i]);
    record[kMass] = mass[i];
    record[kVolume] = volume[i];
    std::fill_n(&sums[static_cast<std::size_t>(i) * kSums], kSums, 0.0);
  }
  static SweepScratch scratch;
  sweep_pairs_once(
      s.grid(), p, c.support_radius, p.persistent_count(), s.kernel(), false, scratch, [&](const PairOnceBlock& b) {
        for (std::size_t particle = 0; particle < b.count; ++particle) {
          const std::size_t i = b.particles[particle];
          const double* vi = &values[i * kValues];
          double sum_i[kSums] = {};
          std::uint32_t q = b.offsets[particle];
          const std::uint32_t end = b.offsets[particle + 1];
#if defined(__AVX2__)
          // Four pairs at a time: j's records transposed in registers (two 4 x 4 transposes), the
          // weights and i's sums in 4-lane registers, j's shares transposed back and added to j's
          // record of sums (the four j of a group differ).
          {
            const auto all = [](double value) { return _mm256_set1_pd(value); };
            // Rows 0-3 of a 4 x 4 block of doubles become its columns.
            const auto transpose = [](const __m256d in[4], __m256d out[4]) {
              const __m256d t0 = _mm256_unpacklo_pd(in[0], in[1]), t1 = _mm256_unpackhi_pd(in[0], in[1]),
                            t2 = _mm256_unpacklo_pd(in[2], in[3]), t3 = _mm256_unpackhi_pd(in[2], in[3]);
              out[0] = _mm256_permute2f128_pd(t0, t2, 0x20);
              out[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
              out[2] = _mm256_permute2f128_pd(t0, t2, 0x31);
              out[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
            };
            __m256d vi4[D];
            for (int d = 0; d < D; ++d) vi4[d] = all(vi[d]);
            const __m256d ci = all(vi[kC]), rhoi = all(vi[kRho]), pi_term = all(vi[kPOverRho2]), mi = all(vi[kMass]),
                          voli = all(vi[kVolume]);
            const __m256d h4 = all(h), eta4 = all(eta2), half = all(0.5), minus_alpha = all(-alpha), zero = all(0.0);
            __m256d acc[kSums];
            for (auto& a : acc) a = zero;
            for (; q + 4 <= end; q += 4) {
              double* to_j[4];
              __m256d lo[4], hi[4], j_values[8];
              for (int k = 0; k < 4; ++k) {
                const double* record = &values[std::size_t{b.j[q + k]} * kValues];
                to_j[k] = &sums[std::size_t{b.j[q + k]} * kSums];
                lo[k] = _mm256_load_pd(record);
                hi[k] = _mm256_load_pd(record + 4);
              }
              transpose(lo, j_values);
              transpose(hi, j_values + 4);
              __m256d dx[D], dv[D];
              __m256d v_dot_x = zero;
              for (int d = 0; d < D; ++d) {
                dx[d] = _mm256_loadu_pd(b.dx[d] + q);
                dv[d] = _mm256_sub_pd(vi4[d], j_values[d]);
                v_dot_x = d == 0 ? _mm256_mul_pd(dv[d], dx[d]) : _mm256_add_pd(v_dot_x, _mm256_mul_pd(dv[d], dx[d]));
              }
              const __m256d r2 = _mm256_loadu_pd(b.r2 + q), W = _mm256_loadu_pd(b.W + q), F = _mm256_loadu_pd(b.F + q);
              const __m256d phi = _mm256_div_pd(_mm256_mul_pd(h4, v_dot_x), _mm256_add_pd(r2, eta4));
              const __m256d viscous_value = _mm256_div_pd(
                  _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(minus_alpha, half), _mm256_add_pd(ci, j_values[kC])), phi),
                  _mm256_mul_pd(half, _mm256_add_pd(rhoi, j_values[kRho])));
              const __m256d viscous = _mm256_and_pd(_mm256_cmp_pd(v_dot_x, zero, _CMP_LT_OQ), viscous_value);
              const __m256d wr = _mm256_mul_pd(v_dot_x, F);
              const __m256d wa = _mm256_mul_pd(_mm256_add_pd(_mm256_add_pd(pi_term, j_values[kPOverRho2]), viscous), F);
              const __m256d m_j = j_values[kMass], vol_j = j_values[kVolume];
              // i's sums, and j's shares signed as they are added: + continuity, - the rest
              __m256d share[kSums];
              for (auto& x : share) x = zero;
              acc[kSumRho] = _mm256_add_pd(acc[kSumRho], _mm256_mul_pd(vol_j, wr));
              share[kSumRho] = _mm256_mul_pd(voli, wr);
              for (int d = 0; d < D; ++d) {
                const __m256d wxd = _mm256_mul_pd(W, dv[d]);
                acc[kSumA + d] = _mm256_add_pd(acc[kSumA + d], _mm256_mul_pd(_mm256_mul_pd(m_j, wa), dx[d]));
                acc[kSumX + d] = _mm256_add_pd(acc[kSumX + d], _mm256_mul_pd(vol_j, wxd));
                share[kSumA + d] = _mm256_sub_pd(zero, _mm256_mul_pd(_mm256_mul_pd(mi, wa), dx[d]));
                share[kSumX + d] = _mm256_sub_pd(zero, _mm256_mul_pd(voli, wxd));
              }
              __m256d rows_lo[4], rows_hi[4];
              transpose(share, rows_lo);
              transpose(share + 4, rows_hi);
              for (int k = 0; k < 4; ++k) {
                _mm256_store_pd(to_j[k], _mm256_add_pd(_mm256_load_pd(to_j[k]), rows_lo[k]));
                _mm256_store_pd(to_j[k] + 4, _mm256_add_pd(_mm256_load_pd(to_j[k] + 4), rows_hi[k]));
              }
            }
            for (int f = 0; f < kSums; ++f) {
              alignas(32) double lanes[4];
              _mm256_store_pd(lanes, acc[f]);
              sum_i[f] = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
            }
          }
#endif
          for (; q < end; ++q) {
            const double* vj = &values[std::size_t{b.j[q]} * kValues];
            double* to_j = &sums[std::size_t{b.j[q]} * kSums];
            double dv[D], v_dot_x = 0;
            for (int d = 0; d < D; ++d) {
              dv[d] = vi[d] - vj[d];
              v_dot_x += dv[d] * b.dx[d][q];
            }
            const double phi = h * v_dot_x / (b.r2[q] + eta2);
            const double viscous =
                v_dot_x < 0 ? -alpha * 0.5 * (vi[kC] + vj[kC]) * phi / (0.5 * (vi[kRho] + vj[kRho])) : 0.0;
            const double wr = v_dot_x * b.F[q], wa = (vi[kPOverRho2] + vj[kPOverRho2] + viscous) * b.F[q];
            sum_i[kSumRho] += vj[kVolume] * wr;
            to_j[kSumRho] += vi[kVolume] * wr;
            for (int d = 0; d < D; ++d) {
              sum_i[kSumA + d] += vj[kMass] * wa * b.dx[d][q];
              sum_i[kSumX + d] += vj[kVolume] * b.W[q] * dv[d];
              to_j[kSumA + d] -= vi[kMass] * wa * b.dx[d][q];
              to_j[kSumX + d] -= vi[kVolume] * b.W[q] * dv[d];
            }
          }
          double* to_i = &sums[i * kSums];
          for (int f = 0; f < kSums; ++f) to_i[f] += sum_i[f];
        }
      });
  const auto a = p.vector_field(ParticleSet::acceleration_names());
  const auto correction = p.vector_field(ParticleSet::position_correction_names());
  double* drho = p.field("drho");
  const auto fluid = static_cast<std::ptrdiff_t>(p.fluid_count());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < fluid; ++i) {
    const double* sum = &sums[static_cast<std::size_t>(i) * kSums];
    drho[i] = rho[i] * sum[kSumRho];
    for (int d = 0; d < D; ++d) {
      a[d][i] = c.gravity[d] - sum[kSumA + d];
      correction[d][i] = -epsilon * sum[kSumX + d];
    }
  }
}

/// Largest difference between two sets of rate fields, each field's relative to its largest
/// magnitude; infinite where b is not finite (a row the evaluation did not write: poison_rates).
double relative_difference(const std::vector<std::vector<double>>& a, const std::vector<std::vector<double>>& b) {
  double worst = 0;
  for (std::size_t f = 0; f < a.size(); ++f) {
    double diff = 0, scale = 0;
    for (std::size_t i = 0; i < a[f].size(); ++i) {
      if (!std::isfinite(b[f][i])) return std::numeric_limits<double>::infinity();
      diff = std::max(diff, std::abs(a[f][i] - b[f][i]));
      scale = std::max(scale, std::abs(a[f][i]));
    }
    worst = std::max(worst, scale > 0 ? diff / scale : diff);
  }
  return worst;
}

/// The fluid's rate fields the paper's rates write: drho, then a and the XSPH velocity per
/// component.
template <class Particles>
auto rate_field_pointers(Particles& p) {
  std::vector<decltype(p.field("drho"))> fields{p.field("drho")};
  for (int d = 0; d < p.dimension(); ++d) {
    fields.push_back(p.field(ParticleSet::acceleration_names()[d]));
    fields.push_back(p.field(ParticleSet::position_correction_names()[d]));
  }
  return fields;
}

std::vector<std::vector<double>> rate_fields(const ParticleSet& p) {
  std::vector<std::vector<double>> out;
  for (const double* field : rate_field_pointers(p)) out.emplace_back(field, field + p.fluid_count());
  return out;
}

/// NaN in the fluid rows of the rate fields, so that a row an evaluation leaves unwritten
/// shows in relative_difference (the composed evaluation before it wrote every row).
void poison_rates(ParticleSet& p) {
  for (double* field : rate_field_pointers(p))
    std::fill_n(field, p.fluid_count(), std::numeric_limits<double>::quiet_NaN());
}

/// solver_jittered's largest move of a fluid particle along each axis, in particle spacings.
constexpr double kJitter = 0.25;

/// Moves every fluid particle by a uniform random offset in [-amplitude, amplitude) along each
/// axis (a fixed seed: every run the same), before the first step.
void jitter_fluid(Simulation& simulation, double amplitude) {
  ParticleSet& p = simulation.particles();
  const auto x = p.vector_field(ParticleSet::position_names());
  std::mt19937_64 random(17);
  std::uniform_real_distribution<double> offset(-amplitude, amplitude);
  for (std::size_t i = 0; i < p.fluid_count(); ++i)
    for (int d = 0; d < p.dimension(); ++d) x[d][i] += offset(random);
}

/// steps_per_rep: the steps of each repetition; 0 for about 4 million particle-steps (at least 4).
int run_case(std::size_t particles, int dimension, const std::string& variant, int requested_threads, int reps,
             std::size_t steps_per_rep, const std::string& cell_size) {
  spdlog::set_level(spdlog::level::warn);
  json raw = bench_scene(particles, dimension, variant);
  raw["run"]["cell_size"] = cell_size;
  const fs::path dir = fs::temp_directory_path() / fmt::format("sphlab_bench_{}", getpid());
  fs::create_directories(dir);
  Scene scene = resolve_scene(raw, "bench");
  scene.context.output_dir = dir;
  const double dt = raw["run"]["time_step"]["dt"];
  const std::size_t n = scene.context.fluid_count;
  // 0: the thread count sphlab run would choose (the cores other processes leave idle, one
  // per kParticlesPerThread fluid particles).
  const int threads = limit_to_particles(choose_thread_count(requested_threads, 0.5), n).threads;
  omp_set_num_threads(threads);
  // About 4 million particle-steps per repetition (at least 4 steps) unless given; 2 warm-up steps.
  const std::size_t steps = steps_per_rep > 0 ? steps_per_rep : std::max<std::size_t>(4, 4'000'000 / n);
  Simulation simulation(scene);
  simulation.initialise();
  if (variant == "solver_jittered") jitter_fluid(simulation, kJitter * raw["fluid"][0]["spacing"].get<double>());
  RunOptions options;
  options.show_progress = false;
  options.final_checkpoint = false;
  // Warm-up: the sweep's scratch grows to its size, pages are touched.
  for (int k = 0; k < 2; ++k) simulation.advance();

  std::vector<double> wall, cpu, per_phase[7], per_particle_wall;
  const bool once = simulation.pairs_once();  // the scene's sweep (run.pair_sweep auto)
  const HostCpuTimes host_before = host_cpu_times();
  for (int r = 0; r < reps; ++r) {
    if (once) {  // the same steps with the per-particle sweep, alternated with the scene's
      simulation.select_pair_sweep(false);
      const double w0 = wall_seconds();
      for (std::size_t k = 0; k < steps; ++k) simulation.advance();
      per_particle_wall.push_back(wall_seconds() - w0);
      simulation.select_pair_sweep(true);
    }
    const PhaseTimes before = simulation.phase_times();
    const double w0 = wall_seconds(), c0 = process_cpu_seconds();
    for (std::size_t k = 0; k < steps; ++k) simulation.advance();
    wall.push_back(wall_seconds() - w0);
    cpu.push_back(process_cpu_seconds() - c0);
    const PhaseTimes& after = simulation.phase_times();
    const double phases[7] = {after.binning - before.binning,
                              after.pair_sweep - before.pair_sweep,
                              after.boundary - before.boundary,
                              after.eos - before.eos,
                              after.reorder - before.reorder,
                              after.integration() - before.integration(),
                              static_cast<double>(after.rate_evaluations - before.rate_evaluations)};
    for (int k = 0; k < 7; ++k) per_phase[k].push_back(phases[k]);
  }
  // The machine during the timed steps: stolen time and the cores other processes kept busy
  // (what makes one run of a shared virtual machine slower than another of the same build).
  const HostLoad host = host_load(host_before, host_cpu_times());
  double own_cores = 0;
  for (int r = 0; r < reps; ++r) own_cores += cpu[r] / wall[r] / reps;
  const double stolen_cores = host.steal_fraction * std::thread::hardware_concurrency();
  const double other_cores = std::max(0.0, host.busy_cores - stolen_cores - own_cores);
  // Observers, trackers and the stability monitor: the same steps through Simulation::run.
  double observer_seconds = 0, monitor_seconds = 0, run_wall = 0;
  if (variant.rfind("paper", 0) == 0) {
    json observed_raw = raw;
    observed_raw["run"]["t_end"] = static_cast<double>(steps) * dt;
    Scene observed = resolve_scene(observed_raw, "bench");
    observed.context.output_dir = dir;
    Simulation with_observers(observed);
    with_observers.initialise();
    const double w0 = wall_seconds();
    with_observers.run(options);
    run_wall = wall_seconds() - w0;
    observer_seconds = with_observers.phase_times().observers;
    monitor_seconds = with_observers.phase_times().monitor;
  }

  // Neighbours and candidates per particle (cold path, every fluid particle).
  const auto& start = simulation.grid().cell_start();
  const CellGrid& grid = simulation.grid();
  double neighbours = 0, candidates = 0;
  for (std::size_t i = 0; i < n; ++i) {
    neighbours += static_cast<double>(simulation.neighbour_count(i));
    const std::uint32_t cell = grid.cell_of(i);
    const int nx = grid.cells(0), ny = grid.cells(1), nz = grid.cells(2), reach = grid.reach();
    const int cx = static_cast<int>(cell % nx), cy = static_cast<int>(cell / nx % ny),
              cz = static_cast<int>(cell / nx / ny);
    for (int z = std::max(cz - reach, 0); z <= std::min(cz + reach, nz - 1); ++z)
      for (int y = std::max(cy - reach, 0); y <= std::min(cy + reach, ny - 1); ++y) {
        const std::size_t row = (static_cast<std::size_t>(z) * ny + y) * nx;
        candidates += start[row + std::min(cx + reach, nx - 1) + 1] - start[row + std::max(cx - reach, 0)];
      }
  }
  neighbours /= static_cast<double>(n);
  candidates /= static_cast<double>(n);

  // Composed (per particle and each pair once) against hand-fused (2D per particle; each pair
  // once, with the composed sweep's technique) and hand-written (each pair once, in registers)
  // rate evaluations on the same state (those of the paper's terms: none for delta+ SPH).
  const bool hand_written = variant != "solver_delta_plus";
  double composed_eval = 0, fused_eval = 0, fused_difference = -1, pairs_once_eval = 0, pairs_once_difference = -1;
  double composed_once_eval = 0, composed_once_difference = -1, fused_once_eval = 0, fused_once_difference = -1;
  if (variant != "paper_no_xsph") {
    std::vector<double> composed_times, fused_times, pairs_once_times, composed_once_times, fused_once_times;
    const int evaluations = std::max(3, static_cast<int>(2'000'000 / n));
    std::vector<std::vector<double>> composed_rates, fused_rates;
    for (int k = 0; k < evaluations; ++k) {
      simulation.select_pair_sweep(false);
      double t = wall_seconds();
      simulation.compute_rates();
      composed_times.push_back(wall_seconds() - t);
      if (k == 0) composed_rates = rate_fields(simulation.particles());
      if (once) {
        simulation.select_pair_sweep(true);
        if (k == 0) poison_rates(simulation.particles());
        t = wall_seconds();
        simulation.compute_rates();
        composed_once_times.push_back(wall_seconds() - t);
        if (k == 0) composed_once_difference = relative_difference(composed_rates, rate_fields(simulation.particles()));
      }
      if (!hand_written) continue;
      if (dimension == 2) {
        if (k == 0) poison_rates(simulation.particles());
        t = wall_seconds();
        fused_paper_rates(simulation, 0.06, 0.03);
        fused_times.push_back(wall_seconds() - t);
        if (k == 0) fused_rates = rate_fields(simulation.particles());
      }
      // A hand-written each-pair-once evaluation of dimension 2 or 3, timed; its rates against
      // the composed ones on the first round (written over poisoned fields).
      const auto time_once = [&](auto evaluate_2d, auto evaluate_3d, std::vector<double>& times, double& difference) {
        if (k == 0) poison_rates(simulation.particles());
        const double start = wall_seconds();
        if (dimension == 2)
          evaluate_2d(simulation, 0.06, 0.03);
        else
          evaluate_3d(simulation, 0.06, 0.03);
        times.push_back(wall_seconds() - start);
        if (k == 0) difference = relative_difference(composed_rates, rate_fields(simulation.particles()));
      };
      time_once(fused_once_paper_rates<2>, fused_once_paper_rates<3>, fused_once_times, fused_once_difference);
      time_once(pairs_once_paper_rates<2>, pairs_once_paper_rates<3>, pairs_once_times, pairs_once_difference);
    }
    composed_eval = median(composed_times);
    pairs_once_eval = median(pairs_once_times);
    fused_once_eval = median(fused_once_times);
    if (once) composed_once_eval = median(composed_once_times);
    simulation.select_pair_sweep(once);
    if (dimension == 2 && hand_written) {
      fused_eval = median(fused_times);
      fused_difference = relative_difference(composed_rates, fused_rates);
    }
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  fs::remove_all(dir);

  const double w = median(wall);
  auto phase = [&](int k) { return median(per_phase[k]) / static_cast<double>(steps); };
  const double evaluations_per_step = median(per_phase[6]) / static_cast<double>(steps);
  const double pairs_per_step = evaluations_per_step * neighbours * static_cast<double>(n);
  const json result = {
      {"particles", n},
      {"threads_chosen", threads},
      {"dimension", dimension},
      {"variant", variant},
      {"cell_size", simulation.grid().cell_size()},
      {"threads", threads},
      {"openmp_wait", openmp_wait_description()},
      {"steps", steps},
      {"reps", reps},
      {"ghosts", simulation.particles().halo_count()},
      {"wall_particles", simulation.particles().wall_count()},
      {"neighbours_per_particle", neighbours},
      {"candidates_per_particle", candidates},
      {"wall_per_step_s", w / static_cast<double>(steps)},
      {"cpu_per_step_s", median(cpu) / static_cast<double>(steps)},
      {"host_steal_fraction", host.valid ? json(host.steal_fraction) : json(nullptr)},
      {"other_busy_cores", host.valid ? json(other_cores) : json(nullptr)},
      // With observers, the rate of the whole run (observers, trackers and monitor included).
      {"particle_steps_per_s", static_cast<double>(n * steps) / (variant.rfind("solver", 0) == 0 ? w : run_wall)},
      {"pairs_once", once},
      // The solver's steps with the per-particle sweep (where the case runs each pair once).
      {"per_particle_sweep_steps_per_s",
       once ? json(static_cast<double>(n * steps) / median(per_particle_wall)) : json(nullptr)},
      {"ns_per_pair", 1e9 * phase(1) / pairs_per_step},
      {"binning_s", phase(0)},
      {"pair_sweep_s", phase(1)},
      {"ghosts_s", phase(2)},
      {"eos_s", phase(3)},
      {"reorder_s", phase(4)},
      {"integration_s", phase(5)},
      {"observers_s", observer_seconds / static_cast<double>(steps)},
      {"monitor_s", monitor_seconds / static_cast<double>(steps)},
      {"run_wall_per_step_s", run_wall / static_cast<double>(steps)},
      {"composed_eval_s", composed_eval},
      {"fused_eval_s", fused_eval},
      {"fused_relative_difference", fused_difference},
      {"composed_once_eval_s", composed_once_eval},
      {"composed_once_relative_difference", composed_once_difference},
      {"fused_once_eval_s", fused_once_eval},
      {"fused_once_relative_difference", fused_once_difference},
      {"pairs_once_eval_s", pairs_once_eval},
      {"pairs_once_relative_difference", pairs_once_difference},
      {"memory_bytes_per_particle", static_cast<double>(simulation.memory_bytes()) / static_cast<double>(n)},
      {"peak_rss_bytes", static_cast<double>(usage.ru_maxrss) * 1024.0}};
  std::cout << result.dump() << std::endl;
  return 0;
}

/// The 2D paper scheme's arithmetic per pair, counted in the sweep as written (sqrt and
/// divisions as one flop): distance 5, kernel W and F 17, v_ij 2, continuity 6, pressure 7,
/// artificial viscosity 23, XSPH 5.
constexpr double kPaperFlopsPerPair = 65;
/// Its compulsory memory traffic per particle and evaluation: x, v, rho, p, m, c, V read (9
/// doubles) and a, drho, the XSPH velocity read and written (10).
constexpr double kPaperBytesPerParticle = 19 * 8;

struct CaseSpec {
  std::size_t particles;
  int dimension;
  std::string variant;
};

json run_child(const std::string& self, const CaseSpec& c, int threads, int reps) {
  const std::string command = fmt::format("'{}' case --particles {} --dimension {} --variant {} --threads {} --reps {}",
                                          self, c.particles, c.dimension, c.variant, threads, reps);
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error("cannot run " + command);
  std::string output;
  char buffer[4096];
  while (fgets(buffer, sizeof buffer, pipe) != nullptr) output += buffer;
  if (pclose(pipe) != 0) throw std::runtime_error("benchmark case failed: " + command);
  return json::parse(output.substr(output.rfind('{')));
}

std::string machine_line() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line, model = "unknown CPU";
  while (std::getline(cpuinfo, line))
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  return fmt::format("{}, {} hardware threads, compiled with {} {}", model, std::thread::hardware_concurrency(),
#if defined(__clang__)
                     "clang", __clang_version__
#else
                     "g++", __VERSION__
#endif
  );
}

int run_driver(const std::string& self, bool quick, int reps, const std::string& csv_path,
               const std::string& markdown_path) {
  std::vector<CaseSpec> cases;
  const std::vector<std::size_t> sizes =
      quick ? std::vector<std::size_t>{1000, 10000} : std::vector<std::size_t>{1000, 10000, 100000, 1000000};
  for (std::size_t s : sizes) cases.push_back({s, 2, "solver"});
  // The same from a disordered start: rows of pairs of varying length, as in a moving flow.
  for (std::size_t s : quick ? std::vector<std::size_t>{10000} : std::vector<std::size_t>{10000, 100000})
    cases.push_back({s, 2, "solver_jittered"});
  // The DualSPHysics anchor's integrator (one rate evaluation per step).
  for (std::size_t s : quick ? std::vector<std::size_t>{10000} : std::vector<std::size_t>{100000, 1000000})
    cases.push_back({s, 2, "solver_verlet"});
  cases.push_back({quick ? 5000u : 50000u, 3, "solver"});
  // Wall-particle boundaries against the ghost walls of "solver" (same fluid, walls extra).
  for (std::size_t s : quick ? std::vector<std::size_t>{10000} : std::vector<std::size_t>{10000, 100000, 1000000})
    for (const char* v : {"solver_dynamic_particles", "solver_modified_dynamic", "solver_generalised_wall"})
      cases.push_back({s, 2, v});
  const std::size_t variant_size = quick ? 5000 : 100000;
  for (const char* v : {"paper", "paper_no_xsph", "paper_no_tracker", "paper_no_observers", "solver_delta_plus"})
    cases.push_back({variant_size, 2, v});

  const bench::MachineLimits limits = bench::measure_machine_limits();
  std::cerr << fmt::format("peak {:.1f} / {:.1f} GFLOP/s, triad {:.1f} / {:.1f} GB/s (1 / all threads)\n",
                           limits.peak_flops_1_thread * 1e-9, limits.peak_flops_all_threads * 1e-9,
                           limits.bandwidth_1_thread * 1e-9, limits.bandwidth_all_threads * 1e-9);
  std::vector<json> rows;
  for (const auto& c : cases) {
    json one = run_child(self, c, 1, reps);
    const bool scaling = c.variant == "solver" || c.variant == "solver_verlet";
    const json two = scaling ? run_child(self, c, 2, reps) : json();
    one["particle_steps_per_s_2_threads"] = two.is_null() ? json(nullptr) : two["particle_steps_per_s"];
    one["host_steal_fraction_2_threads"] = two.is_null() ? json(nullptr) : two["host_steal_fraction"];
    one["speedup_2_threads"] =
        two.is_null() ? json(nullptr)
                      : json(two["particle_steps_per_s"].get<double>() / one["particle_steps_per_s"].get<double>());
    std::cerr << one.dump() << "\n";
    rows.push_back(one);
  }

  // Another process keeps one core busy: 1 thread, 2 threads, and the default thread count.
  std::vector<json> busy_rows;
  for (std::size_t size : quick ? std::vector<std::size_t>{10000} : std::vector<std::size_t>{10000, 100000}) {
    json row = {{"particles", size}};
    for (const auto& [threads, key] : {std::pair{1, "busy_1_thread"}, {2, "busy_2_threads"}, {0, "busy_default"}}) {
      const pid_t spinner = fork();
      if (spinner == 0)
        for (;;) __asm__ volatile("" ::: "memory");  // spins until killed
      const json result = run_child(self, {size, 2, "solver"}, threads, reps);
      kill(spinner, SIGKILL);
      waitpid(spinner, nullptr, 0);
      row[key] = result["particle_steps_per_s"];
      if (threads == 0) row["busy_default_threads"] = result["threads_chosen"];
    }
    std::cerr << row.dump() << "\n";
    busy_rows.push_back(row);
  }

  const std::vector<std::string> columns = {"dimension",
                                            "particles",
                                            "variant",
                                            "wall_particles",
                                            "neighbours_per_particle",
                                            "candidates_per_particle",
                                            "ns_per_pair",
                                            "particle_steps_per_s",
                                            "pairs_once",
                                            "per_particle_sweep_steps_per_s",
                                            "particle_steps_per_s_2_threads",
                                            "speedup_2_threads",
                                            "wall_per_step_s",
                                            "cpu_per_step_s",
                                            "host_steal_fraction",
                                            "host_steal_fraction_2_threads",
                                            "other_busy_cores",
                                            "binning_s",
                                            "pair_sweep_s",
                                            "ghosts_s",
                                            "eos_s",
                                            "reorder_s",
                                            "integration_s",
                                            "observers_s",
                                            "monitor_s",
                                            "composed_eval_s",
                                            "fused_eval_s",
                                            "fused_relative_difference",
                                            "composed_once_eval_s",
                                            "composed_once_relative_difference",
                                            "fused_once_eval_s",
                                            "fused_once_relative_difference",
                                            "pairs_once_eval_s",
                                            "pairs_once_relative_difference",
                                            "memory_bytes_per_particle",
                                            "peak_rss_bytes"};
  std::string csv;
  for (std::size_t k = 0; k < columns.size(); ++k) csv += (k ? "," : "") + columns[k];
  csv += "\n";
  for (const auto& r : rows) {
    for (std::size_t k = 0; k < columns.size(); ++k) {
      const json& v = r[columns[k]];
      csv += (k ? "," : "") + (v.is_string() ? v.get<std::string>() : v.is_null() ? std::string() : v.dump());
    }
    csv += "\n";
  }

  auto mega = [](const json& v) {
    return v.is_null() ? std::string("-") : fmt::format("{:.2f}", v.get<double>() * 1e-6);
  };
  auto ms = [](const json& v) { return fmt::format("{:.3f}", v.get<double>() * 1e3); };
  auto percent = [](const json& v) {
    return v.is_null() ? std::string("-") : fmt::format("{:.0f}", 100 * v.get<double>());
  };
  std::string md = fmt::format("Machine: {}. {} repetitions per case, medians.\n\n", machine_line(), reps);
  md +=
      "| case | particles | pair sweep | neighbours / candidates | ns per pair | M particle-steps/s, 1 thread | "
      "per-particle sweep | once / per particle | 2 threads | speed-up | bytes per particle | peak RSS MB | host "
      "steal %, 1 / 2 threads |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    const json& per_particle = r["per_particle_sweep_steps_per_s"];
    md += fmt::format(
        "| {}D {} | {} | {} | {:.1f} / {:.1f} | {:.2f} | {} | {} | {} | {} | {} | {:.0f} | {:.0f} | {} / {} |\n",
        r["dimension"].get<int>(), r["variant"].get<std::string>(), r["particles"].get<std::size_t>(),
        r["pairs_once"].get<bool>() ? "each pair once" : "per particle", r["neighbours_per_particle"].get<double>(),
        r["candidates_per_particle"].get<double>(), r["ns_per_pair"].get<double>(), mega(r["particle_steps_per_s"]),
        mega(per_particle),
        per_particle.is_null()
            ? std::string("-")
            : fmt::format("{:.2f}", r["particle_steps_per_s"].get<double>() / per_particle.get<double>()),
        mega(r["particle_steps_per_s_2_threads"]),
        r["speedup_2_threads"].is_null() ? std::string("-")
                                         : fmt::format("{:.2f}", r["speedup_2_threads"].get<double>()),
        r["memory_bytes_per_particle"].get<double>(), r["peak_rss_bytes"].get<double>() / 1e6,
        percent(r["host_steal_fraction"]), percent(r["host_steal_fraction_2_threads"]));
  }
  md +=
      "\nPer step, 1 thread, milliseconds (observers: those of the case, run every 10 steps, with the "
      "free-surface tracker they trigger):\n\n| case | particles | binning | pair sweep | ghosts | EOS+volumes | "
      "reorder | integration | observers | monitor | composed rates, per particle | hand-fused, per particle | "
      "fused/composed | max rel. difference | composed, each pair once | once / per particle | max rel. difference "
      "| hand-fused, each pair once | fused / composed once | max rel. difference | hand-written in registers, each "
      "pair once | registers / composed once | max rel. difference |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    const bool fused = r["fused_eval_s"].get<double>() > 0, once = r["pairs_once_eval_s"].get<double>() > 0;
    const bool composed_once = r["composed_once_eval_s"].get<double>() > 0;
    const bool fused_once = r["fused_once_eval_s"].get<double>() > 0;
    const double once_reference = composed_once ? r["composed_once_eval_s"].get<double>() : 0.0;
    md += fmt::format(
        "| {}D {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} "
        "| {} | {} |\n",
        r["dimension"].get<int>(), r["variant"].get<std::string>(), r["particles"].get<std::size_t>(),
        ms(r["binning_s"]), ms(r["pair_sweep_s"]), ms(r["ghosts_s"]), ms(r["eos_s"]), ms(r["reorder_s"]),
        ms(r["integration_s"]), ms(r["observers_s"]), ms(r["monitor_s"]),
        r["composed_eval_s"].get<double>() > 0 ? ms(r["composed_eval_s"]) : "-", fused ? ms(r["fused_eval_s"]) : "-",
        fused ? fmt::format("{:.2f}", r["fused_eval_s"].get<double>() / r["composed_eval_s"].get<double>()) : "-",
        fused ? fmt::format("{:.1e}", r["fused_relative_difference"].get<double>()) : "-",
        composed_once ? ms(r["composed_once_eval_s"]) : "-",
        composed_once ? fmt::format("{:.2f}", once_reference / r["composed_eval_s"].get<double>()) : "-",
        composed_once ? fmt::format("{:.1e}", r["composed_once_relative_difference"].get<double>()) : "-",
        fused_once ? ms(r["fused_once_eval_s"]) : "-",
        fused_once && composed_once ? fmt::format("{:.2f}", r["fused_once_eval_s"].get<double>() / once_reference)
                                    : "-",
        fused_once ? fmt::format("{:.1e}", r["fused_once_relative_difference"].get<double>()) : "-",
        once ? ms(r["pairs_once_eval_s"]) : "-",
        once && composed_once ? fmt::format("{:.2f}", r["pairs_once_eval_s"].get<double>() / once_reference) : "-",
        once ? fmt::format("{:.1e}", r["pairs_once_relative_difference"].get<double>()) : "-");
  }
  md += fmt::format(
      "\nRoofline, 1 thread: this CPU's measured peak is {:.1f} GFLOP/s (FMA on 4-wide vectors; {:.1f} on "
      "all threads) and its triad bandwidth {:.1f} GB/s ({:.1f} on all threads). The 2D paper scheme does "
      "about {} flops per pair (sqrt and divisions counted as one) and must move about {} bytes per particle "
      "and evaluation (fields read and rates written), {:.1f} per pair at 20 neighbours: its bound is "
      "{:.2f} ns per pair (arithmetic; memory {:.2f}).\n\n| case | particles | ns per pair | bound | "
      "fraction of the bound |\n|---|---|---|---|---|\n",
      limits.peak_flops_1_thread * 1e-9, limits.peak_flops_all_threads * 1e-9, limits.bandwidth_1_thread * 1e-9,
      limits.bandwidth_all_threads * 1e-9, kPaperFlopsPerPair, kPaperBytesPerParticle, kPaperBytesPerParticle / 20.0,
      1e9 * kPaperFlopsPerPair / limits.peak_flops_1_thread,
      1e9 * kPaperBytesPerParticle / 20.0 / limits.bandwidth_1_thread);
  for (const auto& r : rows) {
    if (r["dimension"].get<int>() != 2 || r["variant"] == "solver_delta_plus") continue;  // another scheme's flops
    const double bytes_per_pair = kPaperBytesPerParticle / r["neighbours_per_particle"].get<double>();
    const double bound =
        1e9 * std::max(kPaperFlopsPerPair / limits.peak_flops_1_thread, bytes_per_pair / limits.bandwidth_1_thread);
    md += fmt::format("| 2D {} | {} | {:.2f} | {:.2f} | {:.2f} |\n", r["variant"].get<std::string>(),
                      r["particles"].get<std::size_t>(), r["ns_per_pair"].get<double>(), bound,
                      bound / r["ns_per_pair"].get<double>());
  }
  md +=
      "\nWith another process keeping one core busy (a spinning child of the benchmark), 2D solver, M "
      "particle-steps/s:\n\n| particles | 1 thread | 2 threads | 2 / 1 | default threads (chosen) |\n"
      "|---|---|---|---|---|\n";
  for (const auto& r : busy_rows)
    md += fmt::format("| {} | {} | {} | {:.2f} | {} ({}) |\n", r["particles"].get<std::size_t>(),
                      mega(r["busy_1_thread"]), mega(r["busy_2_threads"]),
                      r["busy_2_threads"].get<double>() / r["busy_1_thread"].get<double>(), mega(r["busy_default"]),
                      r["busy_default_threads"].get<int>());
  std::cout << md;
  if (!csv_path.empty()) write_file_atomic(csv_path, csv);
  if (!markdown_path.empty()) write_file_atomic(markdown_path, md);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  bound_openmp_spin_wait(argv);  // first: it may start the program again
  CLI::App app("sphlab-bench: speed of the paper's scheme, 1 and 2 threads (docs/benchmarks.md)", "sphlab-bench");
  app.set_version_flag("--version", std::string("sphlab-bench ") + kVersion);
  bool quick = false;
  int reps = 3;
  std::string csv_path, markdown_path;
  app.add_flag("--quick", quick, "small sizes only (a minute instead of several)");
  app.add_option("--reps", reps, "repetitions per case (medians are reported)")->check(CLI::Range(1, 1000));
  app.add_option("--csv", csv_path, "also write the table as CSV")->type_name("FILE");
  app.add_option("--markdown", markdown_path, "also write the tables as Markdown")->type_name("FILE");
  app.footer("exit codes: 0 done; 1 internal error; 2 bad command line");

  long particles = 10000;
  int dimension = 2, threads = 1;
  std::string variant = "solver";
  CLI::App* one = app.add_subcommand("case", "run one case and print one JSON line (what the driver collects)");
  one->add_option("--particles", particles, "fluid particles")->check(CLI::Range(100L, 50'000'000L));
  one->add_option("--dimension", dimension, "2 or 3")->check(CLI::IsMember({2, 3}));
  one->add_option("--variant", variant, "solver, solver_verlet, solver_dynamic_particles, ... (see the source)");
  one->add_option(
         "--threads", threads,
         fmt::format("OpenMP threads (0: the cores other processes leave idle, at most one per {} fluid particles)",
                     kParticlesPerThread))
      ->check(CLI::NonNegativeNumber);
  one->add_option("--reps", reps, "repetitions")->check(CLI::Range(1, 1000));
  std::string cell_size = "auto";
  one->add_option("--cell-size", cell_size, "the scene's run.cell_size (docs/scene-format.md)");
  long steps = 0;
  one->add_option("--steps", steps,
                  "steps per repetition (0: about 4 million particle-steps, at least 4; where the case runs "
                  "each pair once, each repetition first runs as many with the per-particle sweep; the flow "
                  "moves on with them, and with it the neighbour count)")
      ->check(CLI::Range(0L, 100'000'000L));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "sphlab-bench: " << e.what() << " (see sphlab-bench --help)\n";
    return kExitBadInput;
  }
  try {
    if (one->parsed())
      return run_case(static_cast<std::size_t>(particles), dimension, variant, threads, reps,
                      static_cast<std::size_t>(steps), cell_size);
    return run_driver(fs::read_symlink("/proc/self/exe").string(), quick, reps, csv_path, markdown_path);
  } catch (const InputError& e) {
    std::cerr << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "sphlab-bench: " << e.what() << "\n";
    return kExitInternal;
  }
}
