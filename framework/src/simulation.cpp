// The engine: composition from the scene, initial state, refresh, rate evaluations in staged
// sweeps, reordering and escaped-particle removal (the run loop is in simulation_run.cpp,
// checkpoints in simulation_checkpoint.cpp).
#include "sphlab/simulation.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdint>
#include <stdexcept>

#include "simulation_monitor.hpp"
#include "sphlab/build_identity.hpp"
#include "sphlab/initial_conditions.hpp"
#include "sphlab/threads.hpp"
#include "sphlab/wall_geometry.hpp"

namespace sphlab {

std::atomic<bool> g_stop_requested{false};

namespace {

template <class Interface>
std::unique_ptr<Interface> make_plugin(const ModelSelection& selection, const SceneContext& context,
                                       IssueList& issues) {
  try {
    return Registry::instance().create<Interface>(selection.category, selection.type, selection.params, context);
  } catch (const InputError& e) {
    for (const auto& issue : e.issues()) issues.add(selection.pointer + issue.pointer, issue.message, issue.fix);
  }
  return nullptr;
}

/// Binning writes every cell's start at each refresh and the sweep walks every strip, so a
/// grid of many more cells than particles costs time: the main job's fluid ran at 0.97 / 0.90
/// / 0.86 of its rate with 31 / 98 / 238 cells per particle (docs/scene-format.md, run.cell_size).
constexpr double kSparseGridCellsPerParticle = 50;

void warn_of_sparse_grid(const CellGrid& grid, std::size_t particles) {
  const auto cells = static_cast<double>(grid.cell_start().size() - 1);  // one start per cell, and the end
  if (particles == 0 || cells <= kSparseGridCellsPerParticle * static_cast<double>(particles)) return;
  spdlog::warn(
      "the neighbour grid has {:.3g} cells for {} particles ({:.0f} per particle): each refresh visits every cell; "
      "a domain closer around the fluid (/domain){} would run faster",
      cells, particles, cells / static_cast<double>(particles),
      grid.reach() > 1 ? " or larger cells (/run/cell_size: support)" : "");
}

}  // namespace

Simulation::Simulation(Scene scene)
    : scene_(std::move(scene)),
      particles_(scene_.context.dimension),
      communicator_(world()),
      builds_{build_identity()} {  // the scene's plugin libraries are loaded by now
  const SceneContext& c = scene_.context;
  IssueList issues;
  // Every category of the table, in its order (the rate terms' order is the table's).
  for (const CategoryInfo& category : Registry::categories()) {
    for (const ModelSelection& selection : scene_.models(category.name)) {
      switch (category.role) {
        case CategoryRole::kernel:
          kernel_ = make_plugin<Kernel>(selection, c, issues);
          break;
        case CategoryRole::equation_of_state:
          eos_ = make_plugin<EquationOfState>(selection, c, issues);
          break;
        case CategoryRole::rate_term:
          if (auto term = make_plugin<PairTerm>(selection, c, issues)) {
            rate_terms_.push_back(std::move(term));
            rate_term_slots_.push_back(selection.pointer);
          }
          break;
        case CategoryRole::tracker:
          if (auto term = make_plugin<PairTerm>(selection, c, issues)) trackers_.push_back(std::move(term));
          break;
        case CategoryRole::boundary:
          boundary_ = make_plugin<Boundary>(selection, c, issues);
          break;
        case CategoryRole::shape:
          if (auto solid = make_plugin<Shape>(selection, c, issues)) solids_.push_back(std::move(solid));
          break;
        case CategoryRole::integrator:
          integrator_ = make_plugin<Integrator>(selection, c, issues);
          break;
        case CategoryRole::time_step:
          time_step_ = make_plugin<TimeStep>(selection, c, issues);
          break;
        case CategoryRole::observer:
          if (auto observer = make_plugin<Observer>(selection, c, issues)) observers_.push_back(std::move(observer));
          break;
      }
    }
  }
  for (const FluidBlock& block : scene_.fluid)
    fluid_regions_.push_back(block.region ? make_plugin<Shape>(*block.region, c, issues) : nullptr);
  if (boundary_ && !solids_.empty() && boundary_->wall_particles().layers == 0)
    issues.add("/solids",
               "boundary '" + scene_.model("boundary").type +
                   "' acts on the faces of the domain box only and cannot model solids",
               "select a wall-particle boundary (dynamic_particles, modified_dynamic or generalised_wall) or remove "
               "/solids");
  if (boundary_)
    for (auto& term : boundary_->pair_terms()) {
      rate_terms_.push_back(std::move(term));
      rate_term_slots_.push_back("/models/boundary");
    }
  check_stage_fields(issues);
  for (const auto& term : rate_terms_) rate_stages_[static_cast<int>(term->stage())].push_back(term.get());
  for (const auto& term : trackers_) tracker_sweep_.push_back(term.get());
  if (communicator_.distributed() && observers_.size() == scene_.models("observer").size()) {
    const auto& selections = scene_.models("observer");
    for (std::size_t k = 0; k < observers_.size(); ++k)
      if (observers_[k] && !observers_[k]->runs_on_ranks())
        issues.add(selections[k].pointer, "observer '" + selections[k].type + "' does not run over several ranks yet",
                   "run this scene on one process, or remove the observer (over ranks: energy, mean_density, "
                   "snapshots, surge_front, pressure_probe, wave_gauge, body_force, boundary_force, "
                   "wall_pressure_integral)");
  }
  if (boundary_) declare_state();  // which kinds integrate what: the terms' acts_on() depend on it
  if (scene_.pair_sweep == "each_pair_once")
    for (int stage = 0; stage < kSweepStages; ++stage)
      if (const std::string obstacle = pairs_once_obstacle(stage); !rate_stages_[stage].empty() && !obstacle.empty())
        issues.add("/run/pair_sweep", "each_pair_once is not possible here: " + obstacle,
                   "set run.pair_sweep to auto or per_particle, or change what is named");
  issues.throw_if_any();
  choose_pair_sweeps(scene_.pair_sweep != "per_particle");
  // The whole process's threads, for every simulation after this one too (run.flush_subnormals).
  set_flush_subnormals(scene_.flush_subnormals);

  const MonitorSettings& m = scene_.monitor;
  monitor_ = std::make_unique<Monitor>();
  monitor_->density_band = m.density_band;
  monitor_->speed_limit = m.speed_factor * c.v_max;
  monitor_->energy_rise = m.energy_rise;
  monitor_->stop_on_breach = m.stop_on_breach;
  monitor_->stop_on = m.stop_on;
}

Simulation::~Simulation() = default;

void Simulation::check_stage_fields(IssueList& issues) const {
  for (std::size_t t = 0; t < rate_terms_.size(); ++t)
    for (const std::string& field : rate_terms_[t]->reads()) {
      const bool provided = std::any_of(rate_terms_.begin(), rate_terms_.end(), [&](const auto& other) {
        const auto fields = other->provides();
        return other->stage() < rate_terms_[t]->stage() &&
               std::find(fields.begin(), fields.end(), field) != fields.end();
      });
      if (!provided)
        issues.add(rate_term_slots_[t],
                   "reads the per-particle field '" + field + "', which no selected term of an earlier sweep writes",
                   "select the correction that provides it in /models/corrections (sphlab plugins correction), "
                   "or turn the option off");
    }
}

void Simulation::declare_state() {
  const WallParticleSpec walls = boundary_->wall_particles();
  const StateLayout::Scalar density{"rho", "drho", true};
  layout_ = StateLayout{};
  layout_.of(Kind::fluid).moves = true;
  layout_.of(Kind::fluid).scalars.push_back(density);
  if (walls.integrates_density) layout_.of(Kind::wall).scalars.push_back(density);
}

void Simulation::initialise() {
  const SceneContext& c = scene_.context;
  const int D = c.dimension;
  ParticleSet& p = particles_;
  for (int d = 0; d < D; ++d) {
    p.add_field(ParticleSet::position_names()[d]);
    p.add_field(ParticleSet::velocity_names()[d]);
    p.add_field(ParticleSet::acceleration_names()[d]);
  }
  for (const char* name : {"rho", "p", "mass", "drho", "volume", "id"}) p.add_field(name);
  for (const auto& term : rate_terms_) {
    term->add_fields(p);
    needs_sound_speed_ |= term->needs_sound_speed();
  }
  for (const auto& term : trackers_) term->add_fields(p);
  for (int stage = 0; stage < kSweepStages; ++stage) {
    provided_fields_[stage].clear();
    for (const PairTerm* term : rate_stages_[stage])
      for (const auto& name : term->provides())
        for (const auto& field : p.stored_fields(name)) provided_fields_[stage].push_back(field);
  }
  if (needs_sound_speed_) p.add_field("c");
  integrator_->add_fields(p, layout_);
  accumulated_fields_ = {"drho"};
  const auto& acceleration = ParticleSet::acceleration_names();
  for (const auto& term : rate_terms_)
    for (const auto& f : term->accumulated_fields(D)) {
      // The acceleration starts at gravity (compute_rates), in the same parallel region.
      if (std::find(acceleration.begin(), acceleration.end(), f) != acceleration.end())
        throw std::logic_error("a pair term lists the acceleration (" + f + ") among its zeroed fields");
      if (std::find(accumulated_fields_.begin(), accumulated_fields_.end(), f) == accumulated_fields_.end())
        accumulated_fields_.push_back(f);
    }

  p.resize_persistent(c.fluid_count, 0);
  const auto block_ends = place_fluid_blocks(p, scene_.fluid, c, *eos_);
  std::vector<const Shape*> solids, regions;
  for (const auto& solid : solids_) solids.push_back(solid.get());
  for (const auto& region : fluid_regions_) regions.push_back(region.get());
  exclude_fluid(p, block_ends, regions, solids);
  const WallParticleSpec wall_spec = boundary_->wall_particles();
  auto wall_positions = tank_wall_particles(c, wall_spec.layers);
  const std::size_t tank_count = wall_positions.size();
  const SolidWalls solid_walls = solid_wall_particles(c, solids, wall_spec.layers);
  wall_positions.insert(wall_positions.end(), solid_walls.positions.begin(), solid_walls.positions.end());
  p.resize_persistent(p.fluid_count(), wall_positions.size());
  place_wall_particles(p, wall_positions, wall_spec.hydrostatic_start, scene_.fluid, c, *eos_);
  // The body of each wall particle (0: the tank, k + 1: solid k), for body_loads().
  if (solids.size() > 254) throw InputError("/solids", "more than 254 solids", "merge solids into fewer shapes");
  double* body = p.add_field("body");
  for (std::size_t k = tank_count; k < wall_positions.size(); ++k)
    for (std::size_t s = 0; s < solids.size(); ++s)
      if (solids[s]->contains(wall_positions[k])) {
        body[p.first(Kind::wall) + k] = static_cast<double>(s + 1);
        break;
      }
  if (wall_spec.ghost_nodes) {
    auto nodes =
        tank_ghost_nodes(c, {wall_positions.begin(), wall_positions.begin() + static_cast<std::ptrdiff_t>(tank_count)});
    nodes.insert(nodes.end(), solid_walls.ghost_nodes.begin(), solid_walls.ghost_nodes.end());
    for (int d = 0; d < D; ++d) {
      double* node = p.add_field(ghost_node_names()[d]);
      for (std::size_t k = 0; k < nodes.size(); ++k) node[p.first(Kind::wall) + k] = nodes[k][d];
    }
  }

  // The grid covers the domain, its wall layers and one support radius around it.
  const double margin = std::max(c.support_radius, wall_thickness(c, wall_spec.layers) + 0.5 * c.spacing);
  std::array<double, 3> lo = c.domain_lo, hi = c.domain_hi;
  for (int d = 0; d < D; ++d) {
    lo[d] -= margin;
    hi[d] += margin;
  }
  try {
    grid_.configure(D, lo, hi, c.support_radius, scene_.cell_subdivisions());
  } catch (const std::length_error& e) {
    throw InputError("/run/cell_size", e.what(), "choose larger cells (support/2 or support), or a smaller domain");
  }
  if (communicator_.is_root()) warn_of_sparse_grid(grid_, p.persistent_count());
  // Fluid leaves the computation beyond an open face, beyond a ghost or force wall's face, or
  // past the first layer of wall particles (half a spacing behind the face), which is inside
  // the solid.
  escape_lo_ = c.domain_lo;
  escape_hi_ = c.domain_hi;
  if (wall_spec.layers > 0)
    for (const Wall& w : c.walls)
      (w.side == 0 ? escape_lo_ : escape_hi_)[w.axis] += w.outward_normal_sign() * 0.5 * c.spacing;
  if (c.periodic[0] || c.periodic[1] || c.periodic[2]) halo_providers_.push_back(std::make_unique<PeriodicHalo>(c));
  if (communicator_.distributed()) {  // every rank placed every particle: keep this rank's slab
    auto slabs = std::make_unique<SlabDecomposition>(grid_, c.gravity, communicator_);
    if (c.periodic[slabs->axis()])
      throw InputError("/domain/periodic", "the domain is periodic along the axis the ranks' slabs cut",
                       "run it on one process, or make another axis the domain's longest");
    slabs->keep_own(p);
    decomposition_ = slabs.get();
    halo_providers_.push_back(std::move(slabs));
  }
  time_ = 0;
  steps_ = 0;
  dt_ = time_step_->nominal_dt();
  refresh();

  const FluidEnergy start = monitored_energy();
  monitor_->initial_energy = start.total();
  monitor_->initial_potential = start.potential;
}

void Simulation::refresh() {
  ParticleSet& p = particles_;
  auto t = Clock::now();
  for (const auto& provider : halo_providers_) provider->migrate(p);
  wall_corrections_ += boundary_->enforce(p);
  phase_times_.boundary += seconds_since(t);
  t = Clock::now();
  eos_->update(p.field("rho"), p.field("p"), needs_sound_speed_ ? p.field("c") : nullptr, p.persistent_count());
  phase_times_.eos += seconds_since(t);
  t = Clock::now();
  boundary_->update_ghosts(p);
  for (const auto& provider : halo_providers_) provider->append_halos(p);
  phase_times_.boundary += seconds_since(t);
  t = Clock::now();
  {
    const double* mass = p.field("mass");
    const double* rho = p.field("rho");
    double* volume = p.field("volume");
    for_each_row_in_parallel(p, [&](std::size_t i) { volume[i] = mass[i] / rho[i]; });
  }
  phase_times_.eos += seconds_since(t);
  t = Clock::now();
  p.order_keys(order_keys_);  // the neighbour order of one process on any rank count
  grid_.build(p, p.total_count(), order_keys_.data());
  phase_times_.binning += seconds_since(t);
  state_changed_ = false;
  rigid_labels_current_ = false;
}

IntegratedState Simulation::state() {
  state_changed_ = true;  // the integrator may write through the views
  ParticleSet& p = particles_;
  IntegratedState s;
  s.dimension = p.dimension();
  const bool corrected = p.has_field(ParticleSet::position_correction_names()[0]);
  for (int k = 0; k < kPersistentKinds; ++k) {
    const auto kind = static_cast<Kind>(k);
    const StateLayout::KindState& declared = layout_.of(kind);
    if (p.count(kind) == 0) continue;
    if (declared.moves) {
      MotionState m;
      m.x = p.vector_field(ParticleSet::position_names());
      m.v = p.vector_field(ParticleSet::velocity_names());
      const ParticleSet& read = p;
      m.a = read.vector_field(ParticleSet::acceleration_names());
      if (corrected) m.correction = read.vector_field(ParticleSet::position_correction_names());
      m.first = p.first(kind);
      m.count = p.count(kind);
      s.motions.push_back(m);
    }
    for (const auto& scalar : declared.scalars) {
      // Adjacent ranges of one field (fluid and wall density) are one variable.
      if (!s.scalars.empty() && s.scalars.back().name == scalar.value &&
          s.scalars.back().first + s.scalars.back().count == p.first(kind)) {
        s.scalars.back().count += p.count(kind);
        continue;
      }
      s.scalars.push_back({scalar.value, p.field(scalar.value), p.field(scalar.rate), scalar.proportional,
                           p.first(kind), p.count(kind)});
    }
  }
  return s;
}

IntegratedState Simulation::rates() {
  if (state_changed_) refresh();
  compute_rates();
  return state();
}

void Simulation::sweep(const std::vector<PairTerm*>& terms) {
  if (terms.empty()) return;
  for (PairTerm* term : terms) term->prepare(SweepView{particles_, *kernel_, *eos_, grid_, dt_});
  for (int k = 0; k < kPersistentKinds; ++k) sweep_kind(static_cast<Kind>(k), terms, {});
}

bool Simulation::acts_on_walls(const PairTerm& term) const {
  return boundary_ && boundary_->wall_particles().layers > 0 && term.acts_on(Kind::wall, layout_);
}

const std::uint8_t* Simulation::rigid_body_labels(std::span<const PairTerm* const> wall_terms) {
  if (wall_terms.empty() || particles_.wall_count() == 0 ||
      !std::all_of(wall_terms.begin(), wall_terms.end(),
                   [](const PairTerm* term) { return term->vanishes_within_rigid_bodies(); }))
    return nullptr;
  if (!rigid_labels_current_) {
    const ParticleSet& p = particles_;
    const std::size_t fluid = p.fluid_count(), persistent = p.persistent_count(), total = p.total_count();
    const double* body = p.field("body");
    const std::uint8_t* role = p.kind();
    const auto label = [&](std::size_t source) {
      return source >= fluid && source < persistent ? static_cast<std::uint8_t>(1 + body[source]) : std::uint8_t{0};
    };
    rigid_labels_.resize(total);
    for (std::size_t j = 0; j < persistent; ++j) rigid_labels_[j] = label(j);
    // A halo is of its source's body (a periodic image of a wall particle), another rank's of
    // the body it brought (so that a pair is left out on any rank count as in one process);
    // with wall particles there are no mirror ghosts, so a remote wall-role halo is a wall particle.
    for (std::size_t j = persistent; j < total; ++j) {
      const std::size_t source = p.halo_source()[j - persistent];
      rigid_labels_[j] = source != ParticleSet::kRemoteSource               ? label(source)
                         : role[j] == static_cast<std::uint8_t>(Kind::wall) ? static_cast<std::uint8_t>(1 + body[j])
                                                                            : std::uint8_t{0};
    }
    rigid_labels_current_ = true;
  }
  return rigid_labels_.data();
}

std::string Simulation::pairs_once_obstacle(int stage) const {
  if (communicator_.distributed())
    return "the run is on " + std::to_string(communicator_.size()) +
           " ranks (the sums over halos would come in another order on another rank count)";
  std::vector<std::string> shared;
  for (std::size_t t = 0; t < rate_terms_.size(); ++t) {
    const PairTerm& term = *rate_terms_[t];
    if (static_cast<int>(term.stage()) != stage) continue;
    if (!term.accumulates_pairs_once())
      return "the term at " + rate_term_slots_[t] +
             " has no each-pair-once form, or its options rule it out (a corrected continuity, v_ij . L_i grad "
             "W_ij, is not symmetric)";
    if (!term.acts_on(Kind::fluid, layout_))  // the once sweep writes every fluid row
      return "the term at " + rate_term_slots_[t] + " does not act on the fluid";
    for (const auto& name : term.shared_fields(scene_.context.dimension))
      if (std::find(shared.begin(), shared.end(), name) == shared.end()) shared.push_back(name);
  }
  if (shared.size() > kMaxSharedFields)
    return std::to_string(shared.size()) + " fields take shares of j, more than the sweep's " +
           std::to_string(kMaxSharedFields);
  return {};
}

std::string Simulation::pair_sweep_description() const {
  if (pairs_once()) return "each_pair_once";
  const std::string obstacle = pairs_once_obstacle(static_cast<int>(SweepStage::rates));
  if (scene_.pair_sweep == "per_particle" || rate_stages_[static_cast<int>(SweepStage::rates)].empty() ||
      obstacle.empty())
    return "per_particle";
  return "per_particle (" + obstacle + ")";
}

void Simulation::choose_pair_sweeps(bool once) {
  for (int stage = 0; stage < kSweepStages; ++stage)
    once_stages_[stage] = once && !rate_stages_[stage].empty() && pairs_once_obstacle(stage).empty();
}

void Simulation::select_pair_sweep(bool once) {
  const std::string obstacle = pairs_once_obstacle(static_cast<int>(SweepStage::rates));
  if (once && !obstacle.empty()) throw std::logic_error("select_pair_sweep: " + obstacle);
  choose_pair_sweeps(once);
}

void Simulation::sweep_once(const std::vector<PairTerm*>& terms) {
  if (terms.empty()) return;
  for (PairTerm* term : terms) term->prepare(SweepView{particles_, *kernel_, *eos_, grid_, dt_});
  bool relative_velocity = false;
  std::vector<const double*>& gathered = gathered_fields_;  // each field once, whichever terms read it
  std::vector<double*>& shared = shared_fields_;
  std::vector<std::size_t>& share_rows = share_rows_;
  std::vector<const OnceFieldNames*>& names_of = once_names_of_;
  std::vector<double*>& merged = merged_fields_;
  gathered.clear();
  shared.clear();
  merged.clear();
  share_rows.clear();
  names_of.clear();
  // Wall particles are rows of the sweep where a term acts on them (DBC's continuity); the
  // other terms see them as neighbours only, as halos: no rows of theirs, and no shares to
  // them, dropped after the sweep where only such terms add to a field (share_rows) and by
  // each such term itself where a term acting on walls adds to the field too.
  const std::size_t fluid = particles_.fluid_count(), persistent = particles_.persistent_count();
  std::size_t first_passive = fluid;
  for (const PairTerm* term : terms) {
    relative_velocity |= term->needs_relative_velocity();
    auto names = once_field_names_.find(term);  // asked once per term: no allocation per step
    if (names == once_field_names_.end())
      names = once_field_names_
                  .emplace(term, OnceFieldNames{term->pairs_once_neighbour_fields(),
                                                term->shared_fields(particles_.dimension()), acts_on_walls(*term)})
                  .first;
    names_of.push_back(&names->second);
    if (names->second.acts_on_walls) first_passive = persistent;
    for (const auto& name : names->second.neighbours) {
      const double* field = particles_.field(name);
      if (std::find(gathered.begin(), gathered.end(), field) == gathered.end()) gathered.push_back(field);
    }
    for (const auto& name : names->second.shared) {
      double* field = particles_.field(name);
      const auto found = std::find(shared.begin(), shared.end(), field);
      const std::size_t rows = names->second.acts_on_walls ? persistent : fluid;
      if (found == shared.end()) {
        shared.push_back(field);
        share_rows.push_back(rows);
      } else {
        if (std::find(merged.begin(), merged.end(), field) == merged.end()) merged.push_back(field);
        std::size_t& field_rows = share_rows[static_cast<std::size_t>(found - shared.begin())];
        field_rows = std::max(field_rows, rows);
      }
    }
  }
  std::vector<char>& drops_of = term_drops_wall_shares_;  // per term: its own shares to walls dropped by itself
  drops_of.assign(terms.size(), 0);
  wall_terms_.clear();
  for (std::size_t t = 0; t < terms.size(); ++t)
    if (names_of[t]->acts_on_walls) wall_terms_.push_back(terms[t]);
  if (first_passive != fluid)
    for (std::size_t t = 0; t < terms.size(); ++t)
      for (const auto& name : names_of[t]->shared)
        if (!names_of[t]->acts_on_walls) {
          const auto f = static_cast<std::size_t>(std::find(shared.begin(), shared.end(), particles_.field(name)) -
                                                  shared.begin());
          drops_of[t] |= share_rows[f] > fluid;
        }
  sweep_pairs_once(
      grid_, particles_, scene_.context.support_radius, first_passive, *kernel_, relative_velocity, sweep_scratch_,
      [&](const PairOnceBlock& block) {
        for (std::size_t t = 0; t < terms.size(); ++t) {
          if (first_passive == fluid || names_of[t]->acts_on_walls) {
            terms[t]->accumulate_once(block);
            continue;
          }
          PairOnceBlock fluid_rows = block;  // the walls' rows are not this term's
          fluid_rows.first_passive = fluid;
          fluid_rows.drop_passive_shares = drops_of[t] != 0;
          terms[t]->accumulate_once(fluid_rows);
        }
      },
      gathered, shared, share_rows, rigid_body_labels(wall_terms_), merged);
}

void Simulation::sweep_kind(Kind kind, const std::vector<PairTerm*>& terms, SourceFilter source) {
  std::vector<const PairTerm*>& acting = acting_terms_;  // reused: no allocation per sweep
  acting.clear();
  bool relative_velocity = false;
  for (const PairTerm* term : terms)
    if (term->acts_on(kind, layout_)) {
      acting.push_back(term);
      relative_velocity |= term->needs_relative_velocity();
    }
  const std::size_t first = particles_.first(kind), count = particles_.count(kind);
  if (acting.empty() || count == 0) return;
  if (!source.active()) {  // the kinds the acting terms read: one kind alone filters the gather
    int read = 0, only = -1;
    for (int k = 0; k < kPersistentKinds; ++k)
      if (std::any_of(acting.begin(), acting.end(),
                      [&](const PairTerm* term) { return term->reads_from(static_cast<Kind>(k)); })) {
        ++read;
        only = k;
      }
    if (read == 0) return;
    if (read == 1) source = {particles_.kind(), static_cast<std::uint8_t>(only)};
  }
  std::vector<const double*>& gathered = gathered_fields_;  // each field once, whichever terms read it
  gathered.clear();
  for (const PairTerm* term : acting) {
    auto names = neighbour_field_names_.find(term);  // asked once per term: no allocation per step
    if (names == neighbour_field_names_.end())
      names = neighbour_field_names_.emplace(term, term->neighbour_fields()).first;
    for (const auto& name : names->second) {
      const double* field = particles_.field(name);
      if (std::find(gathered.begin(), gathered.end(), field) == gathered.end()) gathered.push_back(field);
    }
  }
  sweep_pairs(
      grid_, particles_, first, first + count, scene_.context.support_radius, *kernel_, relative_velocity,
      sweep_scratch_,
      [&](const PairBlock& block) {
        for (const PairTerm* term : acting) term->accumulate(block);
      },
      source, gathered, kind == Kind::wall ? rigid_body_labels(acting) : nullptr);
}

void Simulation::run_stage(SweepStage stage) {
  if (once_stages_[static_cast<int>(stage)])
    sweep_once(rate_stages_[static_cast<int>(stage)]);
  else
    sweep(rate_stages_[static_cast<int>(stage)]);
  for (const PairTerm* term : rate_stages_[static_cast<int>(stage)])
    term->finish_sweep(SweepView{particles_, *kernel_, *eos_, grid_, dt_});
  // What the stage wrote on the persistent particles, later stages read of halo neighbours.
  const auto& provided = provided_fields_[static_cast<int>(stage)];
  for (const auto& field : provided) particles_.copy_to_halos(field);
  for (const auto& provider : halo_providers_) provider->update_halo_fields(particles_, provided);
}

void Simulation::compute_rates() {
  ParticleSet& p = particles_;
  const auto t = Clock::now();
  const auto count = static_cast<std::ptrdiff_t>(p.fluid_count());
  const auto persistent = static_cast<std::ptrdiff_t>(p.persistent_count());
  zeroed_.clear();
  for (const auto& name : accumulated_fields_) zeroed_.push_back(p.field(name));
  const auto acceleration = p.vector_field(ParticleSet::acceleration_names());
  const auto& gravity = scene_.context.gravity;
  const int D = p.dimension();
#pragma omp parallel  // one region, one barrier: every loop writes its own field
  {
    for (double* field : zeroed_) {
#pragma omp for schedule(static) nowait
      for (std::ptrdiff_t i = 0; i < persistent; ++i) field[i] = 0.0;
    }
    for (int d = 0; d < D; ++d) {
#pragma omp for schedule(static) nowait
      for (std::ptrdiff_t i = 0; i < count; ++i) acceleration[d][i] = gravity[d];
    }
  }
  for (int stage = 0; stage < kSweepStages; ++stage) run_stage(static_cast<SweepStage>(stage));
  boundary_->add_forces(particles_);
  phase_times_.pair_sweep += seconds_since(t);
  ++phase_times_.rate_evaluations;
}

std::array<double, 3> Simulation::compute_boundary_force() {
  ParticleSet& p = particles_;
  const int D = p.dimension();
  const std::size_t n = p.fluid_count(), persistent = p.persistent_count();
  std::vector<std::string> kept = accumulated_fields_;
  for (int d = 0; d < D; ++d) kept.push_back(ParticleSet::acceleration_names()[d]);
  saved_rates_.resize(kept.size());
  for (std::size_t k = 0; k < kept.size(); ++k) {
    double* field = p.field(kept[k]);
    saved_rates_[k].assign(field, field + persistent);
    std::fill(field, field + persistent, 0.0);
  }
  for (int stage = 0; stage < static_cast<int>(SweepStage::rates); ++stage) run_stage(static_cast<SweepStage>(stage));
  const auto& terms = rate_stages_[static_cast<int>(SweepStage::rates)];
  for (PairTerm* term : terms) term->prepare(SweepView{particles_, *kernel_, *eos_, grid_, dt_});
  // Body + 1 of every wall-role particle (0 for the rest): wall particles carry their body,
  // periodic images their source's, mirror ghosts (whose source is fluid, body 0) the tank's.
  const std::size_t total = p.total_count();
  const std::uint8_t* role = p.kind();
  const double* body = p.field("body");
  body_labels_.assign(total, 0);
  for (std::size_t j = 0; j < total; ++j) {
    if (role[j] != static_cast<std::uint8_t>(Kind::wall)) continue;
    const std::size_t source = j < persistent ? j : p.halo_source()[j - persistent];
    body_labels_[j] = static_cast<std::uint8_t>(1 + body[source == ParticleSet::kRemoteSource ? j : source]);
  }
  const auto a = p.vector_field(ParticleSet::acceleration_names());
  const auto x = p.vector_field(ParticleSet::position_names());
  const double* mass = p.field("mass");
  std::vector<std::string> rate_sums;  // what the rate terms sum for their finish_sweep, zeroed per body
  for (const PairTerm* term : terms)
    for (const std::string& name : term->accumulated_fields(D)) rate_sums.push_back(name);
  body_loads_.assign(1 + solids_.size(), BodyLoad{});
  std::array<double, 3> force{0, 0, 0};
  for (std::size_t b = 0; b < body_loads_.size(); ++b) {
    for (int d = 0; d < D; ++d) std::fill(a[d], a[d] + n, 0.0);
    for (const std::string& name : rate_sums) std::fill_n(p.field(name), persistent, 0.0);
    sweep_kind(Kind::fluid, terms, SourceFilter{body_labels_.data(), static_cast<std::uint8_t>(b + 1)});
    for (const PairTerm* term : terms) term->finish_sweep(SweepView{particles_, *kernel_, *eos_, grid_, dt_});
    if (b == 0) boundary_->add_forces(particles_);
    BodyLoad& load = body_loads_[b];
    for (std::size_t i = 0; i < n; ++i) {
      const double f[3] = {mass[i] * a[0][i], mass[i] * a[1][i], D == 3 ? mass[i] * a[2][i] : 0.0};
      const double r[3] = {x[0][i], x[1][i], D == 3 ? x[2][i] : 0.0};
      for (int d = 0; d < 3; ++d) load.force[d] += f[d];
      load.moment[0] += r[1] * f[2] - r[2] * f[1];
      load.moment[1] += r[2] * f[0] - r[0] * f[2];
      load.moment[2] += r[0] * f[1] - r[1] * f[0];
    }
    load.force = communicator_.sum(load.force);
    load.moment = communicator_.sum(load.moment);
    for (int d = 0; d < 3; ++d) force[d] += load.force[d];
  }
  // The rates as they were; what the earlier stages provide (kgc_L) stays that of this state,
  // as their other fields and the halos' copies do.
  const auto provided_before_rates = [&](const std::string& name) {
    for (int stage = 0; stage < static_cast<int>(SweepStage::rates); ++stage)
      if (std::find(provided_fields_[stage].begin(), provided_fields_[stage].end(), name) !=
          provided_fields_[stage].end())
        return true;
    return false;
  };
  for (std::size_t k = 0; k < kept.size(); ++k)
    if (!provided_before_rates(kept[k])) std::copy(saved_rates_[k].begin(), saved_rates_[k].end(), p.field(kept[k]));
  boundary_force_ = force;
  return force;
}

void Simulation::update_trackers() {
  const auto t = Clock::now();
  sweep(tracker_sweep_);
  phase_times_.trackers += seconds_since(t);
}

std::size_t Simulation::neighbour_count(std::size_t i) const {
  const auto x = particles_.vector_field(ParticleSet::position_names());
  return neighbours_around({x[0][i], x[1][i], particles_.dimension() == 3 ? x[2][i] : 0.0}, i);
}

std::size_t Simulation::neighbours_around(const std::array<double, 3>& point, std::size_t except) const {
  const auto x = particles_.vector_field(ParticleSet::position_names());
  const int D = particles_.dimension();
  const double radius_sq = scene_.context.support_radius * scene_.context.support_radius;
  std::size_t count = 0;
  grid_.for_each_candidate(point.data(), [&](std::uint32_t j) {
    double r2 = 0;
    for (int d = 0; d < D; ++d) r2 += (point[d] - x[d][j]) * (point[d] - x[d][j]);
    count += j != except && r2 < radius_sq;
  });
  return count;
}

void Simulation::reorder_particles() {
  const auto t = Clock::now();
  const std::size_t persistent = particles_.persistent_count();
  reorder_order_.clear();
  reorder_order_.reserve(persistent);
  const std::uint8_t* kind = particles_.kind();
  for (int k = 0; k < kPersistentKinds; ++k)  // kind by kind, so each keeps its range
    for (const std::uint32_t i : grid_.sorted())
      if (i < persistent && kind[i] == k) reorder_order_.push_back(i);
  particles_.permute_persistent(reorder_order_.data(), reorder_scratch_);
  phase_times_.reorder += seconds_since(t);
}

std::string Simulation::crossed_face(std::size_t i) const {
  static const char* names[3][2] = {{"left", "right"}, {"bottom", "top"}, {"back", "front"}};
  const SceneContext& c = scene_.context;
  const auto x = particles_.vector_field(ParticleSet::position_names());
  for (int d = 0; d < c.dimension; ++d) {
    const int side = x[d][i] < escape_lo_[d] ? 0 : x[d][i] > escape_hi_[d] ? 1 : -1;
    if (side < 0) continue;
    const std::string face = names[d][side];
    for (const Wall& w : c.walls)
      if (w.axis == d && w.side == side) return "through the wall '" + face + "' (the boundary model let it through)";
    return "through the open '" + face + "' face (no wall there: add \"" + face + "\" to /domain/walls to close it)";
  }
  return "";
}

void Simulation::remove_escaped() {
  const SceneContext& c = scene_.context;
  ParticleSet& p = particles_;
  wall_corrections_ += boundary_->enforce(p);
  const std::size_t n = p.fluid_count();
  const auto x = p.vector_field(ParticleSet::position_names());
  for (const auto& provider : halo_providers_) provider->migrate(p);  // through a periodic face is not out
  auto outside = [&](std::size_t i) {
    bool inside = true;
    for (int d = 0; d < c.dimension; ++d) inside &= x[d][i] >= escape_lo_[d] && x[d][i] <= escape_hi_[d];
    for (int d = 0; d < c.dimension; ++d) inside |= std::isnan(x[d][i]);  // NaN stays, for the monitor
    return !inside;
  };
  std::size_t first_escaped = n;  // the lowest index outside, on any thread count
  const auto rows = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static) reduction(min : first_escaped)
  for (std::ptrdiff_t i = 0; i < rows; ++i)
    if (outside(static_cast<std::size_t>(i))) first_escaped = std::min(first_escaped, static_cast<std::size_t>(i));
  const double escaped_anywhere = communicator_.sum(first_escaped == n ? 0.0 : 1.0);
  if (escaped_anywhere == 0) return;
  escape_flags_.assign(p.persistent_count(), 0);
  for (std::size_t i = first_escaped; i < n; ++i) escape_flags_[i] = outside(i);
  if (first_escaped < n)
    hold_escape_breach(first_escaped, "fluid particle left the domain " + crossed_face(first_escaped) +
                                          " (removed from the computation)");
  const auto removed =
      static_cast<std::size_t>(communicator_.sum(static_cast<double>(p.remove_persistent(escape_flags_))));
  escapes_.push_back({time_, steps_, removed});
  escaped_total_ += removed;
}

void Simulation::advance() {
  const auto t = Clock::now();
  monitor_->pending_escape.reset();  // one a step that threw may have left
  dt_ = time_step_->next_dt(*this);
  integrator_->step(*this, dt_);
  time_ += dt_;
  ++steps_;
  if (steps_ % kReorderEvery == 0) reorder_particles();
  for (const auto& provider : halo_providers_) provider->redistribute(particles_);
  remove_escaped();
  refresh();
  record_escape_breach();
  phase_times_.steps += seconds_since(t);
}

std::size_t Simulation::memory_bytes() const {
  return particles_.memory_bytes() + grid_.memory_bytes() + sweep_scratch_.memory_bytes() +
         integrator_->memory_bytes() + reorder_order_.capacity() * 4 + reorder_scratch_.capacity() * 8;
}

FluidEnergy fluid_energy(const ParticleSet& particles, const std::array<double, 3>& gravity,
                         const std::array<double, 3>& reference, const Reductions& reductions) {
  const auto x = particles.vector_field(ParticleSet::position_names());
  const auto v = particles.vector_field(ParticleSet::velocity_names());
  const double* mass = particles.field("mass");
  FluidEnergy e;
  for (std::size_t i = 0; i < particles.fluid_count(); ++i) {
    double g_dot_x = 0, v2 = 0;
    for (int d = 0; d < particles.dimension(); ++d) {
      g_dot_x += gravity[d] * (x[d][i] - reference[d]);
      v2 += v[d][i] * v[d][i];
    }
    e.potential -= mass[i] * g_dot_x;
    e.kinetic += 0.5 * mass[i] * v2;
  }
  const auto total = reductions.sum(std::array<double, 2>{e.kinetic, e.potential});
  return {total[0], total[1]};
}

FluidEnergy Simulation::monitored_energy() const {
  return fluid_energy(particles_, scene_.context.gravity, {0.0, scene_.context.fluid_base, 0.0}, communicator_);
}

}  // namespace sphlab
