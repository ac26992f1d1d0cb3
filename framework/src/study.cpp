#include "sphlab/study.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <sstream>
#include <thread>

#include "sphlab/build_identity.hpp"
#include "sphlab/diagnostics.hpp"
#include "sphlab/output.hpp"
#include "sphlab/scene.hpp"
#include "sphlab/simulation.hpp"
#include "sphlab/version.hpp"

namespace fs = std::filesystem;

namespace sphlab {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A folder name from run labels: letters, digits, '-', '.', others '_'; axes joined by "__".
std::string folder_name(const std::vector<std::string>& labels) {
  std::string name;
  for (const auto& label : labels) {
    if (!name.empty()) name += "__";
    for (char ch : label) name += (std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '.') ? ch : '_';
  }
  return name;
}

void add_overrides(const json& set, const std::string& pointer, std::vector<std::string>& overrides,
                   IssueList& issues) {
  if (set.is_null()) return;
  if (!set.is_object()) {
    issues.add(pointer, "expected an object of dotted scene keys", "give {\"run.t_end\": 1.0, ...}");
    return;
  }
  for (const auto& [key, value] : set.items()) overrides.push_back(key + "=" + value.dump());
}

/// Columns of a CSV file with a header row ('#' lines skipped), by name without the unit
/// ("t [s]" is column "t"); empty if the file is missing.
std::map<std::string, std::vector<double>> read_columns(const fs::path& path) {
  std::map<std::string, std::vector<double>> data;
  std::ifstream in(path);
  if (!in) return data;
  std::string line;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream row(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(row, cell, ',')) cells.push_back(cell);
    if (header.empty()) {
      for (const auto& name : cells) header.push_back(name.substr(0, name.find(" [")));  // "t [s]" -> "t"
      continue;
    }
    for (std::size_t k = 0; k < header.size() && k < cells.size(); ++k) data[header[k]].push_back(std::stod(cells[k]));
  }
  return data;
}

/// Linear interpolation of (xs, ys) at x; NaN outside [xs.front(), xs.back()].
double interpolate(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  if (xs.empty() || x < xs.front() || x > xs.back()) return kNaN;
  const auto it = std::lower_bound(xs.begin(), xs.end(), x);
  const std::size_t k = static_cast<std::size_t>(it - xs.begin());
  if (k == 0) return ys.front();
  const double f = xs[k] > xs[k - 1] ? (x - xs[k - 1]) / (xs[k] - xs[k - 1]) : 0.0;
  return ys[k - 1] + f * (ys[k] - ys[k - 1]);
}

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

/// RMS of Z_run(T - shift) - Z_exp(T) over experimental points in the window.
double front_rms(const std::vector<double>& T, const std::vector<double>& Z, const std::vector<double>& T_exp,
                 const std::vector<double>& Z_exp, const double window[2], double z_wall, double shift) {
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t k = 0; k < T_exp.size(); ++k) {
    if (T_exp[k] < window[0] || T_exp[k] > window[1] || Z_exp[k] >= z_wall) continue;
    const double z = interpolate(T, Z, T_exp[k] - shift);
    if (!std::isfinite(z)) continue;
    sum += (z - Z_exp[k]) * (z - Z_exp[k]);
    ++count;
  }
  return count > 0 ? std::sqrt(sum / static_cast<double>(count)) : kNaN;
}

/// Least-squares slope of ln(y) against t over the rows with t > 0 and y > 0 (NaN with fewer
/// than two): minus the exponential decay rate.
double log_slope(const std::vector<double>& t, const std::vector<double>& y) {
  double n = 0, st = 0, sl = 0, stt = 0, stl = 0;
  for (std::size_t k = 0; k < t.size() && k < y.size(); ++k) {
    if (!(t[k] > 0 && y[k] > 0)) continue;
    const double l = std::log(y[k]);
    n += 1;
    st += t[k];
    sl += l;
    stt += t[k] * t[k];
    stl += t[k] * l;
  }
  const double denominator = n * stt - st * st;
  return n >= 2 && denominator > 0 ? (n * stl - st * sl) / denominator : kNaN;
}

/// Fraction of the signal's energy (mean removed) above `cutoff` Hz, by a direct DFT of the
/// uniformly sampled series.
double high_frequency_fraction(const std::vector<double>& t, const std::vector<double>& x, double cutoff) {
  const std::size_t n = x.size();
  if (n < 8) return kNaN;
  const double dt = (t.back() - t.front()) / static_cast<double>(n - 1);
  double mean = 0;
  for (double v : x) mean += v / static_cast<double>(n);
  double total = 0, high = 0;
  for (std::size_t k = 1; k <= n / 2; ++k) {
    double re = 0, im = 0;
    for (std::size_t m = 0; m < n; ++m) {
      const double phase = 2 * M_PI * static_cast<double>(k * m) / static_cast<double>(n);
      re += (x[m] - mean) * std::cos(phase);
      im -= (x[m] - mean) * std::sin(phase);
    }
    const double power = re * re + im * im;
    total += power;
    if (static_cast<double>(k) / (static_cast<double>(n) * dt) > cutoff) high += power;
  }
  return total > 0 ? high / total : 0.0;
}

}  // namespace

Study load_study(const fs::path& path, const fs::path& output) {
  const json raw = read_json_file(path);
  const std::string where = path.string();
  IssueList issues;
  if (!raw.is_object()) throw InputError(where, "a study is a JSON object", "see docs/studies.md");
  const std::vector<std::string> keys = {"name", "description", "base", "set", "axes", "reference", "metrics", "jobs"};
  for (const auto& [key, value] : raw.items())
    if (std::find(keys.begin(), keys.end(), key) == keys.end())
      issues.add("/" + key, "unknown key '" + key + "'" + did_you_mean(key, keys), "keys: " + join(keys));
  Study study;
  study.name = raw.contains("name") && raw["name"].is_string() ? raw["name"].get<std::string>() : path.stem().string();
  const fs::path folder = path.parent_path();
  if (!raw.contains("base") || !raw["base"].is_string())
    issues.add("/base", "missing the base scene", "give \"base\": \"path/to/scene.json\" (relative to the study)");
  else
    study.base_scene = fs::absolute(folder / raw["base"].get<std::string>());
  std::vector<std::string> common;
  add_overrides(raw.value("set", json()), "/set", common, issues);
  const json& axes = raw.contains("axes") ? raw["axes"] : json();
  std::vector<std::vector<std::pair<std::string, std::vector<std::string>>>> values;
  if (!axes.is_array() || axes.empty()) {
    issues.add("/axes", "expected a non-empty list of axes",
               "give [{\"name\": \"treatment\", \"values\": [{\"label\": \"...\", \"set\": {...}}]}]");
  } else {
    for (std::size_t a = 0; a < axes.size(); ++a) {
      const std::string p = "/axes/" + std::to_string(a);
      const json& axis = axes[a];
      if (!axis.is_object() || !axis.value("name", json()).is_string() || !axis.value("values", json()).is_array() ||
          axis["values"].empty()) {
        issues.add(p, "an axis needs a name and a non-empty list of values", "give {\"name\": ..., \"values\": [...]}");
        continue;
      }
      study.axis_names.push_back(axis["name"]);
      values.emplace_back();
      for (std::size_t v = 0; v < axis["values"].size(); ++v) {
        const json& value = axis["values"][v];
        const std::string pv = p + "/values/" + std::to_string(v);
        if (!value.is_object() || !value.value("label", json()).is_string()) {
          issues.add(pv, "a value needs a label and a set of overrides", "give {\"label\": \"...\", \"set\": {...}}");
          continue;
        }
        std::vector<std::string> overrides;
        add_overrides(value.value("set", json::object()), pv + "/set", overrides, issues);
        for (const auto& other : values.back())
          if (other.first == value["label"])
            issues.add(pv + "/label", "label '" + value["label"].get<std::string>() + "' used twice on this axis",
                       "give each value its own label");
        values.back().emplace_back(value["label"], overrides);
      }
    }
  }
  if (raw.contains("reference")) {
    const json& r = raw["reference"];
    const auto axis = std::find(study.axis_names.begin(), study.axis_names.end(), r.value("axis", std::string()));
    if (!r.is_object() || axis == study.axis_names.end())
      issues.add("/reference/axis", "the reference must name an axis of the study",
                 "give {\"axis\": NAME, \"label\": LABEL} with NAME in " + join(study.axis_names));
    else {
      study.reference_axis = static_cast<int>(axis - study.axis_names.begin());
      study.reference_label = r.value("label", std::string());
      bool found = false;
      for (const auto& v : values[study.reference_axis]) found |= v.first == study.reference_label;
      if (!found)
        issues.add("/reference/label", "no value labelled '" + study.reference_label + "' on that axis",
                   "give the label of the reference value");
    }
  }
  const json metrics = raw.value("metrics", json::object());
  if (!metrics.is_object()) issues.add("/metrics", "expected an object", "give {\"experiment\": \"path.csv\", ...}");
  const json experiment = metrics.is_object() ? metrics.value("experiment", json()) : json();
  if (!experiment.is_null() && !experiment.is_string())
    issues.add("/metrics/experiment", "expected a file path", "give the path relative to the study");
  else if (experiment.is_string())
    study.experiment = fs::absolute(folder / experiment.get<std::string>());
  if (!study.experiment.empty() && !fs::exists(study.experiment))
    issues.add("/metrics/experiment", "no file " + study.experiment.string(), "give the path relative to the study");
  const json window = metrics.is_object() ? metrics.value("front_window", json::array({0.5, 3.0})) : json();
  if (!window.is_array() || window.size() != 2 || !window[0].is_number() || !window[1].is_number() ||
      !(window[0].get<double>() < window[1].get<double>()))
    issues.add("/metrics/front_window", "expected [T_min, T_max] with T_min < T_max", "give e.g. [0.5, 3.0]");
  else
    study.front_window[0] = window[0], study.front_window[1] = window[1];
  const json cutoff = metrics.is_object() ? metrics.value("noise_cutoff_hz", json(10.0)) : json();
  if (!cutoff.is_number() || !(cutoff.get<double>() > 0))
    issues.add("/metrics/noise_cutoff_hz", "expected a frequency > 0", "give e.g. 10");
  else
    study.noise_cutoff_hz = cutoff;
  const json wall = metrics.is_object() ? metrics.value("wall", json("right")) : json();
  if (!wall.is_string())
    issues.add("/metrics/wall", "expected a wall name", "give e.g. \"right\"");
  else
    study.wall = wall;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const json jobs = raw.value("jobs", json(static_cast<int>(cores)));
  if (!jobs.is_number_integer() || jobs.get<int>() < 1)
    issues.add("/jobs", "expected a whole number of runs at a time, at least 1", "give \"jobs\": 2");
  else
    study.jobs = jobs;
  issues.throw_if_any();

  // The grid: every combination of one value per axis.
  std::vector<std::size_t> pick(values.size(), 0);
  while (true) {
    StudyRun run;
    run.overrides = common;
    for (std::size_t a = 0; a < values.size(); ++a) {
      run.labels.push_back(values[a][pick[a]].first);
      for (const auto& o : values[a][pick[a]].second) run.overrides.push_back(o);
    }
    run.folder = output / "runs" / folder_name(run.labels);
    study.runs.push_back(run);
    std::size_t a = 0;
    while (a < values.size() && ++pick[a] == values[a].size()) pick[a++] = 0;
    if (a == values.size()) break;
  }
  // Every run's scene must be valid before anything runs.
  for (auto& run : study.runs) {
    try {
      run.resolved_scene = load_scene(study.base_scene, run.overrides).resolved;
    } catch (const InputError& e) {
      for (const auto& issue : e.issues())
        issues.add("run '" + join(run.labels) + "' " + issue.pointer, issue.message, issue.fix);
    }
  }
  issues.throw_if_any();
  return study;
}

json run_metrics(const fs::path& folder, const Study& study) {
  json m = json::object();
  std::ifstream summary_file(folder / "run_summary.json");
  if (!summary_file) return m;
  const json summary = json::parse(summary_file);
  const json scene = read_json_file(folder / "scene.resolved.json");
  const json derived = read_json_file(folder / "composition.json")["derived"];
  m["fluid_particles"] = derived["fluid_particles"];
  m["verdict"] = summary.value("verdict", json());
  m["stopped_by"] = summary.value("stopped_by", json());
  m["first_breach"] = summary["breaches"].empty() ? json(nullptr) : summary["breaches"][0]["criterion"];
  m["first_breach_time"] = summary["breaches"].empty() ? json(nullptr) : summary["breaches"][0]["time"];
  m["end_time"] = summary["time"];
  m["cpu_time"] = summary.value("cpu_seconds", json());  // the cost: CPU seconds, all threads
  m["particle_steps"] = summary.value("particle_steps", json());
  m["wall_time"] = summary["wall_seconds"];
  m["particle_steps_per_s"] = summary["particle_steps_per_second"];
  m["escaped_particles"] = summary.value("escaped_particles", json());

  const auto front = read_columns(folder / "surge_front.csv");
  if (front.count("T") && !study.experiment.empty()) {
    const auto experiment = read_columns(study.experiment);
    const double a = scene["fluid"][0]["max"][0].get<double>() - scene["fluid"][0]["min"][0].get<double>();
    const double z_wall = (scene["domain"]["max"][0].get<double>() - scene["domain"]["min"][0].get<double>()) / a;
    const auto &T = front.at("T"), &Z = front.at("Z");
    m["front_rms"] =
        number_or_null(front_rms(T, Z, experiment.at("T"), experiment.at("Z"), study.front_window, z_wall, 0));
    double best = kNaN, best_shift = 0;
    for (int k = -100; k <= 100; ++k) {
      const double shift = 0.005 * k;
      const double e = front_rms(T, Z, experiment.at("T"), experiment.at("Z"), study.front_window, z_wall, shift);
      if (std::isfinite(e) && !(e >= best)) {
        best = e;
        best_shift = shift;
      }
    }
    m["front_rms_shifted"] = number_or_null(best);
    m["front_shift"] = std::isfinite(best) ? json(best_shift) : json(nullptr);
  }
  const auto density = read_columns(folder / "mean_density.csv");
  if (density.count("relative_deviation")) {
    double worst = 0;
    for (double v : density.at("relative_deviation")) worst = std::max(worst, std::abs(v));
    m["mean_density_variation"] = worst;
  }
  const auto energy = read_columns(folder / "energy.csv");
  if (energy.count("total") && energy.at("total").front() != 0)
    m["energy_decay"] = 1.0 - energy.at("total").back() / energy.at("total").front();
  const auto force = read_columns(folder / ("wall_force_" + study.wall + ".csv"));
  if (force.count("force")) {
    m["wall_force_peak"] = *std::max_element(force.at("force").begin(), force.at("force").end());
    m["wall_force_noise"] =
        number_or_null(high_frequency_fraction(force.at("t"), force.at("force"), study.noise_cutoff_hz));
  }
  const auto boundary = read_columns(folder / "boundary_force.csv");
  if (boundary.count("fx_N")) {
    const auto& fx = boundary.at("fx_N");
    m["boundary_force_x_peak"] = *std::max_element(fx.begin(), fx.end());
    m["boundary_force_x_noise"] = number_or_null(high_frequency_fraction(boundary.at("t"), fx, study.noise_cutoff_hz));
  }
  const auto tg = read_columns(folder / "taylor_green.csv");
  if (tg.count("l1_error")) {
    m["taylor_green_l1"] = tg.at("l1_error").back();
    m["taylor_green_decay_error"] = tg.at("max_speed").back() / tg.at("exact_max_speed").back() - 1.0;
    if (tg.count("l1_speed_error")) m["taylor_green_l1_speed"] = tg.at("l1_speed_error").back();
    // Kinetic energy decays as exp(-4 nu k^2 t) = (exact max |u|)^2.
    const auto energy = read_columns(folder / "energy.csv");
    if (energy.count("kinetic"))
      m["taylor_green_energy_decay_error"] = number_or_null(log_slope(energy.at("t"), energy.at("kinetic")) /
                                                                (2 * log_slope(tg.at("t"), tg.at("exact_max_speed"))) -
                                                            1.0);
  }
  const auto poiseuille = read_columns(folder / "poiseuille.csv");
  if (poiseuille.count("l1_error")) m["poiseuille_l1"] = poiseuille.at("l1_error").back();
  return m;
}

int run_study(const Study& study, const fs::path& output, const std::string& sphlab_executable) {
  fs::create_directories(output / "runs");
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const int threads = std::max(1, static_cast<int>(cores) / study.jobs);
  // A run is done when it has its summary and was made by this version and build from the
  // same fully resolved scene: a change to the study, to its base scene or to a model's
  // defaults reruns it, and so does a rebuild (its tables would mix builds, and a resumed run
  // would be two builds' run).
  const std::string build = build_identity();
  auto run_record = [&](const StudyRun& run) {
    return json{{"sphlab", kVersion},
                {"build", build},
                {"base", study.base_scene.string()},
                {"overrides", run.overrides},
                {"scene", run.resolved_scene}};
  };
  auto record_text = [&](const StudyRun& run) { return run_record(run).dump(2) + "\n"; };
  auto read = [](const fs::path& path) {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  // Whether `text`, a run's record, differs from this one by the build alone (records from
  // before builds were recorded have none).
  auto only_build_differs = [&](const std::string& text, const StudyRun& run) {
    json recorded = json::parse(text, nullptr, false), mine = run_record(run);
    if (!recorded.is_object()) return false;
    recorded.erase("build");
    mine.erase("build");
    return recorded == mine;
  };
  std::vector<std::size_t> pending;
  std::vector<bool> changed(study.runs.size(), false);
  std::size_t other_build = 0;
  for (std::size_t k = 0; k < study.runs.size(); ++k) {
    const StudyRun& run = study.runs[k];
    if (fs::exists(run.folder)) {
      const std::string recorded = read(run.folder / "study_run.json");
      changed[k] = recorded != record_text(run);
      if (changed[k] && only_build_differs(recorded, run)) ++other_build;
    }
    if (changed[k] || !fs::exists(run.folder / "run_summary.json")) pending.push_back(k);
  }
  spdlog::info("study {}: {} runs, {} done already, {} at a time with {} threads each", study.name, study.runs.size(),
               study.runs.size() - pending.size(), study.jobs, threads);
  if (other_build > 0)
    spdlog::info("{} made by another build of sphlab (this one: {}): run again",
                 other_build == 1 ? std::string("1 run was") : fmt::format("{} runs were", other_build), build);
  std::map<pid_t, std::size_t> running;
  std::vector<int> exit_codes(study.runs.size(), 0);
  std::size_t next = 0, finished = 0;
  const auto study_start = std::chrono::steady_clock::now();
  while (next < pending.size() || !running.empty()) {
    // After SIGINT/SIGTERM no new run starts; the running ones checkpoint (they get the signal too).
    while (next < pending.size() && static_cast<int>(running.size()) < study.jobs && !g_stop_requested) {
      const std::size_t index = pending[next++];
      const StudyRun& run = study.runs[index];
      std::vector<std::string> args = {sphlab_executable, "run"};
      if (changed[index]) fs::remove_all(run.folder);
      const bool resume = fs::exists(run.folder / "checkpoint.bin") && fs::exists(run.folder / "scene.resolved.json") &&
                          fs::exists(run.folder / "study_run.json");
      if (resume) {
        args.insert(args.end(), {"--resume", run.folder.string()});
      } else {
        args.insert(args.end(), {study.base_scene.string(), "--out", run.folder.string(), "--overwrite"});
        for (const auto& o : run.overrides) args.insert(args.end(), {"--set", o});
      }
      args.insert(args.end(), {"--no-progress", "-q", "--threads", std::to_string(threads)});
      spdlog::info("{} {}", resume ? "resuming" : "running", join(run.labels));
      fs::create_directories(run.folder);
      write_file_atomic(run.folder / "study_run.json", record_text(run));
      const std::string log = (run.folder / "sphlab.log").string();
      const pid_t pid = fork();
      if (pid == 0) {
        // The run's warnings go to its own log, not to the study's terminal.
        FILE* out = std::fopen(log.c_str(), "a");
        if (out != nullptr) {
          dup2(fileno(out), STDOUT_FILENO);
          dup2(fileno(out), STDERR_FILENO);
        }
        std::vector<char*> argv;
        for (auto& a : args) argv.push_back(a.data());
        argv.push_back(nullptr);
        execv(sphlab_executable.c_str(), argv.data());
        _exit(127);
      }
      if (pid < 0) throw std::runtime_error("cannot start " + sphlab_executable);
      running[pid] = index;
    }
    if (running.empty()) break;  // interrupted before the next start
    int status = 0;
    const pid_t done = wait(&status);
    if (done < 0) {
      if (errno == EINTR) continue;
      break;
    }
    const std::size_t k = running.at(done);
    running.erase(done);
    exit_codes[k] = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
    ++finished;
    // ETA: the runs left at the rate the study has finished runs so far.
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - study_start).count();
    const double left = static_cast<double>(pending.size() - finished);
    spdlog::info("finished {} (exit code {}{}); {}/{} runs done, ETA {:.0f} s", join(study.runs[k].labels),
                 exit_codes[k], exit_codes[k] == kExitUnstable ? ": stability breach, see its run_summary.json" : "",
                 finished, pending.size(), elapsed * left / static_cast<double>(finished));
  }

  // Tables.
  std::vector<json> rows;
  for (const auto& run : study.runs) {
    json row = {{"labels", run.labels}, {"folder", fs::relative(run.folder, output).string()}};
    row["metrics"] = run_metrics(run.folder, study);
    rows.push_back(row);
  }
  if (study.reference_axis >= 0) {
    for (auto& row : rows) {
      std::vector<std::string> labels = row["labels"];
      labels[study.reference_axis] = study.reference_label;
      const fs::path reference = output / "runs" / folder_name(labels);
      const auto mine = read_columns(output / row["folder"].get<std::string>() / "surge_front.csv");
      const auto theirs = read_columns(reference / "surge_front.csv");
      if (!mine.count("T") || !theirs.count("T")) continue;
      double sum = 0;
      std::size_t count = 0;
      for (std::size_t k = 0; k < mine.at("T").size(); ++k) {
        const double T = mine.at("T")[k];
        if (T < study.front_window[0] || T > study.front_window[1]) continue;
        const double z = interpolate(theirs.at("T"), theirs.at("Z"), T);
        if (!std::isfinite(z)) continue;
        sum += (mine.at("Z")[k] - z) * (mine.at("Z")[k] - z);
        ++count;
      }
      row["metrics"]["front_vs_reference_rms"] =
          count > 0 ? json(std::sqrt(sum / static_cast<double>(count))) : json(nullptr);
    }
  }
  std::vector<std::string> metric_names;
  for (const auto& row : rows)
    for (const auto& [key, value] : row["metrics"].items())
      if (std::find(metric_names.begin(), metric_names.end(), key) == metric_names.end()) metric_names.push_back(key);
  std::string csv, md;
  for (const auto& axis : study.axis_names) csv += axis + ",";
  csv += "folder," + join(metric_names, ",") + "\n";
  md = "| " + join(study.axis_names, " | ") + " | " + join(metric_names, " | ") + " |\n|";
  for (std::size_t k = 0; k < study.axis_names.size() + metric_names.size(); ++k) md += "---|";
  md += "\n";
  auto cell = [](const json& v) {
    if (v.is_null()) return std::string("-");
    if (v.is_number_float()) return fmt::format("{:.4g}", v.get<double>());
    if (v.is_string()) return v.get<std::string>();
    return v.dump();
  };
  for (const auto& row : rows) {
    std::vector<std::string> cells;
    for (const auto& label : row["labels"]) cells.push_back(label);
    md += "| " + join(cells, " | ");
    for (auto& c : cells) c = "\"" + c + "\"";
    csv += join(cells, ",") + "," + row["folder"].get<std::string>();
    for (const auto& name : metric_names) {
      const json v = row["metrics"].value(name, json());
      csv += "," + (v.is_null() ? std::string() : v.is_string() ? v.get<std::string>() : v.dump());
      md += " | " + cell(v);
    }
    csv += "\n";
    md += " |\n";
  }
  write_file_atomic(output / "results.csv", csv);
  write_file_atomic(output / "results.md", md);
  write_file_atomic(output / "results.json", json{{"study", study.name},
                                                  {"build", build},
                                                  {"axes", study.axis_names},
                                                  {"experiment", study.experiment.string()},
                                                  {"runs", rows}}
                                                     .dump(2) +
                                                 "\n");
  int failures = 0;
  for (std::size_t k = 0; k < study.runs.size(); ++k)
    if (exit_codes[k] != 0 && exit_codes[k] != kExitUnstable) {
      spdlog::error("run {} failed with exit code {}", join(study.runs[k].labels), exit_codes[k]);
      ++failures;
    }
  return failures;
}

}  // namespace sphlab
