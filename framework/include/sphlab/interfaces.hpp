#pragma once
// The plugin interfaces. Cold interfaces (boundary, integrator, time step, observer, EOS) are
// called once per pass; the hot ones (kernel, pair terms) once per block of 16 particles of
// the neighbour sweep, with the dimension fixed at compile time inside: no virtual call per pair.
#include <array>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "sphlab/integrated_state.hpp"
#include "sphlab/neighbours.hpp"
#include "sphlab/particles.hpp"
#include "sphlab/registry.hpp"

namespace sphlab {

class Simulation;
class Kernel;
class EquationOfState;

/// A face of the domain box that acts as a wall. Names: left/right (x), bottom/top (y),
/// back/front (z); y is vertical by convention (gravity is a scene vector, though).
struct Wall {
  std::string name;
  int axis = 0;
  int side = 0;  ///< 0: the min face, 1: the max face
  double position = 0;
  double outward_normal_sign() const { return side == 0 ? -1.0 : 1.0; }
};

/// Values derived from the scene before any plugin runs; every plugin constructor gets it.
struct SceneContext {
  int dimension = 2;
  std::array<double, 3> domain_lo{0, 0, 0};
  std::array<double, 3> domain_hi{0, 0, 0};
  std::vector<Wall> walls;
  std::array<bool, 3> periodic{false, false, false};  ///< axes along which the domain repeats
  double spacing = 0;                                 ///< dx, particle spacing of the fluid blocks [m]
  double h = 0;                                       ///< smoothing length [m]
  double support_radius = 0;                          ///< kappa * h [m]
  double rho0 = 1000;                                 ///< reference density [kg/m^3]
  double c0 = 0;                                      ///< reference sound speed [m/s]
  double v_max = 0;                                   ///< sqrt(2 g H) of the tallest fluid block [m/s]
  std::array<double, 3> gravity{0, 0, 0};
  double fluid_height = 0;   ///< H, height of the tallest fluid block [m]
  double fluid_width = 0;    ///< extent along x of the first fluid block [m]
  double fluid_base = 0;     ///< lowest y of the fluid blocks [m]
  double particle_mass = 0;  ///< rho0 dx^D [kg]
  std::size_t fluid_count = 0;
  std::size_t solid_count = 0;  ///< entries of /solids
  double output_interval = 0;   ///< default observer interval [s]
  std::vector<std::string> output_formats;
  std::filesystem::path output_dir;    ///< empty when only checking
  std::filesystem::path scene_folder;  ///< folder of the scene file (relative paths in it start here)
  double gravity_magnitude() const;
  const Wall* wall(const std::string& name) const;
};

class Kernel : public Plugin {
 public:
  virtual double support_factor() const = 0;           ///< kappa: W = 0 for r >= kappa h
  virtual double value(double r) const = 0;            ///< W(r, h)
  virtual double gradient_factor(double r) const = 0;  ///< (dW/dr) / r, 0 at r = 0
  /// W[k] = W(r_k) and F[k] = (dW/dr)/r at r_k = sqrt(r2[k]), k < n (F = 0 at r = 0).
  virtual void evaluate(const double* r2, double* W, double* F, std::size_t n) const = 0;
};

class EquationOfState : public Plugin {
 public:
  virtual double pressure(double rho) const = 0;
  virtual double density(double pressure) const = 0;  ///< inverse of pressure()
  virtual double sound_speed(double rho) const = 0;
  /// p[i] = pressure(rho[i]) (and c[i] = sound_speed(rho[i]) when c is not null), i < n, to
  /// round-off (Tait's with gamma 7 multiplies where pressure() calls pow).
  virtual void update(const double* rho, double* p, double* c, std::size_t n) const = 0;
};

/// The sweeps of one rate evaluation, in this order: the terms of a stage run in one fused
/// neighbour sweep after every term of the stages before it, so they read what those wrote
/// (wall particles' state from the fluid; correction matrices; gradients that use them, such
/// as the renormalised density gradient; then the rates).
enum class SweepStage : int { wall_state = 0, correction = 1, gradient = 2, rates = 3 };
inline constexpr int kSweepStages = 4;

/// What a pair term sees before its sweep: the particle fields (writable: it keeps pointers
/// and precomputes per-particle values), the models it may evaluate, the neighbour grid of
/// the current positions and the step being taken. Nothing else of the run loop.
struct SweepView {
  ParticleSet& particles;
  const Kernel& kernel;
  const EquationOfState& equation_of_state;
  const CellGrid& grid;
  double dt;  ///< the time step this evaluation's rates advance [s] (transport velocity)
};

/// A pair term: a sum over each fluid particle's neighbours, accumulating into particle
/// fields (rates, corrections or diagnostics). Density rate, pressure gradient, viscosity
/// treatments and trackers all have this shape. The terms of one stage (SweepStage) run in
/// one fused neighbour sweep: prepare() once, then accumulate() for each block of particles,
/// concurrently.
class PairTerm : public Plugin {
 public:
  /// Adds the fields this term reads or writes (called once, before the run).
  virtual void add_fields(ParticleSet& particles) const { (void)particles; }
  /// Fields the solver must zero before each evaluation (the term accumulates into them).
  virtual std::vector<std::string> accumulated_fields(int dimension) const {
    (void)dimension;
    return {};
  }
  /// Whether the term acts on (writes the rows of) particles of `kind`: fluid only unless a
  /// term says otherwise (continuity also acts on every kind that integrates the density).
  /// Its neighbours are every particle, persistent or halo, whatever their kind.
  virtual bool acts_on(Kind kind, const StateLayout& layout) const {
    (void)layout;
    return kind == Kind::fluid;
  }
  /// Whether the term reads neighbours whose role is `kind` (PySPH's sources): every kind
  /// unless a term says otherwise. When all terms of a sweep read one kind only, the sweep
  /// gathers only neighbours of that role; a term sharing a sweep with others still sees
  /// every neighbour, so it tests the role itself where that matters.
  virtual bool reads_from(Kind kind) const {
    (void)kind;
    return true;
  }
  /// Whether the term's pair value vanishes for two wall particles of one body: a rigid body
  /// (at rest, or moving rigidly) keeps their distance, v_ij . x_ij = 0. Where every term of
  /// a sweep that acts on wall particles says so, the walls' rows leave those pairs out (DBC's
  /// continuity: most of a wall particle's neighbours are walls of its own body). False
  /// unless a term says otherwise.
  virtual bool vanishes_within_rigid_bodies() const { return false; }
  /// Per-particle fields the term writes for terms of later stages to read ("kgc_L").
  virtual std::vector<std::string> provides() const { return {}; }
  /// Fields this term reads that a term of an earlier stage must provide; the composition
  /// fails, naming the term's slot, when none of the selected terms does.
  virtual std::vector<std::string> reads() const { return {}; }
  /// The sweep the term runs in (see SweepStage).
  virtual SweepStage stage() const { return SweepStage::rates; }
  /// Whether the term needs the per-particle sound speed field "c".
  virtual bool needs_sound_speed() const { return false; }
  /// Whether the term reads v_ij from the block (PairBlock::dv, gathered once per sweep).
  virtual bool needs_relative_velocity() const { return false; }
  /// Per-particle fields the term reads at its neighbours j: the sweep gathers each once per
  /// block for all its terms, in pair order (PairBlock::at_neighbours), so that the terms'
  /// loops over pairs read unit-stride arrays.
  virtual std::vector<std::string> neighbour_fields() const { return {}; }
  /// Called before each sweep on the refreshed state: fetch field pointers, precompute
  /// per-particle quantities (for fluid and ghost particles alike).
  virtual void prepare(const SweepView& view) = 0;
  /// Adds the term for the block's particles; writes only their rows.
  virtual void accumulate(const PairBlock& block) const = 0;
  /// Called once after the stage's sweep, when every row's sums are complete (each pair once,
  /// j's shares included): turns them into the values later stages read (the kernel gradient
  /// correction inverts its sum M_i into L_i). Nothing by default. For the terms of the
  /// stages (not trackers). The boundary's force calls a rate term's after each body's part
  /// of the sweep and adds the parts up, so a rate term's finish must be linear in its sums
  /// (-L_i S_i is).
  virtual void finish_sweep(const SweepView& view) const { (void)view; }

  // Each pair once (run.pair_sweep): a term whose pair contribution to j follows from the one
  // to i (a symmetric pair value, or grad_j W_ji = -grad_i W_ij) may offer a second form that
  // sees each pair once and adds to both particles.
  /// Whether accumulate_once() serves this term as configured (false where the term's pair
  /// value is not symmetric, a corrected continuity v_ij . L_i grad W_ij, say). A once form acts on
  /// the fluid, and on the wall particles where acts_on(Kind::wall); to the other terms the
  /// walls are neighbours only. It sees every pair of the sweep, mirror ghosts and wall
  /// particles (role wall) included: one that reads_from() some kinds only tests the roles
  /// itself. It writes i's sums only to rows it owns (PairOnceBlock::owns_row) and no share
  /// where the block says drop_passive_shares (add_symmetric and add_antisymmetric do both).
  virtual bool accumulates_pairs_once() const { return false; }
  /// The fields at j the once form reads (neighbour_fields() unless it reads more).
  virtual std::vector<std::string> pairs_once_neighbour_fields() const { return neighbour_fields(); }
  /// The fields the once form adds j's shares to (PairOnceBlock::shares_of).
  virtual std::vector<std::string> shared_fields(int dimension) const {
    (void)dimension;
    return {};
  }
  /// Adds, for every pair of the block, the term's contribution to the row of i (the row's
  /// particle) and j's to shares_of(field). Called only where accumulates_pairs_once().
  virtual void accumulate_once(const PairOnceBlock& block) const {
    (void)block;
    throw std::logic_error("PairTerm::accumulate_once called on a term without accumulates_pairs_once()");
  }
};

/// What a boundary model needs of wall particles: none (ghost or force walls), or layers of
/// wall particles filling the solid walls, with the fields it integrates on them.
struct WallParticleSpec {
  int layers = 0;                   ///< layers of spacing dx behind each wall face
  bool integrates_density = false;  ///< wall density from the density rate (DBC)
  bool hydrostatic_start = false;   ///< initial wall density from the hydrostatic pressure
  /// Each wall particle's mirror image through the wall surface, in the fields
  /// ghost_node_x/y/z (mDBC).
  bool ghost_nodes = false;
};

class Boundary : public Plugin {
 public:
  virtual WallParticleSpec wall_particles() const { return {}; }
  /// Pair terms the model adds to every rate evaluation (a wall_state sweep that sets wall
  /// particles' pressure from the fluid, say); the engine owns and runs them like the scene's.
  virtual std::vector<std::unique_ptr<PairTerm>> pair_terms() const { return {}; }
  /// Puts fluid particles that crossed a wall back, or corrects wall particles' state (for
  /// boundaries that do so); called on every refresh before the EOS and the halos. Returns
  /// how many fluid particles were put back.
  virtual std::size_t enforce(ParticleSet& particles) const {
    (void)particles;
    return 0;
  }
  /// Rebuilds its halo particles (mirror ghosts) from the persistent state (called whenever
  /// positions change); boundaries without ghosts leave the halo range empty.
  virtual void update_ghosts(ParticleSet& particles) const = 0;
  /// Adds wall forces to the fluid's accelerations (for boundaries that act by forces).
  virtual void add_forces(ParticleSet& particles) const { (void)particles; }
};

/// A solid of the scene (/solids: obstacles, inner walls), filled with wall particles by the
/// wall-particle boundaries. Cold path: asked once per lattice point when walls are placed.
class Shape : public Plugin {
 public:
  /// Whether `point` lies inside the solid (components beyond the dimension are 0).
  virtual bool contains(const std::array<double, 3>& point) const = 0;
  /// Corners of an axis-aligned box holding the solid.
  virtual std::array<std::array<double, 3>, 2> bounds() const = 0;
  /// The point of the solid's surface nearest to `point` (for mirroring wall particles into
  /// the fluid, mDBC's ghost nodes).
  virtual std::array<double, 3> closest_surface_point(const std::array<double, 3>& point) const = 0;
};

class Integrator : public Plugin {
 public:
  /// Registers per-particle fields the scheme keeps between steps (previous values).
  virtual void add_fields(ParticleSet& particles, const StateLayout& layout) {
    (void)particles;
    (void)layout;
  }
  /// Bytes of state the integrator keeps outside the particle fields (for reports).
  virtual std::size_t memory_bytes() const { return 0; }
  /// Advances the declared state by dt, calling stepper.rates() for each stage.
  virtual void step(Stepper& stepper, double dt) = 0;
};

class TimeStep : public Plugin {
 public:
  virtual double next_dt(const Simulation& simulation) const = 0;
  /// The largest dt the scheme takes (for the check report).
  virtual double nominal_dt() const = 0;
};

class Observer : public Plugin {
 public:
  /// Called once before the first observation; output_dir exists.
  virtual void start(const Simulation& simulation) { (void)simulation; }
  /// Called at t = 0 and every interval() seconds of simulated time, on a refreshed state.
  virtual void observe(const Simulation& simulation) = 0;
  /// Called once after the last observation (also when the run stops early).
  virtual void finish(const Simulation& simulation) { (void)simulation; }
  virtual double interval() const = 0;
  /// Whether observe() reads Simulation::boundary_force() (computed for it before the call).
  virtual bool needs_boundary_force() const { return false; }
  /// Whether observe() records the same over several ranks as in one process: it combines
  /// its particles through Simulation::reductions() or reads gathered_particles().
  virtual bool runs_on_ranks() const { return false; }
  /// What the observer must remember to continue after a checkpoint (written files' content).
  virtual json save_state() const { return nullptr; }
  /// Restores save_state() on resume (called after start()), rewriting its files to match.
  virtual void restore_state(const json& state) { (void)state; }
};

/// The "every" parameter all observers share: interval in simulated seconds.
ParamSpec observer_interval_param();
/// `every` if > 0, else the scene's output interval.
double observer_interval(const Params& params, const SceneContext& context);

}  // namespace sphlab
