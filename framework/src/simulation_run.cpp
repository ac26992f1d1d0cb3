// The run loop (steps, observations, checkpoints, the stability monitor) and what a run
// reports: run_summary.json and composition.json.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <optional>
#include <thread>

#include "simulation_monitor.hpp"
#include "sphlab/build_identity.hpp"
#include "sphlab/output.hpp"
#include "sphlab/simulation.hpp"
#include "sphlab/threads.hpp"
#include "sphlab/version.hpp"

namespace sphlab {

void Simulation::observe_due(bool force) {
  bool trackers_done = false;
  for (std::size_t k = 0; k < observers_.size(); ++k) {
    if (!force && time_ + 0.5 * dt_ < next_observation_[k]) continue;
    if (last_observed_[k] == time_) continue;  // never two rows for one state
    if (!trackers_done) {
      update_trackers();
      bool force_needed = false;
      for (const auto& o : observers_) force_needed |= o->needs_boundary_force();
      if (force_needed) compute_boundary_force();
      trackers_done = true;
    }
    observers_[k]->observe(*this);
    last_observed_[k] = time_;
    while (next_observation_[k] <= time_ + 0.5 * dt_) next_observation_[k] += observers_[k]->interval();
  }
}

const ParticleSet& Simulation::gathered_particles() const {
  if (!communicator_.distributed()) return particles_;
  const ParticleSet& p = particles_;
  std::vector<std::uint32_t> all(p.persistent_count());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::uint32_t>(i);
  std::vector<double> local;
  p.append_records(all, local);
  const auto by_rank = communicator_.gather(local);
  if (!communicator_.is_root()) return particles_;
  gathered_ = std::make_unique<ParticleSet>(p.dimension());
  for (const auto& name : p.field_names()) gathered_->add_field(name);
  std::vector<const std::vector<double>*> lists;
  for (const auto& records : by_rank) lists.push_back(&records);
  gathered_->assign_persistent_records(lists);
  return *gathered_;
}

RunSummary Simulation::run(const RunOptions& options) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  const double cpu_start = process_cpu_seconds();
  const double t_end = scene_.t_end;
  // A checkpoint is read and checked before any file is touched.
  json checkpoint;
  if (options.resume) {  // every rank reads its own; one that cannot stops them all
    std::exception_ptr failure;
    try {
      checkpoint = read_checkpoint();
    } catch (const InputError&) {
      if (!communicator_.distributed()) throw;
      failure = std::current_exception();
    }
    const double steps = failure ? -1.0 : static_cast<double>(steps_);
    if (communicator_.max(failure ? 1.0 : 0.0) > 0) {
      if (failure) std::rethrow_exception(failure);
      throw InputError("--resume " + scene_.context.output_dir.string(), "another rank's checkpoint cannot be read",
                       "see rank 0's message; resume on the rank count the run was written with");
    }
    if (communicator_.max(steps) != -communicator_.max(-steps))
      throw InputError("--resume " + scene_.context.output_dir.string(),
                       "the ranks' checkpoints are of different steps (a run stopped while writing them)",
                       "start the run again; its output so far is kept");
    refresh();  // collective: only once every rank holds its checkpoint
  }
  write_file_atomic(scene_.context.output_dir / "scene.resolved.json", scene_.resolved.dump(2) + "\n");
  write_file_atomic(scene_.context.output_dir / "composition.json", composition().dump(2) + "\n");
  last_observed_.assign(observers_.size(), -std::numeric_limits<double>::infinity());
  {  // observers check what they need of the initialised state (fields, positions)
    IssueList issues;
    const auto& selections = scene_.models("observer");
    for (std::size_t k = 0; k < observers_.size(); ++k) try {
        observers_[k]->start(*this);
      } catch (const InputError& e) {
        for (const auto& issue : e.issues())
          issues.add(selections[k].pointer + issue.pointer, issue.message, issue.fix);
      }
    issues.throw_if_any();
  }
  if (options.resume) {
    for (std::size_t k = 0; k < observers_.size(); ++k) observers_[k]->restore_state(checkpoint["observers"][k]);
    spdlog::info("resumed at t = {:.6g} s (step {})", time_, steps_);
  } else {
    next_observation_.assign(observers_.size(), 0.0);
    observe_due(true);
  }
  const std::size_t first_step = steps_;
  const double checkpoint_every = scene_.checkpoint_every;
  double next_checkpoint =
      checkpoint_every > 0 ? (std::floor(time_ / checkpoint_every + 1e-9) + 1) * checkpoint_every : 0;

  RunSummary summary;
  auto last_progress = start;
  std::size_t last_steps = steps_;
  const double first_time = time_;
  const std::size_t n = global_fluid_count();  // at the start, for the rate
  std::optional<LoadFollower> load_follower;   // over several ranks the ranks' shares of the cores stay
  if (options.follow_load_up_to > 1 && !communicator_.distributed()) load_follower.emplace(options.follow_load_up_to);
  json thread_changes = json::array();
  while (time_ < t_end - 0.5 * dt_) {
    save_last_good();
    advance();
    if (load_follower)
      if (const auto change = load_follower->poll()) {
        spdlog::info("threads: {} -> {} at t = {:.5f} s (step {}): other processes keep {:.1f} of {} cores busy",
                     change->from, change->to, time_, steps_, change->other_busy, std::thread::hardware_concurrency());
        thread_changes.push_back(
            {{"step", steps_}, {"time", time_}, {"threads", change->to}, {"other_busy_cores", change->other_busy}});
      }
    auto t = Clock::now();
    check_stability();
    phase_times_.monitor += seconds_since(t);
    // NaN/Inf ends the run even in record mode: nothing after it means anything.
    std::string stopping;  // the first recorded breach that ends the run
    for (const auto& b : monitor_->breaches) {
      const bool listed =
          std::find(monitor_->stop_on.begin(), monitor_->stop_on.end(), b.criterion) != monitor_->stop_on.end();
      if (stopping.empty() && (b.criterion == "not_finite" || (monitor_->stop_on_breach && listed)))
        stopping = b.criterion;
    }
    if (!stopping.empty()) {
      summary.exit_code = kExitUnstable;
      summary.breach = stopping;
      restore_last_good();
      break;
    }
    t = Clock::now();
    observe_due(false);
    phase_times_.observers += seconds_since(t);
    if (checkpoint_every > 0 && time_ + 0.5 * dt_ >= next_checkpoint) {
      write_checkpoint();
      while (next_checkpoint <= time_ + 0.5 * dt_) next_checkpoint += checkpoint_every;
    }
    // Over several ranks the signal reaches them at different steps: they stop at the same one.
    const bool stop_requested =
        communicator_.distributed() ? communicator_.max(g_stop_requested ? 1.0 : 0.0) > 0 : g_stop_requested.load();
    if (stop_requested) {
      write_checkpoint();
      spdlog::warn(
          "interrupted at t = {:.5f} s (step {}); output so far and checkpoint.bin are kept (sphlab run --resume DIR)",
          time_, steps_);
      summary.exit_code = kExitInterrupted;
      break;
    }
    const auto now = clock::now();
    const double since = std::chrono::duration<double>(now - last_progress).count();
    if (options.show_progress && since >= options.progress_seconds) {
      const double rate = static_cast<double>(steps_ - last_steps) / since;
      const double elapsed = std::chrono::duration<double>(now - start).count();
      const double eta = time_ > first_time ? elapsed * (t_end - time_) / (time_ - first_time) : 0;
      spdlog::info(
          "t = {:.4f} / {:.4f} s  step {}  {:.0f} steps/s  {:.3g} M particle-steps/s  escaped {}  ETA {:.0f} s", time_,
          t_end, steps_, rate, rate * static_cast<double>(n) * 1e-6, escaped_total_, eta);
      if (decomposition_)
        spdlog::info("  {} ranks: imbalance {:.3f}, {} halo particles on rank 0, {} rebalances", communicator_.size(),
                     decomposition_->statistics().imbalance, decomposition_->statistics().halo_particles,
                     decomposition_->statistics().rebalances);
      last_progress = now;
      last_steps = steps_;
    }
  }
  // An interrupted run's current state, or a breached run's last good one, unless observed already.
  if (summary.exit_code != kExitOk) observe_due(true);
  if (summary.exit_code == kExitOk && options.final_checkpoint)
    write_checkpoint();  // a finished run can be extended with --resume
  for (const auto& o : observers_) o->finish(*this);
  summary.steps = steps_ - first_step;
  summary.time = time_;
  summary.wall_seconds = std::chrono::duration<double>(clock::now() - start).count();
  // The verdict a user reads first. A run that recorded breaches (record mode) finished but did
  // not go as it should: it ends with exit code 3 too.
  const bool stopped = summary.exit_code == kExitUnstable;
  if (summary.exit_code == kExitOk && !monitor_->breaches.empty()) summary.exit_code = kExitUnstable;
  summary.verdict = summary.exit_code == kExitInterrupted ? "interrupted"
                    : stopped                             ? "stopped"
                    : monitor_->breaches.empty()          ? "completed"
                                                          : "completed with breaches";
  json stability = monitor_->to_json();
  stability["verdict"] = summary.verdict;
  stability["stopped"] = stopped;
  stability["stopped_by"] = summary.breach.empty() ? json(nullptr) : json(summary.breach);
  stability["wall_corrections"] = wall_corrections_;
  stability["escaped_particles"] = escaped_total_;  // fluid particles lost (left the domain)
  stability["fluid_particles"] = global_fluid_count();
  stability["wall_particles"] =
      static_cast<std::size_t>(communicator_.sum(static_cast<double>(particles_.wall_count())));
  if (decomposition_) {
    const auto& d = decomposition_->statistics();
    const double steps = static_cast<double>(std::max<std::size_t>(1, summary.steps));
    const double halos = communicator_.sum(static_cast<double>(d.halo_particles));
    stability["ranks"] = {{"ranks", communicator_.size()},
                          {"slab_axis", std::string(1, "xyz"[decomposition_->axis()])},
                          {"cuts_in_cells", decomposition_->cuts()},
                          {"imbalance", d.imbalance},
                          {"largest_imbalance", communicator_.max(d.largest_imbalance)},
                          {"rebalances", d.rebalances},
                          {"halo_particles_per_rank_mean", halos / communicator_.size()},
                          {"halo_bytes_per_step_all_ranks", communicator_.sum(d.halo_bytes) / steps},
                          {"migrated_particles", communicator_.sum(static_cast<double>(d.migrated))},
                          {"exchanges_per_step", static_cast<double>(communicator_.exchange_calls()) / steps},
                          {"reductions_per_step", static_cast<double>(communicator_.reduction_calls()) / steps},
                          {"communication_seconds_max", communicator_.max(communicator_.communication_seconds())}};
  }
  summary.escaped = escaped_total_;
  write_file_atomic(scene_.context.output_dir / "escaped_particles.csv", escapes_csv());
  if (escaped_total_ > 0)
    spdlog::warn("{} fluid particles left the domain and were removed (escaped_particles.csv)", escaped_total_);
  stability["pair_sweep"] = pair_sweep_description();
  stability["builds"] = builds_;
  stability["steps"] = steps_;
  stability["time"] = time_;
  stability["wall_seconds"] = summary.wall_seconds;
  stability["cpu_seconds"] = communicator_.sum(process_cpu_seconds() - cpu_start);  // all threads, all ranks
  if (load_follower) stability["thread_changes"] = thread_changes;
  stability["particle_steps"] = static_cast<double>(summary.steps * n);
  stability["particle_steps_per_second"] =
      summary.wall_seconds > 0 ? static_cast<double>(summary.steps * n) / summary.wall_seconds : 0.0;
  write_file_atomic(scene_.context.output_dir / "run_summary.json", stability.dump(2) + "\n");
  return summary;
}

json Simulation::composition() const {
  const SceneContext& c = scene_.context;
  json slots = json::object();
  for (const CategoryInfo& category : Registry::categories()) {
    auto describe = [&](const ModelSelection& selection) {
      const PluginInfo& info = Registry::instance().find(category.name, selection.type);
      json parameters = selection.params.values();
      parameters.erase("type");
      return json{{"plugin", info.name},
                  {"description", info.description},
                  {"reference", info.reference},
                  {"parameters", parameters}};
    };
    const auto& selections = scene_.models(category.name);
    if (category.is_list) {
      json list = json::array();
      for (const auto& selection : selections) list.push_back(describe(selection));
      slots[category.slot] = list;
    } else {
      slots[category.slot] = describe(selections.front());
    }
  }
  const double g = c.gravity_magnitude();
  const double dt_acoustic = 0.4 * c.h / c.c0;
  const double dt_force = g > 0 ? 0.25 * std::sqrt(c.h / g) : std::numeric_limits<double>::infinity();
  json derived = {{"dimension", c.dimension},
                  {"particle_spacing", c.spacing},
                  {"smoothing_length_h", c.h},
                  {"support_radius", c.support_radius},
                  {"fluid_particles", c.fluid_count},
                  {"particle_mass", c.particle_mass},
                  {"fluid_height_H", c.fluid_height},
                  {"v_max", c.v_max},
                  {"c0", c.c0},
                  {"dt", time_step_->nominal_dt()},
                  {"courant_number", time_step_->nominal_dt() * c.c0 / c.h},
                  {"stable_dt_acoustic_0.4h_over_c0", dt_acoustic},
                  {"stable_dt_force_0.25sqrt_h_over_g", std::isfinite(dt_force) ? json(dt_force) : json(nullptr)},
                  {"memory_estimate_bytes",
                   static_cast<std::size_t>(std::min(estimate_memory_bytes(c, scene_.cell_subdivisions()), 1e19))},
                  {"pair_sweep", pair_sweep_description()},
                  {"cell_size", grid_.cell_size()}};
  return {{"sphlab_version", kVersion}, {"build", builds_.back()}, {"scene", scene_.name},
          {"source", scene_.source},    {"slots", slots},          {"derived", derived}};
}

}  // namespace sphlab
