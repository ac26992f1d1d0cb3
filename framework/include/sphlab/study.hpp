#pragma once
// Studies: a base scene, axes of overrides and metrics (docs/studies.md). `sphlab study`
// validates every run's scene first, runs the grid (several runs at once where cores allow,
// skipping finished runs and resuming interrupted ones), then computes each run's metrics from
// its output files and writes results.csv, results.md and results.json.
#include <filesystem>
#include <string>
#include <vector>

#include "sphlab/params.hpp"

namespace sphlab {

struct StudyRun {
  std::vector<std::string> labels;     ///< one per axis
  std::vector<std::string> overrides;  ///< "key=JSON" for sphlab run --set, study-wide first
  std::filesystem::path folder;
  json resolved_scene;  ///< the run's scene after every default: a finished run is reused only for the same
};

struct Study {
  std::string name;
  std::filesystem::path base_scene;
  std::vector<std::string> axis_names;
  std::vector<StudyRun> runs;
  int reference_axis = -1;  ///< runs are compared with the run that has reference_label on it
  std::string reference_label;
  std::filesystem::path experiment;  ///< front data (T, Z), empty if none
  double front_window[2] = {0.5, 3.0};
  double noise_cutoff_hz = 10;
  std::string wall = "right";
  int jobs = 1;
};

/// Reads and checks a study file; every run's scene is resolved too (errors name the study's
/// JSON pointer and the scene's). Run folders go below `output`.
Study load_study(const std::filesystem::path& path, const std::filesystem::path& output);

/// The figures of one finished run (null where the run wrote no file for them).
json run_metrics(const std::filesystem::path& folder, const Study& study);

/// Runs what is not done yet with `sphlab_executable`, then writes the result tables.
/// Returns the number of runs that failed (a breach counts as a result, not a failure).
int run_study(const Study& study, const std::filesystem::path& output, const std::string& sphlab_executable);

}  // namespace sphlab
