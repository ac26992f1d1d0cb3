// Bad input end to end: each case runs the sphlab command and asserts the exact exit code and
// the JSON pointer (or file position, option) its message names. Nothing is written.
#include <catch2/catch.hpp>
#include <functional>

#include "helpers.hpp"

using namespace sphlab;
namespace fs = std::filesystem;

namespace {

struct BadInput {
  const char* what;
  std::string arguments;  ///< after "sphlab"
  int exit_code;
  const char* named;  ///< the pointer, position or option the message must name
};

std::string valid_scene_path() {
  static const fs::path path = test::write_scene("bad_input_valid", test::small_scene());
  return path.string();
}

std::string scene_with(const std::string& name, const std::function<void(json&)>& mutate) {
  json scene = test::small_scene();
  mutate(scene);
  return test::write_scene("bad_input_" + name, scene).string();
}

std::string text_file(const std::string& name, const std::string& text) {
  const fs::path path = test::fresh_folder(name + ".json");
  test::write_text(path, text);
  return path.string();
}

}  // namespace

TEST_CASE("bad input table: exit codes and the path each message names") {
  const fs::path out = test::fresh_folder("bad_input_out");
  const fs::path existing = test::fresh_folder("bad_input_existing");
  fs::create_directories(existing);
  test::write_text(existing / "results.csv", "keep");
  const std::string run = "run " + valid_scene_path() + " --out " + out.string();
  const std::vector<BadInput> cases = {
      {"no command", "", 2, "Usage: sphlab"},
      {"unknown command", "simulate x.json", 2, "unknown command 'simulate'"},
      {"unknown option", run + " --fast", 2, "--fast"},
      {"missing option value", run + " --set", 2, "--set"},
      {"missing scene file", "run /no/such/scene.json --out " + out.string(), 2, "/no/such/scene.json"},
      {"scene is a folder", "check " + existing.string(), 2, "is a directory"},
      {"empty file", "check " + text_file("bad_empty", ""), 2, "line 1, column 1"},
      {"truncated JSON", "check " + text_file("bad_truncated", "{\n \"dimension\": 2,\n \"domain\": {"), 2, "line 3"},
      {"trailing comma", "check " + text_file("bad_comma", "{\"dimension\": 2,}"), 2, "line 1, column 17"},
      {"NaN literal", "check " + text_file("bad_nan", "{\"dimension\": NaN}"), 2, "line 1"},
      {"scene not an object", "check " + text_file("bad_array", "[1, 2]"), 2, "a scene is a JSON object"},
      {"unknown key", run + " --set modelz.kernel=x", 2, "/modelz"},
      {"wrong type", run + " --set run.t_end=\"soon\"", 2, "/run/t_end"},
      {"negative value", run + " --set models.viscosity.0.alpha=-0.5", 2, "/models/viscosity/0/alpha"},
      {"NaN through --set", run + " --set run.t_end=nan", 2, "/run/t_end"},
      {"infinite value", run + " --set material.rho0=1e999", 2, "/material/rho0"},
      {"zero spacing", run + " --set fluid.0.spacing=0", 2, "/fluid/0/spacing"},
      {"absurd particle count", run + " --set fluid.0.spacing=1e-6", 2, "/fluid"},
      {"fluid outside the domain", run + " --set fluid.0.min=[-0.5,0]", 2, "/fluid/0"},
      {"fluid crossing the top", run + " --set fluid.0.max=[0.2,1.4]", 2, "/fluid/0"},
      {"unknown plugin", run + " --set models.integrator=rk4", 2, "/models/integrator/type"},
      {"unknown plugin parameter", run + " --set models.boundary.slipp=no_slip", 2, "/models/boundary/slipp"},
      {"bad choice", run + " --set models.boundary.slip=sticky", 2, "/models/boundary/slip"},
      {"dt beyond the acoustic limit", run + " --set run.time_step.dt=0.01", 2, "/run/time_step/dt"},
      {"unknown --set index", run + " --set models.viscosity.4.alpha=1", 2, "models.viscosity.4.alpha"},
      {"--set index out of any range", run + " --set models.viscosity.99999999999999999999.alpha=1", 2,
       "is not an index"},
      {"--set without value", run + " --set run.t_end", 2, "KEY=VALUE"},
      {"--set into a value", run + " --set dimension.x=1", 2, "dimension.x"},
      {"output folder exists", "run " + valid_scene_path() + " --out " + existing.string(), 2, "not empty"},
      {"output folder cannot be created",
       "run " + valid_scene_path() + " --out " + (existing / "results.csv" / "sub").string(), 2,
       "cannot create the output folder"},
      {"number beyond double range", "check " + text_file("bad_huge", "{\"dimension\": 1e999}"), 2,
       "invalid JSON value"},
      {"output path is a file", "run " + valid_scene_path() + " --out " + (existing / "results.csv").string(), 2,
       "not a folder"},
      {"observer on a missing wall",
       "run " +
           scene_with("wall",
                      [](json& s) {
                        s["models"]["observers"] = {{{"type", "wall_pressure_integral"}, {"wall", "right"}}};
                        s["domain"]["walls"] = {"left"};
                      }) +
           " --out " + out.string(),
       2, "/models/observers/0/wall"},
      {"renamed observer",
       "check " + scene_with("renamed",
                             [](json& s) {
                               s["models"]["observers"] = {{{"type", "wall_pressure_force"}}};
                             }),
       2, "/models/observers/0/type: unknown observer 'wall_pressure_force'"},
      {"renamed observer: the new name",
       "check " + scene_with("renamed_to",
                             [](json& s) {
                               s["models"]["observers"] = {{{"type", "wall_pressure_force"}}};
                             }),
       2, "'wall_pressure_force' was renamed 'wall_pressure_integral'"},
      {"bad thread count", run + " --threads 0", 2, "--threads"},
      {"resume without checkpoint", "run --resume " + existing.string(), 2, "no scene.resolved.json"},
      {"unknown plugin category", "plugins viscosities", 2, "did you mean 'viscosity'"},
  };
  REQUIRE(cases.size() >= 30);
  for (const auto& c : cases) {
    const auto r = test::run_sphlab(c.arguments);
    INFO(c.what << ": sphlab " << c.arguments << "\n" << r.output);
    CHECK(r.exit_code == c.exit_code);
    CHECK_THAT(r.output, Catch::Contains(c.named));
    CHECK_FALSE(fs::exists(out));  // nothing written
  }
  CHECK(test::read_text(existing / "results.csv") == "keep");
}
