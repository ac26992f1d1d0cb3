// The sphlab command: run, check and list plugins. Thin: all work is in the framework.
#include <fmt/format.h>
#include <omp.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "sphlab/plugin_docs.hpp"
#include "sphlab/plugin_loader.hpp"
#include "sphlab/registry.hpp"
#include "sphlab/scene.hpp"
#include "sphlab/simulation.hpp"
#include "sphlab/study.hpp"
#include "sphlab/version.hpp"

namespace fs = std::filesystem;
using namespace sphlab;

namespace {

const char* kUsage =
    "sphlab: composable SPH solver\n\n"
    "usage: sphlab COMMAND [options]\n\n"
    "commands:\n"
    "  run SCENE      run a scene and write its results\n"
    "  check SCENE    validate a scene and print the composed solver\n"
    "  plugins [CAT]  list the models of every (or one) category with their parameters\n"
    "  study STUDY    run a grid of scene variants and tabulate their cost and error\n\n"
    "options: --help (also after a command), --version, -v (debug log), -q (warnings only),\n"
    "         --plugin LIB (load a shared library of models first; also the scene key \"plugins\")\n";

const char* kRunUsage =
    "usage: sphlab run SCENE [--out DIR] [--set KEY=VALUE]... [--overwrite] [--threads N] [-v|-q]\n"
    "       sphlab run --resume DIR [--set run.t_end=T] [--threads N]\n\n"
    "  --out DIR        output folder (default: output.folder of the scene, else results/NAME)\n"
    "  --set KEY=VALUE  override any scene value by dotted path, e.g. --set models.viscosity.0.alpha=0.01\n"
    "                   (VALUE is JSON, else a string); validated like the scene itself\n"
    "  --overwrite      allow a non-empty output folder (files of the same name are replaced, others kept)\n"
    "  --threads N      OpenMP threads (default: OMP_NUM_THREADS or all cores)\n"
    "  --no-progress    no progress lines\n"
    "  --resume DIR     continue the run in DIR from its checkpoint.bin (bit-identical to an\n"
    "                   uninterrupted run); checkpoints: output.checkpoint_every, the end of a run,\n"
    "                   and SIGINT/SIGTERM (the step is finished, a checkpoint written, exit code 4)\n\n"
    "exit codes: 0 done, 2 bad input (nothing written), 3 stability breach, 4 interrupted\n";

const char* kCheckUsage =
    "usage: sphlab check SCENE [--set KEY=VALUE]... [--json]\n\n"
    "Validates SCENE (every error with its JSON pointer), then prints which plugin fills each\n"
    "slot with all parameters (defaults included) and the derived values. Exit code 2 if invalid.\n";

const char* kStudyUsage =
    "usage: sphlab study STUDY [--out DIR] [--no-plots]\n\n"
    "Runs every combination of the study's axes (docs/studies.md) below DIR/runs (default\n"
    "results/studies/NAME), several at once where cores allow; finished runs are skipped and\n"
    "interrupted ones resumed, so the command can be repeated. Then writes results.csv,\n"
    "results.md and results.json, and plots (scripts/plot_study.py, needs python3-matplotlib).\n"
    "Exit code 1 if a run failed (a stability breach is a result, not a failure).\n";

const char* kPluginsUsage =
    "usage: sphlab plugins [CATEGORY] [--json | --markdown]\n\n"
    "Lists every registered model with its description, reference and parameters.\n";

struct Arguments {
  std::vector<std::string> positional;
  std::vector<std::string> overrides;
  std::string out;
  std::string resume;
  bool overwrite = false, json_output = false, markdown = false, help = false, progress = true, plots = true;
  int threads = 0;
};

Arguments parse_arguments(int argc, char** argv, int first) {
  Arguments a;
  for (int k = first; k < argc; ++k) {
    const std::string arg = argv[k];
    auto value = [&](const std::string& flag) -> std::string {
      if (k + 1 >= argc) throw InputError(flag, "missing value after " + flag, "write " + flag + " VALUE");
      return argv[++k];
    };
    if (arg == "--help" || arg == "-h")
      a.help = true;
    else if (arg == "--set")
      a.overrides.push_back(value(arg));
    else if (arg.rfind("--set=", 0) == 0)
      a.overrides.push_back(arg.substr(6));
    else if (arg == "--out")
      a.out = value(arg);
    else if (arg == "--resume")
      a.resume = value(arg);
    else if (arg == "--plugin")
      load_plugin_library(value(arg), "--plugin");
    else if (arg == "--overwrite")
      a.overwrite = true;
    else if (arg == "--json")
      a.json_output = true;
    else if (arg == "--markdown")
      a.markdown = true;
    else if (arg == "--no-progress")
      a.progress = false;
    else if (arg == "--no-plots")
      a.plots = false;
    else if (arg == "--threads") {
      const std::string v = value(arg);
      try {
        a.threads = std::stoi(v);
      } catch (const std::exception&) {
        a.threads = 0;
      }
      if (a.threads < 1)
        throw InputError("--threads", "'" + v + "' is not a positive integer", "give e.g. --threads 2");
    } else if (arg == "-v")
      spdlog::set_level(spdlog::level::debug);
    else if (arg == "-q")
      spdlog::set_level(spdlog::level::warn);
    else if (arg.size() > 1 && arg[0] == '-')
      throw InputError(arg, "unknown option " + arg, "see sphlab COMMAND --help");
    else
      a.positional.push_back(arg);
  }
  return a;
}

void print_check(const Simulation& simulation) {
  const json c = simulation.composition();
  fmt::print("scene {} ({}) is valid\n\ncomposed solver:\n", c["scene"].get<std::string>(),
             c["source"].get<std::string>());
  for (const auto& [slot, value] : c["slots"].items()) {
    auto line = [&](const json& s) {
      std::string params;
      for (const auto& [k, v] : s["parameters"].items()) params += (params.empty() ? "" : ", ") + k + "=" + v.dump();
      return s["plugin"].get<std::string>() + (params.empty() ? "" : " (" + params + ")");
    };
    if (value.is_array()) {
      fmt::print("  {:<28} {}\n", slot, value.empty() ? "(none)" : "");
      for (const auto& s : value) fmt::print("  {:<28}   - {}\n", "", line(s));
    } else {
      fmt::print("  {:<28} {}\n", slot, line(value));
    }
  }
  fmt::print("\nderived values:\n");
  for (const auto& [k, v] : c["derived"].items()) fmt::print("  {:<36} {}\n", k, v.dump());
}

int command_check(const Arguments& a) {
  if (a.help) return std::fputs(kCheckUsage, stdout), kExitOk;
  if (a.positional.size() != 1) throw InputError("check", "expected one scene file", "sphlab check SCENE");
  Simulation simulation(load_scene(a.positional[0], a.overrides));
  if (a.json_output)
    fmt::print("{}\n", simulation.composition().dump(2));
  else
    print_check(simulation);
  return kExitOk;
}

fs::path prepare_output_folder(const fs::path& folder, bool overwrite) {
  std::error_code ec;
  if (fs::exists(folder, ec)) {
    if (!fs::is_directory(folder, ec))
      throw InputError("--out " + folder.string(), "exists and is not a folder", "give a folder path");
    if (!fs::is_empty(folder, ec) && !overwrite)
      throw InputError("--out " + folder.string(), "output folder exists and is not empty",
                       "give another --out, or --overwrite (replaces this run's files, keeps others)");
  } else if (!fs::create_directories(folder, ec)) {
    throw InputError("--out " + folder.string(), "cannot create the output folder: " + ec.message(),
                     "choose a writable location");
  }
  const fs::path probe = folder / ".sphlab-write-test";
  FILE* f = std::fopen(probe.c_str(), "w");
  if (f == nullptr)
    throw InputError("--out " + folder.string(), "output folder is not writable", "choose a writable location");
  std::fclose(f);
  fs::remove(probe, ec);
  return folder;
}

extern "C" void request_stop(int) { g_stop_requested = true; }

/// On --resume, --set may change only when the run ends and what it writes (run.t_end,
/// output.*): the state so far was computed with the rest.
void refuse_physics_changes(const Scene& original, const Scene& changed) {
  std::vector<std::string> refused;
  for (const auto& operation : json::diff(original.resolved, changed.resolved)) {
    const std::string path = operation["path"];
    if (path != "/run/t_end" && path.rfind("/output/", 0) != 0) refused.push_back(path);
  }
  if (!refused.empty())
    throw InputError("--set",
                     "changes " + join(refused) + " of a run being resumed, whose state so far used the old values",
                     "on --resume only run.t_end and output.* may change; start a new run for the rest");
}

int command_run(const Arguments& a) {
  if (a.help) return std::fputs(kRunUsage, stdout), kExitOk;
  const bool resume = !a.resume.empty();
  if (a.positional.size() != (resume ? 0u : 1u))
    throw InputError("run", resume ? "--resume takes the run folder, not a scene" : "expected one scene file",
                     "sphlab run SCENE [--out DIR], or sphlab run --resume DIR");
  if (resume && !fs::exists(fs::path(a.resume) / "scene.resolved.json"))
    throw InputError("--resume " + a.resume, "no scene.resolved.json in this folder",
                     "resume a folder written by sphlab run");
  Scene scene =
      load_scene(resume ? fs::path(a.resume) / "scene.resolved.json" : fs::path(a.positional[0]), a.overrides);
  if (resume && !a.overrides.empty())
    refuse_physics_changes(load_scene(fs::path(a.resume) / "scene.resolved.json"), scene);
  fs::path out = resume ? fs::path(a.resume) : fs::path(a.out);
  if (out.empty()) {
    out = scene.output_folder ? fs::path(*scene.output_folder) : fs::path("results") / scene.name;
  }
  scene.context.output_dir = out;
  Simulation run(std::move(scene));  // all plugin context checks, before anything is written
  prepare_output_folder(out, a.overwrite || resume);
  if (a.threads > 0) omp_set_num_threads(a.threads);
  const json derived = run.composition()["derived"];
  spdlog::info("scene {}: {} fluid particles, h = {:.4g} m, c0 = {:.4g} m/s, dt = {:.3g} s, {} threads -> {}",
               run.scene().name, derived["fluid_particles"].get<std::size_t>(),
               derived["smoothing_length_h"].get<double>(), derived["c0"].get<double>(), derived["dt"].get<double>(),
               omp_get_max_threads(), out.string());
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  run.initialise();
  RunOptions options;
  options.show_progress = a.progress;
  options.resume = resume;
  const RunSummary s = run.run(options);
  spdlog::info(
      "{} steps to t = {:.4f} s in {:.1f} s wall ({:.3g} M particle-steps/s){}", s.steps, s.time, s.wall_seconds,
      s.wall_seconds > 0 ? s.steps * static_cast<double>(run.particles().fluid_count()) / s.wall_seconds * 1e-6 : 0.0,
      s.breach.empty() ? "" : "; stopped: stability breach '" + s.breach + "' (see run_summary.json)");
  const std::string verdict =
      fmt::format("{}: {} fluid particles lost, exit code {} (run_summary.json)", s.verdict, s.escaped, s.exit_code);
  if (s.exit_code == kExitOk)
    spdlog::info("{}", verdict);
  else
    spdlog::warn("{}", verdict);
  return s.exit_code;
}

int command_study(const Arguments& a) {
  if (a.help) return std::fputs(kStudyUsage, stdout), kExitOk;
  if (a.positional.size() != 1) throw InputError("study", "expected one study file", "sphlab study STUDY.json");
  const json raw = read_json_file(a.positional[0]);
  const bool named = raw.is_object() && raw.contains("name") && raw["name"].is_string();
  const std::string name = named ? raw["name"].get<std::string>() : fs::path(a.positional[0]).stem().string();
  const fs::path out = a.out.empty() ? fs::path("results") / "studies" / name : fs::path(a.out);
  const Study study = load_study(a.positional[0], fs::absolute(out));
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  const int failures = run_study(study, fs::absolute(out), self);
  if (g_stop_requested) {
    spdlog::warn("interrupted: run the same command again to resume the study");
    return kExitInterrupted;
  }
  spdlog::info("results: {}", (out / "results.md").string());
  if (a.plots) {
    const fs::path script = fs::path(SPHLAB_SCRIPTS_DIR) / "plot_study.py";
    const std::string command = fmt::format("/usr/bin/python3 '{}' '{}'", script.string(), out.string());
    if (!fs::exists("/usr/bin/python3") || !fs::exists(script) || std::system(command.c_str()) != 0)
      spdlog::warn("no plots (needs /usr/bin/python3 with matplotlib and {}); the tables are written", script.string());
  }
  return failures > 0 ? 1 : kExitOk;
}

int command_plugins(const Arguments& a) {
  if (a.help) return std::fputs(kPluginsUsage, stdout), kExitOk;
  const std::string category = a.positional.empty() ? "" : a.positional[0];
  if (!category.empty()) {
    std::vector<std::string> names;
    for (const auto& c : Registry::categories()) names.push_back(c.name);
    if (std::find(names.begin(), names.end(), category) == names.end())
      throw InputError(
          category, "unknown category '" + category + "'; categories: " + join(names) + did_you_mean(category, names),
          "sphlab plugins CATEGORY with one of those");
  }
  if (a.json_output)
    fmt::print("{}\n", plugins_json(category).dump(2));
  else if (a.markdown)
    fmt::print("{}", plugins_markdown(category));
  else
    fmt::print("{}", plugins_text(category));
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  spdlog::set_pattern("[%H:%M:%S] %^%l%$ %v");
  if (const auto refusals = Registry::instance().take_refusals(); !refusals.empty()) {
    fmt::print(stderr, "internal error: built-in models refused: {}\n", join(refusals, "; "));
    return kExitInternal;
  }
  try {
    if (argc < 2) {
      std::fputs(kUsage, stderr);
      return kExitBadInput;
    }
    const std::string command = argv[1];
    if (command == "--help" || command == "-h" || command == "help") return std::fputs(kUsage, stdout), kExitOk;
    if (command == "--version") return fmt::print("sphlab {}\n", kVersion), kExitOk;
    const Arguments a = parse_arguments(argc, argv, 2);
    if (command == "run") return command_run(a);
    if (command == "check") return command_check(a);
    if (command == "plugins") return command_plugins(a);
    if (command == "study") return command_study(a);
    const std::vector<std::string> commands = {"run", "check", "plugins", "study"};
    throw InputError(command, "unknown command '" + command + "'" + did_you_mean(command, commands),
                     "use run, check, plugins or study (sphlab --help)");
  } catch (const InputError& e) {
    for (const auto& issue : e.issues()) fmt::print(stderr, "{}\n", issue.str());
    return kExitBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "internal error: {}\n", e.what());
    return kExitInternal;
  }
}
