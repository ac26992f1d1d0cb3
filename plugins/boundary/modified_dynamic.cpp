// Modified dynamic boundary particles (mDBC; English et al. 2022), as in DualSPHysics 5: the
// walls are layers of wall particles (framework/src/wall_geometry.cpp) that are not
// integrated. Each wall particle w has a ghost node g, its mirror image through the wall
// surface into the fluid. Before the rate sweep, the fluid density is extrapolated to g with a
// first-order corrected (linear MLS) fit over the fluid neighbours j of g, V_j = m_j / rho_j,
// W_gj = W(|x_g - x_j|), grad W_gj = F (x_g - x_j):
//   [ sum V_j W_gj        sum V_j (x_j - x_g)^T W_gj        ] [ rho_g      ]   [ sum V_j rho_j W_gj      ]
//   [ sum V_j grad W_gj   sum V_j grad W_gj (x_j - x_g)^T   ] [ grad rho_g ] = [ sum V_j rho_j grad W_gj ]
// (a (D+1) x (D+1) system per wall particle, solved with Eigen), and the wall takes
//   rho_w = rho_g + (x_w - x_g) . grad rho_g,   p_w = EOS(rho_w).
// Where the system is ill-conditioned (|det| of the matrix over its zeroth moment below
// `determinant_threshold`, e.g. a node at the free surface with few neighbours) the Shepard
// value rho_w = sum V_j rho_j W_gj / sum V_j W_gj is used; with no fluid neighbour, rho_w = rho0.
// With clamp_density, rho_w >= rho0 (as DBC does; a wall below rho0 would pull fluid in).
// Walls carry their own (zero) velocity into every term (DualSPHysics' mDBC "no-slip" velocity
// extrapolation is not implemented).
#include <omp.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "boundary/wall_particle_params.hpp"
#include "sphlab/pair_pass.hpp"
#include "sphlab/wall_geometry.hpp"

namespace sphlab {
namespace {

/// A ghost node's fluid neighbours j within the support (gather_near: j, x_g - x_j and
/// |x_g - x_j|^2, and the kernel's W and F of each in the arrays it grew for them), one per
/// thread, kept between nodes and rate evaluations, on cache lines of its own.
struct alignas(kCacheLineBytes) NodeNeighbours {
  SweepScratch::Arrays within;
};

/// The wall_state pass: wall density, pressure, volume and sound speed from the ghost nodes.
/// It runs entirely in prepare() (each node gathers its own neighbours, which are not the
/// wall particle's), so it acts on no kind in the sweep itself.
class GhostNodeExtrapolation : public PairTerm {
 public:
  GhostNodeExtrapolation(const SceneContext& context, double threshold, bool clamp)
      : rho0_(context.rho0), radius_(context.support_radius), threshold_(threshold), clamp_(clamp) {}
  SweepStage stage() const override { return SweepStage::wall_state; }
  bool acts_on(Kind, const StateLayout&) const override { return false; }
  void prepare(const SweepView& view) override {
    // Each thread's own (not thread_local: in this shared library each use of one was a call).
    per_thread_.resize(static_cast<std::size_t>(omp_get_max_threads()));
    if (view.particles.dimension() == 2)
      extrapolate<2>(view);
    else
      extrapolate<3>(view);
  }
  void accumulate(const PairBlock&) const override {}

 private:
  template <int D>
  void extrapolate(const SweepView& view) {
    using Matrix = Eigen::Matrix<double, D + 1, D + 1>;
    using Vector = Eigen::Matrix<double, D + 1, 1>;
    ParticleSet& p = view.particles;
    const Kernel& kernel = view.kernel;
    const EquationOfState& eos = view.equation_of_state;
    const CellGrid& grid = view.grid;
    const auto x = p.vector_field(ParticleSet::position_names());
    const auto node = p.vector_field(ghost_node_names());
    const double *mass = p.field("mass"), *volume = p.field("volume");
    const std::uint8_t* role = p.kind();
    double *rho = p.field("rho"), *pressure = p.field("p"), *volume_out = p.field("volume");
    double* sound_speed = p.has_field("c") ? p.field("c") : nullptr;
    const double radius2 = radius_ * radius_;
    const auto first = static_cast<std::ptrdiff_t>(p.first(Kind::wall));
    const auto last = static_cast<std::ptrdiff_t>(p.persistent_count());
    // The fluid in the cell order: the nodes gather fluid only, and skip the stencil rows
    // without (most of a tank's walls are far from it).
    fluid_in_cells_.build(grid, role, static_cast<std::uint8_t>(Kind::fluid));
    const RoleCountInCellOrder& fluid_in_cells = fluid_in_cells_;
    // Reads fluid rows only and writes wall rows only: the walls are independent.
#pragma omp parallel
    {
      const auto t = static_cast<std::size_t>(omp_get_thread_num());
      NodeNeighbours& near = per_thread_[t];
#pragma omp for schedule(dynamic, 64)
      for (std::ptrdiff_t w = first; w < last; ++w) {
        double g[3] = {0, 0, 0};
        for (int d = 0; d < D; ++d) g[d] = node[d][w];
        // The node's fluid neighbours (the sweeps' compaction over the rows of its stencil that
        // hold fluid, in the cell order), then their kernel values in one call (as the sweeps'),
        // then the sums in the candidates' order.
        SweepScratch::Arrays& within = near.within;
        const std::size_t n = gather_near(grid, g, radius2, within, &fluid_in_cells);
        kernel.evaluate(within.r2.data(), within.W.data(), within.F.data(), n);
        // Element by element in scalars (an Eigen vector built in parts went through the stack:
        // its loads stalled on the stores, a fifth of the pass).
        double A_sum[D + 1][D + 1] = {}, b_sum[D + 1] = {};
        for (std::size_t q = 0; q < n; ++q) {
          double weights[D + 1], moments[D + 1];  // [W, grad W], [1, x_j - x_g]
          weights[0] = within.W[q];
          moments[0] = 1.0;
          for (int d = 0; d < D; ++d) {
            weights[1 + d] = within.F[q] * within.dx[d][q];
            moments[1 + d] = -within.dx[d][q];
          }
          const std::uint32_t j = within.j[q];
          const double volume_j = volume[j], volume_rho_j = volume[j] * rho[j];
          for (int a = 0; a <= D; ++a) {
            const double weight = volume_j * weights[a];
            for (int c = 0; c <= D; ++c) A_sum[a][c] += weight * moments[c];
            b_sum[a] += volume_rho_j * weights[a];
          }
        }
        Matrix A;
        Vector b;
        for (int a = 0; a <= D; ++a) {
          for (int c = 0; c <= D; ++c) A(a, c) = A_sum[a][c];
          b[a] = b_sum[a];
        }
        double rho_w = rho0_;
        if (A(0, 0) > 0) {
          // Conditioning of the matrix over its zeroth moment (the determinant is dimensionless:
          // about 1 for a full support, towards 0 as the support empties).
          if (std::abs((A / A(0, 0)).determinant()) > threshold_) {
            const Vector solution = A.partialPivLu().solve(b);
            double correction = 0;  // (x_w - x_g) . grad rho_g
            for (int d = 0; d < D; ++d) correction += (x[d][w] - g[d]) * solution[1 + d];
            rho_w = solution[0] + correction;
          } else {
            rho_w = b[0] / A(0, 0);  // Shepard
          }
        }
        if (clamp_) rho_w = std::max(rho_w, rho0_);
        rho[w] = rho_w;
        volume_out[w] = mass[w] / rho_w;
      }
    }
    // The walls' pressure and sound speed as the fluid's (EquationOfState::update).
    eos.update(rho + first, pressure + first, sound_speed != nullptr ? sound_speed + first : nullptr,
               static_cast<std::size_t>(last - first));
  }

  double rho0_, radius_, threshold_;
  std::vector<NodeNeighbours> per_thread_;
  RoleCountInCellOrder fluid_in_cells_;
  bool clamp_;
};

class ModifiedDynamic : public Boundary {
 public:
  ModifiedDynamic(const Params& params, const SceneContext& context)
      : context_(context),
        layers_(wall_layers(params, context, "modified_dynamic")),
        threshold_(params.number("determinant_threshold")),
        clamp_(params.boolean("clamp_density")) {}
  WallParticleSpec wall_particles() const override {
    WallParticleSpec spec;
    spec.layers = layers_;
    spec.hydrostatic_start = true;
    spec.ghost_nodes = true;
    return spec;
  }
  std::vector<std::unique_ptr<PairTerm>> pair_terms() const override {
    std::vector<std::unique_ptr<PairTerm>> terms;
    terms.push_back(std::make_unique<GhostNodeExtrapolation>(context_, threshold_, clamp_));
    return terms;
  }
  void update_ghosts(ParticleSet& particles) const override { particles.resize_halos(0); }

 private:
  SceneContext context_;
  int layers_;
  double threshold_;
  bool clamp_;
};

const Registrar<ModifiedDynamic> registrar{
    {"boundary",
     "modified_dynamic",
     "modified dynamic boundary particles (mDBC): wall density extrapolated from a ghost node mirrored into the fluid",
     "English, Dominguez, Vacondio, Crespo, Stansby, Lind, Chiapponi, Gomez-Gesteira, Comp. Part. Mech. 9 (2022) 1",
     {wall_layers_param(),
      ParamSpec::number("determinant_threshold", 0.05, 0, 1, "-",
                        "below this |det| of the system over its zeroth moment, the Shepard value is used "
                        "(1e-3 diverged in the 800-particle dam break at the run-up, 0.05 did not)"),
      ParamSpec::boolean("clamp_density", true, "keep wall density >= rho0")}}};

}  // namespace
}  // namespace sphlab
