// The sphlab command end to end: exit codes, messages, output folder rules, reproducibility.
#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>

#include "helpers.hpp"
#include "sphlab/output.hpp"
#include "sphlab/plugin_docs.hpp"
#include "sphlab/version.hpp"

using namespace sphlab;
namespace fs = std::filesystem;

namespace {

json observed_scene() {
  json scene = test::small_scene();
  scene["run"]["t_end"] = 0.02;
  scene["output"] = {{"interval", 0.01}, {"formats", {"vtu", "csv"}}};
  scene["models"]["trackers"] = {{{"type", "free_surface"}}};
  scene["models"]["observers"] = {
      "energy", "mean_density", "surge_front", "snapshots", {{"type", "wall_pressure_integral"}, {"wall", "left"}}};
  return scene;
}

}  // namespace

TEST_CASE("version and help and unknown commands") {
  CHECK(test::run_sphlab("--version").output == std::string("sphlab ") + kVersion + "\n");
  CHECK(test::run_sphlab("-v --version").exit_code == 0);  // global flags go anywhere
  for (const char* command :
       {"--help", "run --help", "check --help", "plugins --help", "study --help", "help run", "help", "run -h"}) {
    const auto r = test::run_sphlab(command);
    INFO(command);
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.output, Catch::Contains("Usage: sphlab"));
    CHECK_THAT(r.output, Catch::Contains("exit codes: 0 done; 1 internal error"));
  }
  CHECK_THAT(test::run_sphlab("help run").output, Catch::Contains("--resume"));
  CHECK_THAT(test::run_sphlab("help run").output, Catch::Contains("Usage: sphlab run"));
  const auto r = test::run_sphlab("rnu scene.json");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("rnu"));
  CHECK(test::run_sphlab("").exit_code == 2);
  CHECK(test::run_sphlab("help rnu").exit_code == 2);
}

TEST_CASE("the command line refuses unknown options and bad values, and takes global flags anywhere") {
  for (const char* line :
       {"plugins --bogus", "run --bogus x.json", "check", "run --threads 0 x.json", "run --threads two x.json",
        "plugins viscosity --json --markdown", "-q -v plugins", "run a.json b.json"}) {
    INFO(line);
    const auto r = test::run_sphlab(line);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Catch::Contains("error"));
  }
  const auto quiet_first = test::run_sphlab("-q plugins kernel");
  CHECK(quiet_first.exit_code == 0);
  CHECK_THAT(quiet_first.output, Catch::Contains("cubic_spline"));
  CHECK(test::run_sphlab("plugins kernel -q").output == quiet_first.output);
}

TEST_CASE("sphlab-bench refuses unknown options before running anything") {
  const std::string bench = (fs::path(SPHLAB_BINARY).parent_path() / "sphlab-bench").string();
  CHECK(test::run_command(bench + " --bogus").exit_code == 2);
  CHECK(test::run_command(bench + " case --particles 10").exit_code == 2);
  CHECK(test::run_command(bench + " --version").output == std::string("sphlab-bench ") + kVersion + "\n");
  CHECK_THAT(test::run_command(bench + " --help").output, Catch::Contains("--quick"));
}

TEST_CASE("the bench's hand-fused and pairs-once rates are the composed sweep's to round-off") {
  // sphlab-bench compares the composed sweep with two hand-written evaluations of the same
  // scheme (docs/benchmarks.md); a speed figure of a loop that computes something else would
  // mean nothing. The rates are summed in other orders: round-off only. (The hand-fused one
  // is 2D only.)
  const std::string bench = (fs::path(SPHLAB_BINARY).parent_path() / "sphlab-bench").string();
  for (int dimension : {2, 3}) {
    INFO("dimension " << dimension);
    const auto r = test::run_command(bench + " case --particles 500 --reps 1 --threads 1 --dimension " +
                                     std::to_string(dimension));
    REQUIRE(r.exit_code == 0);
    const json result = json::parse(r.output.substr(r.output.rfind('{')));
    if (dimension == 2) {
      CHECK(result["fused_relative_difference"].get<double>() >= 0);
      CHECK(result["fused_relative_difference"].get<double>() < 1e-12);
    }
    CHECK(result["pairs_once_relative_difference"].get<double>() >= 0);
    CHECK(result["pairs_once_relative_difference"].get<double>() < 1e-12);
  }
}

TEST_CASE("the version has one source: CITATION.cff says the version the program reports") {
  CHECK_THAT(test::read_text(fs::path(SPHLAB_SOURCE_DIR) / "CITATION.cff"),
             Catch::Contains(std::string("\nversion: ") + kVersion + "\n"));
  CHECK(fs::exists(fs::path(SPHLAB_SOURCE_DIR) / "LICENSE"));
}

TEST_CASE("a run writes run.log with the debug messages, -v shows them and the console stays short without") {
  json scene = test::small_scene();
  scene["run"]["t_end"] = 0.01;
  scene["output"] = {{"interval", 0.005}};
  const fs::path file = test::write_scene("logged", scene);
  const fs::path out = test::fresh_folder("logged_out");
  const auto plain = test::run_sphlab("run " + file.string() + " --out " + out.string());
  REQUIRE(plain.exit_code == 0);
  const std::string log = test::read_text(out / "run.log");
  for (const char* line : {"composition: /models/kernel = cubic_spline", "neighbours per fluid particle: min",
                           "ms per step: pair sweep", "completed: 0 fluid particles lost, exit code 0"}) {
    INFO(line);
    CHECK_THAT(log, Catch::Contains(line));
  }
  CHECK_THAT(plain.output, !Catch::Contains("composition:"));
  const auto verbose = test::run_sphlab("-v run " + file.string() + " --out " + out.string() + " --overwrite");
  CHECK_THAT(verbose.output, Catch::Contains("composition: /models/kernel = cubic_spline"));
  CHECK_THAT(verbose.output, Catch::Contains("ms per step"));
}

TEST_CASE("a run warns of a neighbour grid with many more cells than particles") {
  json scene = test::small_scene();  // 100 particles; 22 x 22 cells of one support radius over its 1 m x 1 m domain
  scene["run"]["t_end"] = 0.001;
  scene["output"] = {{"interval", 0.001}};
  const auto run = [&](const std::string& name) {
    const auto result = test::run_sphlab("run " + test::write_scene(name, scene).string() + " --out " +
                                         test::fresh_folder(name + "_out").string());
    REQUIRE(result.exit_code == 0);
    return result.output;
  };
  CHECK_THAT(run("compact_grid"), !Catch::Contains("neighbour grid has"));
  scene["domain"]["max"] = {10, 10};  // about 38 000 cells, 380 per particle
  const std::string sparse = run("sparse_grid");
  CHECK_THAT(sparse, Catch::Contains("neighbour grid has 3.8e+04 cells for 100 particles (380 per"));
  CHECK_THAT(sparse, !Catch::Contains("larger cells"));  // its cells are of one support radius already
  scene["run"]["cell_size"] = "support/2";
  CHECK_THAT(run("sparse_half_cells"), Catch::Contains("(1513 per particle)") && Catch::Contains("larger cells"));
}

TEST_CASE("a scene that names no observers records energy, mean density and snapshots") {
  json scene = test::small_scene();
  scene["models"].erase("observers");
  scene["run"]["t_end"] = 0.02;
  scene["output"] = {{"interval", 0.01}};
  const fs::path out = test::fresh_folder("default_observers");
  REQUIRE(test::run_sphlab("run " + test::write_scene("bare", scene).string() + " --out " + out.string() + " -q")
              .exit_code == 0);
  for (const char* file : {"energy.csv", "mean_density.csv", "particles.pvd", "particles/frame_000002.vtu"}) {
    INFO(file);
    CHECK(fs::exists(out / file));
  }
  const VtuData frame = parse_vtu(test::read_text(out / "particles/frame_000002.vtu"));
  for (const char* array : {"velocity", "acceleration", "rho", "p", "mass", "id", "kind"})
    CHECK_NOTHROW(frame.at(array));
  CHECK_THROWS(frame.at("drho"));  // scratch fields only on request
  scene["models"]["observers"] = json::array({{{"type", "snapshots"}, {"fields", {"rho", "nonsense"}}}});
  const auto bad = test::run_sphlab("run " + test::write_scene("bad_fields", scene).string() + " --out " +
                                    out.string() + " --overwrite -q");
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.output, Catch::Contains("error at /models/observers/0/fields"));
  CHECK_THAT(bad.output, Catch::Contains("'nonsense'"));
}

TEST_CASE("sphlab plugins --json lists every model with its parameter specs") {
  const auto r = test::run_sphlab("plugins --json");
  REQUIRE(r.exit_code == 0);
  const json listing = json::parse(r.output);
  std::size_t models = 0;
  for (const auto& category : listing) models += category["models"].size();
  CHECK(models == Registry::instance().all().size());
  json viscosity, monaghan;
  for (const auto& category : listing)
    if (category["category"] == "viscosity") viscosity = category;
  REQUIRE(viscosity.is_object());
  for (const auto& model : viscosity["models"])
    if (model["name"] == "monaghan_artificial") monaghan = model;
  REQUIRE(monaghan.is_object());
  const json& alpha = monaghan["params"][0];
  CHECK(alpha["name"] == "alpha");
  CHECK(alpha["default"] == 0.06);
  CHECK(alpha["min"] == 0.0);
  CHECK(alpha.contains("doc"));
  CHECK(test::run_sphlab("plugins viscosty").exit_code == 2);
}

TEST_CASE("docs/plugins.md is in step with the registry (regenerate: sphlab plugins --markdown)") {
  CHECK(test::read_text(fs::path(SPHLAB_SOURCE_DIR) / "docs" / "plugins.md") == plugins_markdown());
}

TEST_CASE("sphlab check prints the composition and a bad scene exits 2 naming every pointer") {
  const fs::path good = test::write_scene("good", test::small_scene());
  const auto ok = test::run_sphlab("check " + good.string());
  CHECK(ok.exit_code == 0);
  CHECK_THAT(ok.output, Catch::Contains("monaghan_artificial (alpha=0.06, beta=0.0, corrected_gradient=false)"));
  CHECK_THAT(ok.output, Catch::Contains("smoothing_length_h"));
  const auto bad =
      test::run_sphlab("check " + good.string() + " --set models.viscosity.0.alpha=-1 --set run.t_end=abc");
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.output, Catch::Contains("error at /models/viscosity/0/alpha"));
  CHECK_THAT(bad.output, Catch::Contains("error at /run/t_end: expected number, got string"));
  const auto missing = test::run_sphlab("check /nonexistent/scene.json");
  CHECK(missing.exit_code == 2);
  CHECK_THAT(missing.output, Catch::Contains("does not exist"));
  const fs::path malformed = test::fresh_folder("malformed.json");
  test::write_text(malformed, "{\"dimension\": 2,,}");
  const auto parse = test::run_sphlab("check " + malformed.string());
  CHECK(parse.exit_code == 2);
  CHECK_THAT(parse.output, Catch::Contains("line 1, column 17"));
}

TEST_CASE("sphlab run writes results and refuses a non-empty folder unless overwriting and keeps other files") {
  const fs::path scene = test::write_scene("observed", observed_scene());
  const fs::path out = test::fresh_folder("run_out");
  const auto r = test::run_sphlab("run " + scene.string() + " --out " + out.string() + " -q");
  REQUIRE(r.exit_code == 0);
  for (const char* file : {"scene.resolved.json", "composition.json", "run_summary.json", "energy.csv",
                           "mean_density.csv", "surge_front.csv", "wall_force_left.csv", "particles.pvd",
                           "particles/frame_000000.vtu", "particles/frame_000002.csv", "particles/frames.csv"}) {
    INFO(file);
    CHECK(fs::exists(out / file));
  }
  CHECK(test::read_text(out / "particles/frames.csv").rfind("frame,t [s],file\n0,0,frame_000000.csv\n", 0) == 0);
  const std::string header = test::read_text(out / "particles/frame_000001.csv").substr(0, 40);
  CHECK(header.rfind("x [m],y [m],", 0) == 0);
  // Every CSV column says its unit: "name [unit]", a unit suffix (fx_N), or it is a count or a name.
  for (const auto& entry : fs::recursive_directory_iterator(out)) {
    if (entry.path().extension() != ".csv") continue;
    std::istringstream header_row(test::read_text(entry.path()).substr(0, test::read_text(entry.path()).find('\n')));
    for (std::string column; std::getline(header_row, column, ',');) {
      INFO(entry.path().string() + ": " + column);
      const bool unit = column.find(" [") != std::string::npos && column.back() == ']';
      const bool count = column == "frame" || column == "file" || column == "step" || column.starts_with("removed");
      CHECK((unit || count));
    }
  }
  CHECK_THAT(test::read_text(out / "particles.pvd"), Catch::Contains("particles/frame_000002.vtu"));
  const VtuData frame = parse_vtu(test::read_text(out / "particles/frame_000002.vtu"));
  CHECK(frame.points.size() == 3 * 100);
  CHECK(frame.array("free_surface").size() == 100);

  test::write_text(out / "my_notes.txt", "keep me");
  const auto refused = test::run_sphlab("run " + scene.string() + " --out " + out.string() + " -q");
  CHECK(refused.exit_code == 2);
  CHECK_THAT(refused.output, Catch::Contains("not empty"));
  const auto again = test::run_sphlab("run " + scene.string() + " --out " + out.string() + " --overwrite -q");
  CHECK(again.exit_code == 0);
  CHECK(test::read_text(out / "my_notes.txt") == "keep me");
}

TEST_CASE("a bad run writes nothing and leaves earlier output intact") {
  const fs::path scene = test::write_scene("observed2", observed_scene());
  const fs::path out = test::fresh_folder("bad_run");
  const auto r = test::run_sphlab("run " + scene.string() + " --out " + out.string() + " --set run.time_step.dt=1 -q");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("error at /run/time_step/dt"));
  CHECK_FALSE(fs::exists(out));
  const auto unknown =
      test::run_sphlab("run " + scene.string() + " --out " + out.string() + " --set models.viscosity.7.alpha=1");
  CHECK(unknown.exit_code == 2);
  CHECK_THAT(unknown.output, Catch::Contains("--set models.viscosity.7.alpha=1"));
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("scene.resolved.json repeats the run exactly") {
  const fs::path scene = test::write_scene("repeat", observed_scene());
  const fs::path first = test::fresh_folder("repeat_a"), second = test::fresh_folder("repeat_b");
  REQUIRE(
      test::run_sphlab("run " + scene.string() + " --out " + first.string() + " --set models.viscosity.0.alpha=0.1 -q")
          .exit_code == 0);
  REQUIRE(test::run_sphlab("run " + (first / "scene.resolved.json").string() + " --out " + second.string() + " -q")
              .exit_code == 0);
  CHECK(test::read_text(first / "scene.resolved.json") == test::read_text(second / "scene.resolved.json"));
  CHECK(json::parse(test::read_text(first / "scene.resolved.json"))["models"]["viscosity"][0]["alpha"] == 0.1);
  CHECK(test::read_text(first / "energy.csv") == test::read_text(second / "energy.csv"));
  CHECK(test::read_text(first / "particles/frame_000002.csv") ==
        test::read_text(second / "particles/frame_000002.csv"));
}

TEST_CASE("results are bit-identical for 1 and 2 threads", "[threads]") {
  const fs::path scene = test::write_scene("threads", observed_scene());
  const fs::path one = test::fresh_folder("threads_1"), two = test::fresh_folder("threads_2");
  REQUIRE(test::run_sphlab("run " + scene.string() + " --out " + one.string() + " --threads 1 -q").exit_code == 0);
  REQUIRE(test::run_sphlab("run " + scene.string() + " --out " + two.string() + " --threads 2 -q").exit_code == 0);
  CHECK(test::read_text(one / "particles/frame_000002.csv") == test::read_text(two / "particles/frame_000002.csv"));
  CHECK(test::read_text(one / "energy.csv") == test::read_text(two / "energy.csv"));
}

TEST_CASE("run --resume continues bit-identically to the uninterrupted run") {
  json scene = observed_scene();
  scene["run"]["t_end"] = 0.03;
  scene["output"]["checkpoint_every"] = 0.01;
  const fs::path path = test::write_scene("resume", scene);
  const fs::path whole = test::fresh_folder("resume_whole"), parts = test::fresh_folder("resume_parts");
  REQUIRE(test::run_sphlab("run " + path.string() + " --out " + whole.string() + " -q").exit_code == 0);
  CHECK(json::parse(test::read_text(whole / "run_summary.json"))["verdict"] == "completed");
  REQUIRE(
      test::run_sphlab("run " + path.string() + " --out " + parts.string() + " --set run.t_end=0.015 -q").exit_code ==
      0);
  CHECK(fs::exists(parts / "checkpoint.bin"));
  const auto resumed = test::run_sphlab("run --resume " + parts.string() + " --set run.t_end=0.03 -q");
  REQUIRE(resumed.exit_code == 0);
  for (const char* file : {"energy.csv", "mean_density.csv", "surge_front.csv", "wall_force_left.csv",
                           "particles/frames.csv", "particles/frame_000003.csv", "particles.pvd"}) {
    INFO(file);
    CHECK(test::read_text(whole / file) == test::read_text(parts / file));
  }
  const auto no_checkpoint = test::run_sphlab("run --resume " + test::fresh_folder("nothing").string());
  CHECK(no_checkpoint.exit_code == 2);
  // A checkpoint that does not match the scene is refused before any file is touched.
  const std::string energy_before = test::read_text(parts / "energy.csv");
  const auto mismatch = test::run_sphlab("run --resume " + parts.string() + " --set 'models.observers=[\"energy\"]'");
  CHECK(mismatch.exit_code == 2);
  CHECK_THAT(mismatch.output, Catch::Contains("/models/observers"));
  CHECK(test::read_text(parts / "energy.csv") == energy_before);
  // Physics may not change on resume either: the state so far used the old values.
  const std::string resolved_before = test::read_text(parts / "scene.resolved.json");
  const auto physics = test::run_sphlab("run --resume " + parts.string() + " --set models.viscosity.0.alpha=0.5");
  CHECK(physics.exit_code == 2);
  CHECK_THAT(physics.output, Catch::Contains("/models/viscosity/0/alpha"));
  CHECK(test::read_text(parts / "scene.resolved.json") == resolved_before);
  // A checkpoint that does not match the scene it is resumed with (edited by hand) is refused.
  json edited = json::parse(resolved_before);
  edited["models"]["observers"] = {"energy"};
  test::write_text(parts / "scene.resolved.json", edited.dump(2));
  const auto edited_run = test::run_sphlab("run --resume " + parts.string());
  CHECK(edited_run.exit_code == 2);
  CHECK_THAT(edited_run.output, Catch::Contains("checkpoint does not match"));
  CHECK(test::read_text(parts / "energy.csv") == energy_before);
}

TEST_CASE("a checkpoint of another build resumes with a warning, and the summary names both builds") {
  json scene = observed_scene();
  scene["run"]["t_end"] = 0.02;
  scene["output"]["checkpoint_every"] = 0.01;
  const fs::path path = test::write_scene("resume_build", scene);
  const fs::path out = test::fresh_folder("resume_build");
  REQUIRE(test::run_sphlab("run " + path.string() + " --out " + out.string() + " --set run.t_end=0.01 -q").exit_code ==
          0);
  const json composition = json::parse(test::read_text(out / "composition.json"));
  const std::string this_build = composition["build"];
  CHECK(json::parse(test::read_text(out / "run_summary.json"))["builds"] == json::array({this_build}));
  // The same build resumes without a word.
  const auto same = test::run_sphlab("run --resume " + out.string() + " --set run.t_end=0.015");
  REQUIRE(same.exit_code == 0);
  CHECK_THAT(same.output, !Catch::Contains("another build"));
  // The checkpoint as another build would have written it: only its header's builds differ.
  const std::string checkpoint = test::read_text(out / "checkpoint.bin");
  const std::size_t line_end = checkpoint.find('\n');
  json header = json::parse(checkpoint.substr(0, line_end));
  REQUIRE(header["builds"] == json::array({this_build}));
  header["builds"] = {"0123456789abcdef"};
  std::ofstream(out / "checkpoint.bin", std::ios::binary) << header.dump() << checkpoint.substr(line_end);
  const auto other = test::run_sphlab("run --resume " + out.string() + " --set run.t_end=0.02");
  REQUIRE(other.exit_code == 0);
  CHECK_THAT(other.output, Catch::Contains("begun by another build of sphlab (0123456789abcdef)"));
  CHECK(json::parse(test::read_text(out / "run_summary.json"))["builds"] ==
        json::array({"0123456789abcdef", this_build}));
}

TEST_CASE("SIGINT finishes the step and writes a checkpoint and the resumed run matches") {
  json scene = observed_scene();
  scene["run"]["t_end"] = 2.5;  // a few seconds of wall time
  scene["run"]["monitor"] = {{"action", "record"}};
  scene["output"] = {{"interval", 0.5}, {"formats", {"csv"}}};
  const fs::path path = test::write_scene("sigint", scene);
  const fs::path cut = test::fresh_folder("sigint_cut"), whole = test::fresh_folder("sigint_whole");
  const auto interrupted = test::run_sphlab("run " + path.string() + " --out " + cut.string() +
                                            " -q & pid=$!; sleep 0.5; kill -INT $pid; wait $pid");
  REQUIRE(interrupted.exit_code == 4);
  REQUIRE(fs::exists(cut / "checkpoint.bin"));
  CHECK(test::read_text(cut / "energy.csv").rfind("t [s],kinetic [J/m],potential [J/m],total [J/m]\n", 0) == 0);
  // Record mode: the small block leaks through the ghost walls' bottom corner (known defect of
  // ghost walls), so both runs complete with breaches recorded: exit code 3.
  REQUIRE(test::run_sphlab("run --resume " + cut.string() + " -q").exit_code == 3);
  REQUIRE(test::run_sphlab("run " + path.string() + " --out " + whole.string() + " -q").exit_code == 3);
  CHECK(test::read_text(cut / "energy.csv") == test::read_text(whole / "energy.csv"));
  CHECK(test::read_text(cut / "particles/frame_000008.csv") == test::read_text(whole / "particles/frame_000008.csv"));
}

TEST_CASE("a stability breach stops the run with exit code 3 and writes the last good state") {
  json scene = observed_scene();
  scene["run"]["monitor"] = {{"density_band", 1e-7}};  // breached by the first step's compression
  const fs::path out = test::fresh_folder("breach");
  const auto r = test::run_sphlab("run " + test::write_scene("breach", scene).string() + " --out " + out.string());
  CHECK(r.exit_code == 3);
  CHECK_THAT(r.output, Catch::Contains("stability: density at t = 0.00010 s (step 1)"));
  const json summary = json::parse(test::read_text(out / "run_summary.json"));
  CHECK(summary["stopped"] == true);
  CHECK(summary["breaches"][0]["criterion"] == "density");
  CHECK(summary["breaches"][0]["step"] == 1);
  CHECK(summary["time"] == 0.0);  // rolled back to the last good state
  // The last good state is t = 0, written once (never two rows for one state).
  CHECK(test::read_text(out / "particles/frames.csv") == "frame,t [s],file\n0,0,frame_000000.csv\n");
  const std::string energy = test::read_text(out / "energy.csv");
  CHECK(energy.find("\n0,", energy.find('\n') + 1) == std::string::npos);  // one row at t = 0, not two
}
