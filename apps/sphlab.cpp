// The sphlab command: run, check and list plugins. Thin: all work is in the framework.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <omp.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "sphlab/communicator.hpp"
#include "sphlab/plugin_docs.hpp"
#include "sphlab/plugin_loader.hpp"
#include "sphlab/registry.hpp"
#include "sphlab/scene.hpp"
#include "sphlab/simulation.hpp"
#include "sphlab/study.hpp"
#include "sphlab/threads.hpp"
#include "sphlab/version.hpp"

namespace fs = std::filesystem;
using namespace sphlab;

namespace {

/// Options of every command; CLI11 fills them (global flags are accepted anywhere).
struct Arguments {
  std::string scene;
  std::vector<std::string> overrides;
  std::string out;
  std::string resume;
  std::string category;
  bool overwrite = false, json_output = false, markdown = false, no_progress = false, no_plots = false;
  int threads = 0;
};

const char* kExitCodes =
    "exit codes: 0 done; 1 internal error (a bug: please report it); 2 bad input (nothing written);\n"
    "            3 stability breach (the run stopped, or finished having recorded breaches);\n"
    "            4 interrupted (checkpoint written); 5 a study finished with failed runs\n";

/// A file shipped with sphlab (scripts/, scenes/, ...), found relative to this program: the
/// installed layout (bin/../share/sphlab) or the source tree of a build in SOURCE/build.
/// SPHLAB_SHARE_DIR overrides both. Empty if not found.
fs::path shipped_file(const fs::path& relative) {
  std::vector<fs::path> roots;
  if (const char* env = std::getenv("SPHLAB_SHARE_DIR")) roots.emplace_back(env);
  const fs::path bin = fs::read_symlink("/proc/self/exe").parent_path();
  roots.push_back(bin.parent_path() / "share" / "sphlab");
  roots.push_back(bin.parent_path());
  for (const auto& root : roots)
    if (fs::exists(root / relative)) return root / relative;
  return {};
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
  Simulation simulation(load_scene(a.scene, a.overrides));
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

/// Console at the chosen level, and run.log in the output folder with every message (debug
/// included) from here on.
void log_to_file(const fs::path& file) {
  auto console = spdlog::default_logger()->sinks().front();
  auto log_file = std::make_shared<spdlog::sinks::basic_file_sink_mt>(file.string(), true);
  log_file->set_level(spdlog::level::debug);
  console->set_level(spdlog::default_logger()->level());
  auto logger = std::make_shared<spdlog::logger>("sphlab", spdlog::sinks_init_list{console, log_file});
  logger->set_level(spdlog::level::debug);
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%H:%M:%S] %^%l%$ %v");
}

/// Debug: the composed solver, one line per slot.
void log_composition(const Simulation& run) {
  const json c = run.composition();
  for (const auto& [slot, value] : c["slots"].items()) {
    for (const auto& s : value.is_array() ? value : json::array({value}))
      spdlog::debug("composition: {} = {} {}", slot, s["plugin"].get<std::string>(), s["parameters"].dump());
  }
  for (const auto& [k, v] : c["derived"].items()) spdlog::debug("derived: {} = {}", k, v.dump());
}

/// Debug: neighbours per fluid particle (min / mean / max) of the current state.
void log_neighbour_statistics(const Simulation& run) {
  const std::size_t n = run.particles().fluid_count();
  if (n == 0) return;
  std::size_t low = SIZE_MAX, high = 0, sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = run.neighbour_count(i);
    low = std::min(low, k), high = std::max(high, k), sum += k;
  }
  spdlog::debug("neighbours per fluid particle: min {}, mean {:.1f}, max {} (support {:.4g} m)", low,
                static_cast<double>(sum) / static_cast<double>(n), high, run.context().support_radius);
}

/// Debug: wall time per phase, per step.
void log_phase_times(const Simulation& run, std::size_t steps) {
  if (steps == 0) return;
  const PhaseTimes& t = run.phase_times();
  const double per = 1e3 / static_cast<double>(steps);
  spdlog::debug(
      "ms per step: pair sweep {:.3f}, binning {:.3f}, boundary {:.3f}, EOS {:.3f}, reorder {:.3f}, integration "
      "{:.3f}, trackers {:.3f}, observers {:.3f}, monitor {:.3f}; {} rate evaluations",
      t.pair_sweep * per, t.binning * per, t.boundary * per, t.eos * per, t.reorder * per, t.integration() * per,
      t.trackers * per, t.observers * per, t.monitor * per, t.rate_evaluations);
}

int command_run(const Arguments& a) {
  const bool resume = !a.resume.empty();
  if (resume == !a.scene.empty())
    throw InputError("run", resume ? "--resume takes the run folder, not a scene" : "expected one scene file",
                     "sphlab run SCENE [--out DIR], or sphlab run --resume DIR");
  if (resume && !fs::exists(fs::path(a.resume) / "scene.resolved.json"))
    throw InputError("--resume " + a.resume, "no scene.resolved.json in this folder",
                     "resume a folder written by sphlab run");
  Scene scene = load_scene(resume ? fs::path(a.resume) / "scene.resolved.json" : fs::path(a.scene), a.overrides);
  if (resume && !a.overrides.empty())
    refuse_physics_changes(load_scene(fs::path(a.resume) / "scene.resolved.json"), scene);
  fs::path out = resume ? fs::path(a.resume) : fs::path(a.out);
  if (out.empty()) {
    out = scene.output_folder ? fs::path(*scene.output_folder) : fs::path("results") / scene.name;
  }
  scene.context.output_dir = out;
  Simulation run(std::move(scene));  // all plugin context checks, before anything is written
  const Communicator& ranks = world();
  {  // rank 0 checks and creates the folder; the others learn whether it could
    std::exception_ptr refused;
    if (ranks.is_root()) try {
        prepare_output_folder(out, a.overwrite || resume);
      } catch (const InputError&) {
        refused = std::current_exception();
      }
    if (ranks.max(refused ? 1.0 : 0.0) > 0) {
      if (refused) std::rethrow_exception(refused);
      throw InputError("--out " + out.string(), "rank 0 refused the output folder", "see rank 0's message");
    }
  }
  if (ranks.is_root()) log_to_file(out / "run.log");
  ThreadChoice threads = choose_thread_count(a.threads);
  if (ranks.distributed() && threads.chosen) {
    // The idle cores are shared by the ranks on this machine.
    const char* local = std::getenv("OMPI_COMM_WORLD_LOCAL_SIZE");
    const int per_machine = local != nullptr ? std::max(1, std::atoi(local)) : ranks.size();
    threads = {std::max(1, threads.threads / per_machine),
               fmt::format("{}, shared by {} ranks on this machine", threads.reason, per_machine), true};
  }
  const json derived = run.composition()["derived"];
  // Each rank's share of the fluid particles (about; the slabs follow the particles).
  threads = limit_to_particles(threads,
                               derived["fluid_particles"].get<std::size_t>() / static_cast<std::size_t>(ranks.size()));
  omp_set_num_threads(threads.threads);
  spdlog::info("scene {}: {} fluid particles, h = {:.4g} m, c0 = {:.4g} m/s, dt = {:.3g} s, {} threads ({}; {}) -> {}",
               run.scene().name, derived["fluid_particles"].get<std::size_t>(),
               derived["smoothing_length_h"].get<double>(), derived["c0"].get<double>(), derived["dt"].get<double>(),
               threads.threads, threads.reason, openmp_wait_description(), out.string());
  log_composition(run);
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  run.initialise();
  if (const SlabDecomposition* slabs = run.decomposition())
    spdlog::info(
        "{} MPI ranks, slabs along {} with cuts at cells {} (rank 0 writes the output, every rank its "
        "checkpoint.rank-R.bin)",
        ranks.size(), "xyz"[slabs->axis()], fmt::join(slabs->cuts(), ", "));
  log_neighbour_statistics(run);
  RunOptions options;
  if (threads.chosen)  // up to what the particles keep busy on every core
    options.follow_load_up_to =
        limit_to_particles({std::max(1, static_cast<int>(std::thread::hardware_concurrency())), "", true},
                           derived["fluid_particles"].get<std::size_t>())
            .threads;
  options.show_progress = !a.no_progress;
  options.resume = resume;
  const RunSummary s = run.run(options);
  log_neighbour_statistics(run);
  log_phase_times(run, s.steps);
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
  if (world().distributed())
    throw InputError("study", "a study runs its runs side by side on one machine, not under mpirun",
                     "run sphlab study without mpirun, or mpirun -np N sphlab run SCENE for one large run");
  const json raw = read_json_file(a.scene);
  const bool named = raw.is_object() && raw.contains("name") && raw["name"].is_string();
  const std::string name = named ? raw["name"].get<std::string>() : fs::path(a.scene).stem().string();
  const fs::path out = a.out.empty() ? fs::path("results") / "studies" / name : fs::path(a.out);
  const Study study = load_study(a.scene, fs::absolute(out));
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  const int failures = run_study(study, fs::absolute(out), self);
  if (g_stop_requested) {
    spdlog::warn("interrupted: run the same command again to resume the study");
    return kExitInterrupted;
  }
  spdlog::info("results: {}", (out / "results.md").string());
  if (!a.no_plots) {
    const fs::path script = shipped_file("scripts/plot_study.py");
    const std::string command = fmt::format("/usr/bin/python3 '{}' '{}'", script.string(), out.string());
    spdlog::debug("plots: {}", command);
    if (!fs::exists("/usr/bin/python3") || script.empty() || std::system(command.c_str()) != 0)
      spdlog::warn(
          "no plots (needs /usr/bin/python3 with matplotlib and scripts/plot_study.py); the tables are written");
  }
  if (failures > 0) spdlog::warn("{} runs failed (see their run.log)", failures);
  return failures > 0 ? kExitStudyFailures : kExitOk;
}

int command_plugins(const Arguments& a) {
  const std::string& category = a.category;
  if (!category.empty()) {
    std::vector<std::string> names;
    for (const auto& c : Registry::categories()) names.push_back(c.name);
    if (std::find(names.begin(), names.end(), category) == names.end())
      throw InputError(
          category, "unknown category '" + category + "'; categories: " + join(names) + did_you_mean(category, names),
          "sphlab plugins CATEGORY with one of those");
  }
  if (a.json_output && a.markdown) throw InputError("--json", "--json and --markdown exclude each other", "give one");
  if (a.json_output)
    fmt::print("{}\n", plugins_json(category).dump(2));
  else if (a.markdown)
    fmt::print("{}", plugins_markdown(category));
  else
    fmt::print("{}", plugins_text(category));
  return kExitOk;
}

/// CLI11 adds -h/--help to every command; global flags are on the top level and fall through.
CLI::App* add_command(CLI::App& app, const std::string& name, const std::string& description) {
  CLI::App* command = app.add_subcommand(name, description);
  command->fallthrough();
  command->footer(kExitCodes);
  return command;
}

void add_set_option(CLI::App* command, Arguments& a) {
  command
      ->add_option("--set", a.overrides,
                   "override a scene value by dotted path (VALUE is JSON, else a string), validated like the "
                   "scene; e.g. --set models.viscosity.0.alpha=0.01")
      ->type_name("KEY=VALUE");
}

}  // namespace

int main(int argc, char** argv) {
  bound_openmp_spin_wait(argv);  // first: it may start the program again
  const Communicator& ranks = open_world(argc, argv);
  spdlog::set_pattern("[%H:%M:%S] %^%l%$ %v");
  if (const auto refusals = Registry::instance().take_refusals(); !refusals.empty()) {
    fmt::print(stderr, "internal error: built-in models refused: {}\n", join(refusals, "; "));
    return kExitInternal;
  }
  Arguments a;
  bool verbose = false, quiet = false;
  std::vector<std::string> plugin_libraries;
  CLI::App app("sphlab: composable SPH solver (docs in share/sphlab/docs or the source tree's docs/)", "sphlab");
  app.set_version_flag("--version", std::string("sphlab ") + kVersion);
  app.add_flag("-v,--verbose", verbose, "debug messages: composition, neighbour statistics, per-phase timings");
  app.add_flag("-q,--quiet", quiet, "warnings and errors only")->excludes("--verbose");
  app.add_option("--plugin", plugin_libraries, "load a shared library of models first (also the scene key \"plugins\")")
      ->type_name("LIB");
  app.require_subcommand(1);
  app.footer(kExitCodes);

  CLI::App* run = add_command(app, "run", "run a scene and write its results (and run.log) to its output folder");
  run->add_option("scene", a.scene, "scene file (JSON)");
  run->add_option("--out", a.out, "output folder (default: output.folder of the scene, else results/NAME)");
  add_set_option(run, a);
  run->add_flag("--overwrite", a.overwrite, "allow a non-empty output folder (same-named files are replaced)");
  run->add_option("--threads", a.threads,
                  fmt::format("OpenMP threads (default: OMP_NUM_THREADS, else the cores other processes leave "
                              "idle, at most one per {} fluid particles, followed during the run)",
                              kParticlesPerThread))
      ->check(CLI::PositiveNumber);
  run->add_flag("--no-progress", a.no_progress, "no progress lines");
  run->add_option("--resume", a.resume,
                  "continue the run in DIR from its checkpoint.bin, bit-identical to an uninterrupted run (only "
                  "run.t_end and output.* may be --set)")
      ->type_name("DIR")
      ->excludes("--out");

  CLI::App* check = add_command(app, "check", "validate a scene and print the composed solver and derived values");
  check->add_option("scene", a.scene, "scene file (JSON)")->required();
  add_set_option(check, a);
  check->add_flag("--json", a.json_output, "the composition as JSON");

  CLI::App* plugins = add_command(app, "plugins", "list the models of every (or one) category with their parameters");
  plugins->add_option("category", a.category, "one category, e.g. viscosity");
  plugins->add_flag("--json", a.json_output, "as JSON");
  plugins->add_flag("--markdown", a.markdown, "as Markdown (docs/plugins.md)");

  CLI::App* study = add_command(app, "study", "run a grid of scene variants and tabulate their cost and error");
  study->add_option("study", a.scene, "study file (JSON, docs/studies.md)")->required();
  study->add_option("--out", a.out, "study folder (default results/studies/NAME); rerunning resumes it");
  study->add_flag("--no-plots", a.no_plots, "tables only");

  std::string help_topic;
  CLI::App* help = app.add_subcommand("help", "help for a command: sphlab help COMMAND");
  help->add_option("command", help_topic, "run, check, plugins or study");

  const std::vector<std::string> commands = {"run", "check", "plugins", "study", "help"};
  if (argc < 2) return std::fputs(app.help().c_str(), stderr), kExitBadInput;
  for (int k = 1; k < argc; ++k) {  // the first word that is no option must be a command
    const std::string word = argv[k];
    if (word.starts_with("-")) {
      if (word == "--plugin") ++k;
      continue;
    }
    if (std::find(commands.begin(), commands.end(), word) == commands.end()) {
      fmt::print(stderr, "error at {}: unknown command '{}'{}\n  fix: use run, check, plugins, study or help\n", word,
                 word, did_you_mean(word, commands));
      return kExitBadInput;
    }
    break;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    const std::string arguments = join(std::vector<std::string>(argv + 1, argv + argc), " ");
    fmt::print(stderr, "error in the command line '{}': {}\n  fix: see sphlab --help or sphlab help COMMAND\n",
               arguments, e.what());
    return kExitBadInput;
  }
  spdlog::set_level(verbose ? spdlog::level::debug : quiet ? spdlog::level::warn : spdlog::level::info);
  if (!ranks.is_root()) spdlog::set_level(spdlog::level::err);  // rank 0 speaks for the run
  try {
    if (help->parsed()) {
      if (help_topic.empty()) return std::fputs(app.help().c_str(), stdout), kExitOk;
      for (CLI::App* command : {run, check, plugins, study})
        if (command->get_name() == help_topic) return std::fputs(command->help("sphlab").c_str(), stdout), kExitOk;
      throw InputError("help " + help_topic,
                       "unknown command '" + help_topic + "'" + did_you_mean(help_topic, commands),
                       "sphlab help run|check|plugins|study");
    }
    for (const auto& library : plugin_libraries) load_plugin_library(library, "--plugin");
    if (run->parsed()) return command_run(a);
    if (check->parsed()) return command_check(a);
    if (plugins->parsed()) return command_plugins(a);
    return command_study(a);
  } catch (const InputError& e) {
    // Over several ranks, bad input is found by every rank alike (the scene, the folder).
    if (ranks.is_root())
      for (const auto& issue : e.issues()) fmt::print(stderr, "{}\n", issue.str());
    return kExitBadInput;
  } catch (const std::exception& e) {
    if (!ranks.distributed()) {
      fmt::print(stderr, "internal error: {}\n", e.what());
      return kExitInternal;
    }
    fmt::print(stderr, "internal error on rank {}: {}\n", ranks.rank(), e.what());
    ranks.abort(kExitInternal);  // the other ranks may wait for this one: end them all
  }
}
