#pragma once
// The solver loop: composes the plugins a scene selects and advances the particles.
//
// One step: the integrator advances the state the particle kinds declare (StateLayout),
// asking the engine for rates() at each stage; the engine refreshes first (EOS, halos, cell
// binning) and then computes the rates (body force, one neighbour sweep per kind running the
// pair terms that act on it, wall forces). After the step the persistent particles are
// reordered by cell now and then (kReorderEvery), fluid particles that left the domain are
// removed (counted and reported), the state is refreshed, checked by the stability monitor
// and, when due, observed.
#include <array>
#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sphlab/communicator.hpp"
#include "sphlab/interfaces.hpp"
#include "sphlab/periodic_halo.hpp"
#include "sphlab/scene.hpp"
#include "sphlab/slab_decomposition.hpp"

namespace sphlab {

struct RunOptions {
  bool resume = false;  ///< continue from output_dir/checkpoint.bin
  bool show_progress = true;
  double progress_seconds = 5.0;  ///< wall time between progress lines
  bool final_checkpoint = true;   ///< write checkpoint.bin at the end (benchmarks skip it)
  /// A thread count chosen from the machine's load (not asked for): the team follows the load
  /// during the run (LoadFollower) up to this many threads; 0 or 1, the count stays.
  int follow_load_up_to = 0;
};

struct RunSummary {
  int exit_code = kExitOk;  ///< 3 also for a finished run that recorded breaches
  /// "completed", "completed with breaches", "stopped" (a breach ended it) or "interrupted".
  std::string verdict;
  std::size_t steps = 0;
  double time = 0;
  double wall_seconds = 0;
  std::string breach;       ///< first stability breach, empty if none
  std::size_t escaped = 0;  ///< fluid particles removed after leaving the domain
};

/// Fluid particles that left the domain in one step (and were removed from the computation).
struct EscapeRecord {
  double time = 0;
  std::size_t step = 0;
  std::size_t count = 0;
};

/// Kinetic and potential energy of the fluid particles (eq. 37): potential -m g . (x - reference).
struct FluidEnergy {
  double kinetic = 0;
  double potential = 0;
  double total() const { return kinetic + potential; }
};
FluidEnergy fluid_energy(const ParticleSet& particles, const std::array<double, 3>& gravity,
                         const std::array<double, 3>& reference, const Reductions& reductions);

/// Wall time spent in each phase, summed over all steps (for benchmarks; always measured:
/// a few clock reads per step).
struct PhaseTimes {
  double boundary = 0;    ///< wall enforcement and ghost rebuild
  double eos = 0;         ///< pressure (and sound speed) from density, particle volumes
  double binning = 0;     ///< cell binning of fluid and ghosts
  double pair_sweep = 0;  ///< neighbour gathering, kernel and all rate pair terms
  double reorder = 0;     ///< reordering the fluid particles by cell
  double trackers = 0;    ///< diagnostic pair terms (at observation times)
  double observers = 0;
  double monitor = 0;
  std::size_t rate_evaluations = 0;  ///< compute_rates() calls
  double steps = 0;                  ///< whole advance() calls, including the phases above but observers/monitor
  /// Integrator arithmetic and state copies: what the steps spent outside the other phases.
  double integration() const { return steps - boundary - eos - binning - pair_sweep - reorder; }
};

/// Steps between reorderings of the fluid particles by cell (memory locality of neighbours).
inline constexpr std::size_t kReorderEvery = 10;

/// Set by SIGINT/SIGTERM handlers: the run finishes its step, writes its output and stops.
extern std::atomic<bool> g_stop_requested;

class Simulation : private Stepper {
 public:
  /// Composes the selected plugins; their context checks raise InputError with JSON pointers.
  explicit Simulation(Scene scene);
  ~Simulation();

  /// Allocates and places the particles (lattice per fluid block, wall particles when the
  /// boundary model asks for them) and refreshes.
  void initialise();
  /// Runs to run.t_end, writing output into context().output_dir (which must exist).
  RunSummary run(const RunOptions& options);
  /// Writes output_dir/checkpoint.bin: the persistent particles' fields (every kind), time,
  /// observer and monitor state.
  void write_checkpoint() const;
  /// Advances one step (no observers, no monitor); for tests and benchmarks.
  void advance();

  /// EOS, ghosts, volumes, cell binning for the current positions. Resizes the halo range,
  /// so raw field pointers taken before it are invalid after it.
  void refresh();
  /// Zeroes the accumulated fields, then body force, pair terms and wall forces.
  void compute_rates();
  /// Runs the given terms: prepare() each, then one neighbour sweep per persistent kind with
  /// the terms that act on it.
  void sweep(const std::vector<PairTerm*>& terms);
  /// Runs the given terms as sweep() does, each pair once (sweep_pairs_once: every particle
  /// binned, the terms' once forms, j's shares scattered).
  void sweep_once(const std::vector<PairTerm*>& terms);
  /// Why the terms of `stage` cannot run each pair once in this run; empty when they can.
  std::string pairs_once_obstacle(int stage) const;
  /// Whether the scene has wall particles and `term` acts on them (writes their rows).
  bool acts_on_walls(const PairTerm& term) const;
  /// The rigid_body labels of a sweep (sweep_pairs, sweep_pairs_once) whose terms acting on
  /// wall particles are `wall_terms`: null unless there are some and the pair value of each
  /// vanishes within rigid bodies; else body + 1 of every wall particle and of every halo of
  /// one (periodic images, other ranks' wall particles), 0 for the rest, built once per refresh.
  const std::uint8_t* rigid_body_labels(std::span<const PairTerm* const> wall_terms);
  /// Each stage's sweep each pair once where it can run (once), else per particle.
  void choose_pair_sweeps(bool once);
  /// The rate terms of one stage (sweep()), then their provided fields copied to the halos.
  void run_stage(SweepStage stage);
  /// One neighbour sweep over `kind`'s particles with the (prepared) terms acting on it; with
  /// an active `source` only the neighbours it passes are seen, else those of the kinds the
  /// terms read (PairTerm::reads_from).
  void sweep_kind(Kind kind, const std::vector<PairTerm*>& terms, SourceFilter source);
  /// Number of particles within the support radius of row i, from the grid: on the refreshed
  /// state only (cold path).
  std::size_t neighbour_count(std::size_t i) const;
  /// Which face of the domain fluid particle i is beyond, in words (wall or open face).
  std::string crossed_face(std::size_t i) const;
  /// Runs the trackers (diagnostic pair terms) on the refreshed state.
  void update_trackers();
  /// The force the boundary exerts on the fluid, sum_i m_i a_i over the fluid of the part of
  /// the rates that comes from the boundary: the rate terms swept with wall-role neighbours
  /// only (wall particles, mirror ghosts) plus the boundary's own forces (repulsive walls).
  /// Also split by body (body_loads()). Leaves the rates the integrator and time step read
  /// unchanged. Cold path (observers).
  std::array<double, 3> compute_boundary_force();
  /// The last compute_boundary_force() (observers that ask for it get it computed first).
  const std::array<double, 3>& boundary_force() const { return boundary_force_; }
  /// Force on the fluid from one body and its moment about the origin, sum_i x_i x m_i a_i.
  struct BodyLoad {
    std::array<double, 3> force{0, 0, 0};
    std::array<double, 3> moment{0, 0, 0};
  };
  /// The last compute_boundary_force() by body: [0] the tank (the domain's wall faces: their
  /// wall particles, mirror ghosts, repulsive forces), [k + 1] solid k of the scene's /solids.
  const std::vector<BodyLoad>& body_loads() const { return body_loads_; }

  ParticleSet& particles() { return particles_; }
  const ParticleSet& particles() const { return particles_; }
  const CellGrid& grid() const { return grid_; }
  const SceneContext& context() const { return scene_.context; }
  const Scene& scene() const { return scene_; }
  const Kernel& kernel() const { return *kernel_; }
  const EquationOfState& equation_of_state() const { return *eos_; }
  /// Global sums and maxima (plugins reduce their particles, then combine through this).
  const Reductions& reductions() const { return communicator_; }
  /// The processes of this run (one, or MPI ranks).
  const Communicator& communicator() const { return communicator_; }
  /// The slabs of a run over several ranks; null in one process.
  const SlabDecomposition* decomposition() const { return decomposition_; }
  /// Whether this rank evaluates a point observer at `point`: always in one process; over
  /// several ranks, the rank whose slab holds it (sum the values over the ranks: the others
  /// contribute 0).
  bool owns_point(const double* point) const { return decomposition_ == nullptr || decomposition_->owns(point); }
  /// Fluid particles of every rank.
  std::size_t global_fluid_count() const {
    return static_cast<std::size_t>(communicator_.sum(static_cast<double>(particles_.fluid_count())));
  }
  /// Every rank's persistent particles on rank 0 (every field, in rank order; elsewhere and in
  /// one process the particles themselves). Collective: every rank calls it at the same point.
  const ParticleSet& gathered_particles() const;
  /// What each particle kind integrates.
  const StateLayout& state_layout() const { return layout_; }
  /// Fluid particles removed after leaving the domain, per step with removals, and in all.
  const std::vector<EscapeRecord>& escapes() const { return escapes_; }
  std::size_t escaped_count() const { return escaped_total_; }
  /// The stability monitor's thresholds and the breaches recorded so far: the monitor's part
  /// of run_summary.json's stability section.
  json stability_record() const;
  double time() const { return time_; }
  /// Steps taken so far (restored with a checkpoint).
  std::size_t steps() const override { return steps_; }
  const PhaseTimes& phase_times() const { return phase_times_; }
  /// Bytes held by particle fields, grid, sweep scratch and integrator state (for reports).
  std::size_t memory_bytes() const;
  /// Particles the boundary put back after they crossed a wall, summed over refreshes.
  std::size_t wall_corrections() const { return wall_corrections_; }

  /// The composed solver: each slot's plugin and parameters, and the derived values.
  json composition() const;
  /// Whether the sweep of `stage` (by default the rate terms') evaluates each pair once
  /// (run.pair_sweep: auto runs each stage once where its terms allow; docs/architecture.md).
  bool pairs_once(SweepStage stage = SweepStage::rates) const { return once_stages_[static_cast<int>(stage)]; }
  /// "each_pair_once", or "per_particle" with the reason where the scene asked for auto.
  std::string pair_sweep_description() const;
  /// For benchmarks: every sweep per particle (false), or each pair once where it can run
  /// (true; std::logic_error where the rates' sweep cannot), whatever run.pair_sweep says.
  void select_pair_sweep(bool once);

 private:
  // Stepper: what the integrator sees.
  IntegratedState rates() override;
  IntegratedState state() override;
  double* field(const std::string& name) override { return particles_.field(name); }

  /// Declares what each kind integrates, from the boundary's wall-particle needs.
  void declare_state();
  /// Adds an issue for every field a rate term reads (PairTerm::reads) that no term of an
  /// earlier stage provides.
  void check_stage_fields(IssueList& issues) const;
  /// Removes fluid particles that left the domain (after the boundary's enforce()): beyond an
  /// open face or a ghost/force wall, or past the first wall-particle layer; counts them and
  /// holds the monitor's left_domain breach at the first (hold_escape_breach()).
  void remove_escaped();
  /// Records the monitor's first breach of `criterion` at particle i (a row of the refreshed
  /// state, or persistent_count() for none), with its neighbour count.
  void record_breach(const std::string& criterion, std::size_t i, const std::string& detail);
  /// remove_escaped()'s left_domain breach at particle i, kept until the step's refresh has
  /// rebuilt the grid (the grid of the last refresh no longer matches the rows: they have been
  /// reordered, migrated or sent to other ranks since, and the particle is removed next), when
  /// record_escape_breach() records it with its neighbours where it left.
  void hold_escape_breach(std::size_t i, const std::string& detail);
  void record_escape_breach();
  /// Rows within the support radius of `point` but row `except` (SIZE_MAX: none), from the grid.
  std::size_t neighbours_around(const std::array<double, 3>& point, std::size_t except) const;
  /// Over several ranks: records here every breach criterion another rank recorded, so that
  /// every rank takes the same decision.
  void share_breaches();
  /// This rank's checkpoint file.
  std::filesystem::path checkpoint_path() const;
  void check_stability();
  /// Puts each persistent kind's particles in the grid's cell order (fields permuted, the
  /// "id" field keeps each particle's original index).
  void reorder_particles();
  /// With monitor action "stop": keep the state before each step, to write the last good
  /// state if the step breaches (the breach itself is in run_summary.json).
  void save_last_good();
  void restore_last_good();
  /// Reads and checks write_checkpoint()'s file and restores the particle, time and monitor
  /// state (after initialise(); refresh() before use); returns its header, which holds the
  /// observers' states.
  json read_checkpoint();
  json escapes_json() const;
  /// escaped_particles.csv: one row per step that removed particles.
  std::string escapes_csv() const;
  /// Energy the monitor compares with its start: potential relative to the lowest fluid point.
  FluidEnergy monitored_energy() const;
  void observe_due(bool force);

  Scene scene_;
  ParticleSet particles_;
  CellGrid grid_;
  SweepScratch sweep_scratch_;
  std::vector<std::uint32_t> reorder_order_;
  const Communicator& communicator_;
  std::vector<std::unique_ptr<HaloProvider>> halo_providers_;  ///< after the boundary's ghosts
  SlabDecomposition* decomposition_ = nullptr;                 ///< in halo_providers_ (last)
  std::vector<double> order_keys_;                             ///< scratch of refresh()
  mutable std::unique_ptr<ParticleSet> gathered_;              ///< gathered_particles() on rank 0
  std::vector<double> reorder_scratch_;
  PhaseTimes phase_times_;
  std::unique_ptr<Kernel> kernel_;
  std::unique_ptr<EquationOfState> eos_;
  std::vector<std::unique_ptr<PairTerm>> rate_terms_;
  std::vector<std::string> rate_term_slots_;  ///< the scene slot of each rate term (for errors)
  std::vector<std::unique_ptr<PairTerm>> trackers_;
  std::array<std::vector<PairTerm*>, kSweepStages> rate_stages_;  ///< rate_terms_ by stage
  /// Stored fields the terms of each stage provide (copied to the halos after the stage).
  std::array<std::vector<std::string>, kSweepStages> provided_fields_;
  std::vector<PairTerm*> tracker_sweep_;
  std::vector<const PairTerm*> acting_terms_;   ///< scratch of sweep(): the terms acting on one kind
  std::vector<const double*> gathered_fields_;  ///< scratch of sweep(): the fields its terms read at j
  std::map<const PairTerm*, std::vector<std::string>> neighbour_field_names_;  ///< PairTerm::neighbour_fields()
  /// Per stage: whether its sweep evaluates each pair once (run.pair_sweep).
  std::array<bool, kSweepStages> once_stages_{};
  /// The once forms' neighbour and shared fields of each term (asked once per term).
  struct OnceFieldNames {
    std::vector<std::string> neighbours, shared;
    bool acts_on_walls = false;
  };
  std::map<const PairTerm*, OnceFieldNames> once_field_names_;
  std::vector<double*> shared_fields_;  ///< scratch of sweep_once(): the fields j's shares go to
  std::vector<double*> merged_fields_;  ///< the same: those of them two or more terms share (MergedSums)
  // Scratch of sweep_once(): per shared field, the rows that take shares; per term, its
  // OnceFieldNames and whether it drops its shares to wall particles itself.
  std::vector<std::size_t> share_rows_;
  std::vector<const OnceFieldNames*> once_names_of_;
  std::vector<char> term_drops_wall_shares_;
  std::unique_ptr<Boundary> boundary_;
  std::vector<std::unique_ptr<Shape>> solids_;
  std::vector<std::unique_ptr<Shape>> fluid_regions_;  ///< per fluid block, null where it has none
  std::unique_ptr<Integrator> integrator_;
  std::unique_ptr<TimeStep> time_step_;
  std::vector<std::unique_ptr<Observer>> observers_;
  std::vector<double> next_observation_;
  std::vector<double> last_observed_;  ///< time of each observer's last row
  std::vector<std::string> accumulated_fields_;
  std::vector<double*> zeroed_;  ///< accumulated_fields_' data, refetched each evaluation
  bool needs_sound_speed_ = false;
  StateLayout layout_;
  std::array<double, 3> boundary_force_{0, 0, 0};
  std::vector<BodyLoad> body_loads_;
  std::vector<std::uint8_t> body_labels_;  ///< scratch of compute_boundary_force(): body + 1 of wall-role particles
  std::vector<std::uint8_t> rigid_labels_;  ///< rigid_body_labels(), of the last refresh
  bool rigid_labels_current_ = false;
  std::vector<const PairTerm*> wall_terms_;       ///< scratch of sweep_once(): its terms acting on walls
  std::vector<std::vector<double>> saved_rates_;  ///< scratch of compute_boundary_force()
  bool state_changed_ = true;                     ///< the state may differ from the last refresh
  std::vector<std::uint8_t> escape_flags_;
  std::array<double, 3> escape_lo_{}, escape_hi_{};  ///< fluid beyond these bounds is removed
  std::vector<EscapeRecord> escapes_;
  std::size_t escaped_total_ = 0;
  double time_ = 0;
  double dt_ = 0;
  std::size_t steps_ = 0;
  std::size_t wall_corrections_ = 0;
  /// The builds of sphlab that made this run (build_identity()), in order: one, or more where
  /// a checkpoint of another build was resumed.
  std::vector<std::string> builds_;
  std::vector<std::vector<double>> last_good_;  ///< persistent particles' fields before the current step
  std::array<std::size_t, kPersistentKinds> last_good_counts_{0, 0};
  std::vector<EscapeRecord> last_good_escapes_;
  std::vector<std::string> field_names_;  ///< the fields last_good_ holds, in order
  double last_good_time_ = 0;
  std::size_t last_good_steps_ = 0;

  struct Monitor;
  std::unique_ptr<Monitor> monitor_;
};

}  // namespace sphlab
