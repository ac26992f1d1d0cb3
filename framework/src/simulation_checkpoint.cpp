// Checkpoints: writing, reading and checking them, and the escaped-particle records they carry.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <fstream>

#include "simulation_monitor.hpp"
#include "sphlab/output.hpp"
#include "sphlab/version.hpp"

namespace sphlab {

// Checkpoint file: one line of JSON (state and field list), then each fluid field's values as
// raw doubles in that order. Restoring it and refreshing reproduces the run bit for bit. Over
// several ranks each rank writes its own particles (checkpoint.rank-R.bin), with the slabs.
std::filesystem::path Simulation::checkpoint_path() const {
  const std::string name =
      communicator_.distributed() ? fmt::format("checkpoint.rank-{}.bin", communicator_.rank()) : "checkpoint.bin";
  return scene_.context.output_dir / name;
}

void Simulation::write_checkpoint() const {
  const ParticleSet& p = particles_;
  json observers = json::array();
  for (const auto& o : observers_) observers.push_back(o->save_state());
  const json header = {{"format", "sphlab-checkpoint"},
                       {"version", kVersion},
                       {"builds", builds_},
                       {"dimension", p.dimension()},
                       {"fluid_count", p.fluid_count()},
                       {"wall_count", p.wall_count()},
                       {"escapes", escapes_json()},
                       {"fields", p.field_names()},
                       {"time", time_},
                       {"steps", steps_},
                       {"dt", dt_},
                       {"next_observation", next_observation_},
                       {"observers", observers},
                       {"monitor", monitor_->to_json()},
                       {"wall_corrections", wall_corrections_},
                       {"ranks", communicator_.size()},
                       {"cuts", decomposition_ ? json(decomposition_->cuts()) : json(nullptr)}};
  std::string content = header.dump() + "\n";
  for (const auto& name : p.field_names())
    content.append(reinterpret_cast<const char*>(p.field(name)), p.persistent_count() * sizeof(double));
  write_own_file_atomic(checkpoint_path(), content);
}

json Simulation::escapes_json() const {
  json list = json::array();
  for (const auto& e : escapes_) list.push_back({e.time, e.step, e.count});
  return list;
}

std::string Simulation::escapes_csv() const {
  std::string text = "t [s],step,removed,removed_total\n";
  std::size_t total = 0;
  for (const auto& e : escapes_) {
    total += e.count;
    text += fmt::format("{:.10g},{},{},{}\n", e.time, e.step, e.count, total);
  }
  return text;
}

json Simulation::read_checkpoint() {
  const auto path = checkpoint_path();
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError("--resume " + scene_.context.output_dir.string(),
                     "no " + path.filename().string() + " in this folder",
                     communicator_.distributed()
                         ? "resume on the rank count the run was written with (its checkpoint.rank-R.bin files)"
                         : "resume a folder written by sphlab run (checkpoints: output.checkpoint_every)");
  std::string line;
  std::getline(in, line);
  json header;
  try {
    header = json::parse(line);
  } catch (const json::parse_error&) {
    throw InputError(path.string(), "not a sphlab checkpoint", "resume a folder written by sphlab run");
  }
  ParticleSet& p = particles_;
  if (header.value("ranks", 1) != communicator_.size())
    throw InputError(
        path.string(),
        fmt::format("checkpoint of a run on {} ranks, resumed on {}", header.value("ranks", 1), communicator_.size()),
        fmt::format("resume with mpirun -np {}", header.value("ranks", 1)));
  // Over several ranks, the slabs moved: each rank's counts are its own.
  const bool distributed = communicator_.distributed();
  if (header.value("format", "") != "sphlab-checkpoint" || header["version"] != kVersion ||
      header["dimension"] != p.dimension() || !header["fluid_count"].is_number_unsigned() ||
      (!distributed && header["fluid_count"].get<std::size_t>() > p.fluid_count()) ||
      (!distributed && header["wall_count"] != p.wall_count()) || !header["wall_count"].is_number_unsigned() ||
      header["fields"] != json(p.field_names()) || header["observers"].size() != observers_.size() ||
      header["next_observation"].size() != observers_.size())
    throw InputError(path.string(), "checkpoint does not match this scene or sphlab version " + std::string(kVersion),
                     "resume with the scene.resolved.json it was written with");
  // Fluid particles removed before the checkpoint stay removed.
  p.resize_persistent(header["fluid_count"], header["wall_count"]);
  for (const auto& name : p.field_names()) {
    in.read(reinterpret_cast<char*>(p.field(name)),
            static_cast<std::streamsize>(p.persistent_count() * sizeof(double)));
    if (!in) throw InputError(path.string(), "checkpoint is truncated", "resume from a complete checkpoint");
  }
  time_ = header["time"];
  steps_ = header["steps"];
  dt_ = header["dt"];
  next_observation_ = header["next_observation"].get<std::vector<double>>();
  monitor_->restore(header["monitor"]);
  wall_corrections_ = header["wall_corrections"];
  // A checkpoint of another build resumes (the format is the version's), but the run is then
  // not one build's: said here and in run_summary.json's "builds".
  const std::string this_build = builds_.back();
  const json& recorded = header.contains("builds") ? header["builds"] : json();
  const bool listed =
      recorded.is_array() && !recorded.empty() &&
      std::all_of(recorded.begin(), recorded.end(), [](const json& build) { return build.is_string(); });
  builds_ = listed ? recorded.get<std::vector<std::string>>() : std::vector<std::string>{"unrecorded"};
  if (builds_.back() != this_build) {
    if (communicator_.rank() == 0)
      spdlog::warn(
          "this run was begun by another build of sphlab ({}); this build ({}) continues it, so its results "
          "are not one build's (run_summary.json: builds)",
          builds_.back(), this_build);
    builds_.push_back(this_build);
  }
  if (decomposition_) {
    const std::vector<int> cuts =
        header["cuts"].is_array() ? header["cuts"].get<std::vector<int>>() : std::vector<int>{};
    if (!decomposition_->fits(cuts))
      throw InputError(
          path.string(),
          fmt::format("the checkpoint's slabs ({}) are not slabs of this run's grid of {} columns of "
                      "{:.4g} m cells (run.cell_size {})",
                      header["cuts"].dump(), decomposition_->columns(), grid_.cell_size(), scene_.cell_size),
          "resume with the build that wrote it, or set run.cell_size in scene.resolved.json to the "
          "cells the run began with (builds before run.cell_size had support/2)");
    decomposition_->set_cuts(cuts);
  }
  escapes_.clear();
  escaped_total_ = 0;
  for (const auto& e : header["escapes"]) {
    escapes_.push_back({e[0].get<double>(), e[1].get<std::size_t>(), e[2].get<std::size_t>()});
    escaped_total_ += escapes_.back().count;
  }
  return header;
}

}  // namespace sphlab
