#pragma once
// Scene files: parsing (with line and column on malformed JSON), command-line overrides and
// validation of everything except plugin context checks (see Simulation). docs/scene-format.md.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sphlab/interfaces.hpp"
#include "sphlab/params.hpp"

namespace sphlab {

/// One resolved model selection: the model, its parameters (every default filled in) and
/// the JSON pointer it was selected at (for errors the model raises).
struct ModelSelection {
  std::string category;
  std::string type;
  Params params;
  std::string pointer;
};

/// A fluid block of the scene: a lattice of spacing dx filling [lo, hi] (cut to `region`).
struct FluidBlock {
  std::array<double, 3> lo{0, 0, 0}, hi{0, 0, 0};
  std::array<double, 3> velocity{0, 0, 0};
  bool hydrostatic = false;                      ///< initial density from the hydrostatic pressure
  std::optional<double> taylor_green_amplitude;  ///< U of a Taylor-Green start [m/s]
  std::optional<ModelSelection> region;          ///< a shape the block is cut to
};

/// run.monitor: the stability criteria and what a breach does.
struct MonitorSettings {
  double density_band = 0.2;
  double speed_factor = 3.0;
  double energy_rise = 0.01;
  bool stop_on_breach = true;
  std::vector<std::string> stop_on;
};

/// A scene after validation: the resolved JSON (the record written beside every run) and the
/// same content in typed form, read by the engine.
struct Scene {
  json resolved;         ///< the scene with every default filled in
  SceneContext context;  ///< derived values (h, c0, counts, ...)
  std::string source;    ///< file it came from
  std::string name;
  std::vector<FluidBlock> fluid;
  double t_end = 0;              ///< [s]
  bool flush_subnormals = true;  ///< run.flush_subnormals (set_flush_subnormals)
  /// run.pair_sweep: "auto", "each_pair_once" or "per_particle" (Simulation::pairs_once()).
  std::string pair_sweep = "auto";
  /// run.cell_size: "auto", "support", "support/2", "support/3" or "support/4" (cell_subdivisions()).
  std::string cell_size = "auto";
  MonitorSettings monitor;
  std::optional<std::string> output_folder;  ///< output.folder (null: results/NAME)
  double checkpoint_every = 0;               ///< [s]; 0: at the end and on signals only
  /// The selections of a category, in scene order (one for a single slot, any number for a list).
  const std::vector<ModelSelection>& models(const std::string& category) const;
  /// The selection of a single-model category.
  const ModelSelection& model(const std::string& category) const;
  /// The neighbour grid's cells per support radius along each axis (CellGrid's subdivisions)
  /// for run.cell_size: "support/k" gives k, "support" 1, auto 1 in 2D and 2 in 3D. Never the
  /// rank count's choice: the neighbour order, and with it the per-particle sweep's sums, is the
  /// grid's, and must be the same on any rank count.
  int cell_subdivisions() const;
  std::map<std::string, std::vector<ModelSelection>> selections;
};

/// Parses JSON text; malformed input raises InputError naming line and column.
json parse_json_text(const std::string& text, const std::string& source);
/// Reads and parses a file; a missing or unreadable file raises InputError.
json read_json_file(const std::filesystem::path& path);

/// Applies "a.b.0.c=VALUE" to a raw scene. VALUE is parsed as JSON, else taken as a string.
/// Missing objects on the way are created (validation then reports unknown keys); list
/// indices must be in range.
void apply_override(json& scene, const std::string& assignment);

/// Validates a raw scene (after overrides), collecting every problem; fills defaults and
/// derives the SceneContext. Throws InputError (exit code 2) listing all issues.
Scene resolve_scene(const json& raw, const std::string& source = {});

/// Convenience: read, override, resolve.
Scene load_scene(const std::filesystem::path& path, const std::vector<std::string>& overrides = {});

/// Scene::cell_subdivisions() of a run.cell_size value in `dimension` dimensions.
int cell_subdivisions(const std::string& cell_size, int dimension);

/// Cells of the neighbour grid (cell_subdivisions per support radius) over the domain and a
/// support radius around it, as CellGrid::configure counts them with the least margin the
/// solver gives it (wall layers may widen it).
double estimate_grid_cells(const SceneContext& context, int cell_subdivisions);
/// Bytes of that grid that do not grow with the particles: each cell's start, and per line of
/// cells (along x) the counters of two chunks per core (CellGrid::build).
double estimate_grid_bytes(const SceneContext& context, int cell_subdivisions);

/// Bytes a run of this scene needs, estimated before anything is allocated: its particles,
/// and the neighbour grid's cells, which a large domain with little fluid leaves mostly empty.
double estimate_memory_bytes(const SceneContext& context, int cell_subdivisions);

}  // namespace sphlab
