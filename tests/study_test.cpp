// sphlab study: validation of study files, the run grid, resuming, and the metrics.
#include "sphlab/study.hpp"

#include <catch2/catch.hpp>
#include <fstream>

#include "helpers.hpp"

using namespace sphlab;
namespace fs = std::filesystem;

namespace {

/// A two-by-two study of the small scene (0.02 s each), with a front experiment file.
json small_study(const fs::path& base, const fs::path& experiment) {
  return {{"name", "small"},
          {"base", base.string()},
          {"set", {{"run.t_end", 0.02}, {"models.observers", {"mean_density", "energy", "surge_front"}}}},
          {"axes",
           {{{"name", "viscosity"},
             {"values",
              {{{"label", "alpha 0.06"}, {"set", json::object()}},
               {{"label", "alpha 0.3"}, {"set", {{"models.viscosity.0.alpha", 0.3}}}}}}},
            {{"name", "kernel"},
             {"values",
              {{{"label", "cubic"}, {"set", json::object()}},
               {{"label", "wendland"}, {"set", {{"models.kernel", "wendland_c2"}}}}}}}}},
          {"reference", {{"axis", "kernel"}, {"label", "cubic"}}},
          {"metrics", {{"experiment", experiment.string()}, {"front_window", {0.0, 1.0}}}},
          {"jobs", 2}};
}

std::vector<InputIssue> study_issues(const json& study) {
  const fs::path path = test::write_scene("bad_study", study);
  try {
    load_study(path, test::fresh_folder("bad_study_out"));
  } catch (const InputError& e) {
    return e.issues();
  }
  return {};
}

bool has_issue(const std::vector<InputIssue>& issues, const std::string& pointer, const std::string& gist) {
  for (const auto& issue : issues)
    if (issue.pointer.find(pointer) != std::string::npos && issue.message.find(gist) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST_CASE("a study runs every combination of its axes, tabulates them and skips finished runs") {
  const fs::path base = test::write_scene("study_base", test::small_scene());
  const fs::path experiment = test::scratch_root() / "front.csv";
  test::write_text(experiment, "# test data\nT,Z\n0,1\n0.05,1.001\n0.1,1.003\n");
  const fs::path file = test::write_scene("study", small_study(base, experiment));
  const fs::path out = test::fresh_folder("study_out");
  const auto first = test::run_sphlab("study " + file.string() + " --out " + out.string() + " --no-plots");
  INFO(first.output);
  REQUIRE(first.exit_code == 0);
  const std::string csv = test::read_text(out / "results.csv");
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 5);  // header + 2 x 2 runs
  CHECK_THAT(csv, Catch::Contains("\"alpha 0.3\",\"wendland\""));
  const json results = json::parse(test::read_text(out / "results.json"));
  REQUIRE(results["runs"].size() == 4);
  for (const auto& run : results["runs"]) {
    const json& m = run["metrics"];
    CHECK(m["fluid_particles"] == 100);
    CHECK(m["end_time"].get<double>() == Approx(0.02));
    CHECK(m["wall_time"].get<double>() > 0);
    CHECK(m["cpu_time"].get<double>() > 0);  // the cost the Pareto plot uses
    CHECK(m["particle_steps"].get<double>() == Approx(100.0 * 200));  // 100 particles, 200 steps of 1e-4 s
    CHECK(m["front_rms"].is_number());
    CHECK(m["mean_density_variation"].get<double>() >= 0);
    CHECK(m["front_vs_reference_rms"].is_number());
  }
  // The reference run of each row is the cubic-kernel run: its own difference is zero.
  CHECK(results["runs"][0]["metrics"]["front_vs_reference_rms"] == 0.0);
  // The runs' scenes carry the overrides.
  const json resolved = json::parse(test::read_text(out / "runs" / "alpha_0.3__wendland" / "scene.resolved.json"));
  CHECK(resolved["models"]["kernel"]["type"] == "wendland_c2");
  CHECK(resolved["models"]["viscosity"][0]["alpha"] == 0.3);
  // Again: nothing reruns (the summaries are kept byte for byte), the tables are rewritten.
  const std::string summary = test::read_text(out / "runs" / "alpha_0.3__wendland" / "run_summary.json");
  const auto second = test::run_sphlab("study " + file.string() + " --out " + out.string() + " --no-plots");
  CHECK(second.exit_code == 0);
  CHECK_THAT(second.output, Catch::Contains("4 done already"));
  CHECK(test::read_text(out / "runs" / "alpha_0.3__wendland" / "run_summary.json") == summary);
  // A run another build made (its record says so) runs again, and only that one: a table
  // must not mix builds.
  const fs::path record = out / "runs" / "alpha_0.3__wendland" / "study_run.json";
  json recorded = json::parse(test::read_text(record));
  CHECK(recorded["build"] == results["build"]);
  recorded["build"] = "0123456789abcdef";
  test::write_text(record, recorded.dump(2) + "\n");
  const auto rebuilt = test::run_sphlab("study " + file.string() + " --out " + out.string() + " --no-plots");
  CHECK(rebuilt.exit_code == 0);
  CHECK_THAT(rebuilt.output, Catch::Contains("3 done already"));
  CHECK_THAT(rebuilt.output, Catch::Contains("1 run was made by another build"));
  CHECK(json::parse(test::read_text(record))["build"] == results["build"]);
  // A change to the base scene alone (not to the study) reruns every run it reaches.
  json changed = test::small_scene();
  changed["material"] = {{"rho0", 1010.0}};
  test::write_scene("study_base", changed);
  const auto third = test::run_sphlab("study " + file.string() + " --out " + out.string() + " --no-plots");
  CHECK(third.exit_code == 0);
  CHECK_THAT(third.output, Catch::Contains("0 done already"));
  const json rerun = json::parse(test::read_text(out / "runs" / "alpha_0.3__wendland" / "scene.resolved.json"));
  CHECK(rerun["material"]["rho0"] == 1010.0);
}

TEST_CASE("bad studies are refused with the JSON pointer of the problem, before anything runs") {
  const fs::path base = test::write_scene("study_base_bad", test::small_scene());
  const fs::path experiment = test::scratch_root() / "front_bad.csv";
  test::write_text(experiment, "T,Z\n0,1\n");
  const json good = small_study(base, experiment);
  {
    json s = good;
    s["axis"] = s["axes"];
    CHECK(has_issue(study_issues(s), "/axis", "did you mean 'axes'"));
  }
  {
    json s = good;
    s.erase("base");
    CHECK(has_issue(study_issues(s), "/base", "missing the base scene"));
  }
  {
    json s = good;
    s["axes"][0]["values"][1]["set"] = {{"models.viscosity.0.alpha", -1}};
    CHECK(has_issue(study_issues(s), "/models/viscosity/0/alpha", "out of range"));
  }
  {
    json s = good;
    s["axes"][1]["values"][1]["label"] = "cubic";
    CHECK(has_issue(study_issues(s), "/axes/1/values/1/label", "used twice"));
  }
  {
    json s = good;
    s["reference"] = {{"axis", "kernel"}, {"label", "quartic"}};
    CHECK(has_issue(study_issues(s), "/reference/label", "no value labelled 'quartic'"));
  }
  {
    json s = good;
    s["metrics"]["experiment"] = "no/such/file.csv";
    CHECK(has_issue(study_issues(s), "/metrics/experiment", "no file"));
  }
  {
    json s = good;
    s["metrics"]["front_window"] = {3.0, 0.5};
    CHECK(has_issue(study_issues(s), "/metrics/front_window", "T_min < T_max"));
  }
  {
    json s = good;
    s["jobs"] = "two";
    CHECK(has_issue(study_issues(s), "/jobs", "whole number"));
  }
  const fs::path out = test::fresh_folder("study_refused");
  json s = good;
  s["axes"][0]["values"][0]["set"] = {{"models.kernel", "cubic_splin"}};
  const auto r = test::run_sphlab("study " + test::write_scene("refused", s).string() + " --out " + out.string());
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("did you mean 'cubic_spline'"));
  CHECK_FALSE(fs::exists(out / "runs"));
}
