#include <catch2/catch.hpp>
#include <functional>

#include "helpers.hpp"

using namespace sphlab;
using sphlab::test::small_scene;

namespace {

/// The issues resolve_scene raises for a scene (empty when it is valid).
std::vector<InputIssue> issues_of(const json& raw) {
  try {
    Simulation simulation(resolve_scene(raw));  // schema, then the plugins' context checks
  } catch (const InputError& e) {
    return e.issues();
  }
  return {};
}

struct BadScene {
  const char* what;
  std::function<void(json&)> mutate;
  const char* pointer;
  const char* gist;
};

}  // namespace

TEST_CASE("the small scene is valid and defaults are filled in") {
  const Scene scene = resolve_scene(small_scene());
  const json& r = scene.resolved;
  CHECK(r["models"]["kernel"] == json{{"type", "cubic_spline"}, {"h_factor", 1.3}});
  CHECK(r["models"]["integrator"]["type"] == "improved_euler");
  CHECK(r["models"]["viscosity"][0]["beta"] == 0.0);
  CHECK(r["material"]["rho0"] == 1000.0);
  CHECK(r["output"]["formats"] == json{"vtu"});
  CHECK(scene.context.fluid_count == 100);
  CHECK(scene.context.h == Approx(0.026));
  CHECK(scene.context.support_radius == Approx(0.052));
  CHECK(scene.context.v_max == Approx(std::sqrt(2 * 9.81 * 0.2)));
  CHECK(scene.context.c0 == Approx(10 * std::sqrt(2 * 9.81 * 0.2)));
  // The resolved scene is itself a valid scene that resolves to the same thing.
  CHECK(resolve_scene(r).resolved == r);
}

TEST_CASE("bad scenes: each error names its JSON pointer and the gist of the problem") {
  const std::vector<BadScene> cases = {
      {"unknown top-level key", [](json& s) { s["modles"] = json::object(); }, "/modles", "did you mean 'models'"},
      {"missing dimension", [](json& s) { s.erase("dimension"); }, "/dimension", "missing required"},
      {"dimension 4", [](json& s) { s["dimension"] = 4; }, "/dimension", "out of range"},
      {"dimension as string", [](json& s) { s["dimension"] = "2"; }, "/dimension", "expected integer"},
      {"missing domain", [](json& s) { s.erase("domain"); }, "/domain", "missing required section"},
      {"domain min wrong length",
       [](json& s) {
         s["domain"]["min"] = {0, 0, 0};
       },
       "/domain/min", "list of 2 numbers"},
      {"domain inverted", [](json& s) { s["domain"]["max"][1] = -1; }, "/domain/max/1", "must exceed min"},
      {"unknown wall",
       [](json& s) {
         s["domain"]["walls"] = {"left", "botom"};
       },
       "/domain/walls/1", "did you mean 'bottom'"},
      {"wall listed twice",
       [](json& s) {
         s["domain"]["walls"] = {"left", "left"};
       },
       "/domain/walls", "listed twice"},
      {"fluid not a list", [](json& s) { s["fluid"] = json::object(); }, "/fluid", "non-empty list"},
      {"fluid empty", [](json& s) { s["fluid"] = json::array(); }, "/fluid", "non-empty list"},
      {"negative spacing", [](json& s) { s["fluid"][0]["spacing"] = -0.02; }, "/fluid/0/spacing", "out of range"},
      {"missing spacing", [](json& s) { s["fluid"][0].erase("spacing"); }, "/fluid/0/spacing",
       "missing required parameter"},
      {"fluid outside the domain",
       [](json& s) {
         s["fluid"][0]["min"] = {-0.1, 0};
       },
       "/fluid/0", "outside the domain"},
      {"block thinner than spacing",
       [](json& s) {
         s["fluid"][0]["max"] = {0.005, 0.2};
       },
       "/fluid/0/max/0", "less than half a particle spacing"},
      {"blocks overlap", [](json& s) { s["fluid"].push_back(s["fluid"][0]); }, "/fluid/1", "overlaps block 0"},
      {"spacings differ",
       [](json& s) {
         s["fluid"].push_back({{"min", {0.5, 0}}, {"max", {0.6, 0.1}}, {"spacing", 0.01}});
       },
       "/fluid/1/spacing", "differs"},
      {"non-integer spacing count",
       [](json& s) {
         s["fluid"][0]["max"] = {0.21, 0.2};
       },
       "/fluid/0/spacing", "not a whole number"},
      {"unknown kernel", [](json& s) { s["models"]["kernel"] = "cubic"; }, "/models/kernel/type",
       "available: cubic_spline"},
      {"unknown viscosity", [](json& s) { s["models"]["viscosity"][0]["type"] = "monaghan"; },
       "/models/viscosity/0/type", "unknown viscosity 'monaghan'"},
      {"viscosity not a list", [](json& s) { s["models"]["viscosity"] = "xsph"; }, "/models/viscosity",
       "expected a list"},
      {"alpha out of range", [](json& s) { s["models"]["viscosity"][0]["alpha"] = -1; }, "/models/viscosity/0/alpha",
       "out of range"},
      {"alpha wrong type", [](json& s) { s["models"]["viscosity"][0]["alpha"] = "big"; }, "/models/viscosity/0/alpha",
       "expected number"},
      {"misspelt parameter", [](json& s) { s["models"]["viscosity"][0]["alfa"] = 0.1; }, "/models/viscosity/0/alfa",
       "did you mean 'alpha'"},
      {"list entry without type",
       [](json& s) {
         s["models"]["observers"] = {{{"every", 0.01}}};
       },
       "/models/observers/0", "\"type\" string"},
      {"boundary parameter without type picks the default, still checked",
       [](json& s) {
         s["models"]["boundary"] = {{"slip", "sticky"}};
       },
       "/models/boundary/slip", "not one of no_slip, free_slip"},
      {"unknown models key", [](json& s) { s["models"]["viscosities"] = json::array(); }, "/models/viscosities",
       "did you mean 'viscosity'"},
      {"missing t_end", [](json& s) { s["run"].erase("t_end"); }, "/run/t_end", "missing required"},
      {"missing time step", [](json& s) { s["run"].erase("time_step"); }, "/run/time_step",
       "missing required time_step"},
      {"dt beyond acoustic limit", [](json& s) { s["run"]["time_step"]["dt"] = 1e-3; }, "/run/time_step/dt",
       "acoustic limit"},
      {"bad output format",
       [](json& s) {
         s["output"] = {{"formats", {"vtk"}}};
       },
       "/output/formats/0", "did you mean 'vtu'"},
      {"interval beyond t_end",
       [](json& s) {
         s["output"] = {{"interval", 1.0}};
       },
       "/output/interval", "exceeds run.t_end"},
      {"wall force on a missing wall",
       [](json& s) {
         s["models"]["observers"] = {{{"type", "wall_pressure_integral"}, {"wall", "top"}}};
       },
       "/models/observers/0/wall", "not a wall of this scene"},
      {"zero gravity without c0",
       [](json& s) {
         s["material"] = {{"gravity", {0, 0}}};
       },
       "/material/c0", "cannot derive c0"},
      {"wall on a periodic axis",
       [](json& s) {
         s["domain"]["periodic"] = {"x"};
       },
       "/domain/walls", "periodic axis x"},
      {"unknown periodic axis", [](json& s) { s["domain"]["periodic"] = {"w"}; }, "/domain/periodic/0", "one of"},
      {"period shorter than two supports",
       [](json& s) {
         s["domain"] = {{"min", {0, 0}}, {"max", {0.06, 1}}, {"walls", {"bottom"}}, {"periodic", {"x"}}};
         s["fluid"][0]["max"] = {0.06, 0.2};
       },
       "/domain/periodic", "shorter than two kernel supports"},
      {"Taylor-Green start without periodic axes",
       [](json& s) { s["fluid"][0]["taylor_green_amplitude"] = 1.0; },
       "/fluid/0/taylor_green_amplitude", "periodic along x and y"},
      {"absurd particle count",
       [](json& s) {
         s["fluid"][0] = {{"min", {0, 0}}, {"max", {1, 1}}, {"spacing", 1e-5}};
       },
       "/fluid", "GiB"},
  };
  REQUIRE(cases.size() >= 20);
  for (const auto& c : cases) {
    json scene = small_scene();
    c.mutate(scene);
    const auto issues = issues_of(scene);
    INFO(c.what << ": " << (issues.empty() ? std::string("no error") : InputError(issues).what()));
    bool found = false;
    for (const auto& issue : issues)
      found |= issue.pointer == c.pointer && issue.message.find(c.gist) != std::string::npos;
    CHECK(found);
    for (const auto& issue : issues) CHECK_FALSE(issue.fix.empty());
  }
}

TEST_CASE("validation collects every error and not just the first") {
  json scene = small_scene();
  scene["models"]["viscosity"][0]["alpha"] = -1;
  scene["models"]["kernel"] = "cubic";
  scene["run"]["t_end"] = -1;
  CHECK(issues_of(scene).size() == 3);
}

TEST_CASE("malformed JSON names line and column") {
  try {
    parse_json_text("{\n  \"dimension\": 2,\n  \"domain\": {,\n}", "scene.json");
    FAIL("expected an InputError");
  } catch (const InputError& e) {
    CHECK(e.issues().at(0).pointer == "scene.json: line 3, column 14");
    CHECK_THAT(e.issues().at(0).message, Catch::Contains("malformed JSON"));
  }
}

TEST_CASE("overrides set values by dotted path with list indices") {
  json scene = small_scene();
  apply_override(scene, "models.viscosity.0.alpha=0.01");
  apply_override(scene, "run.t_end=0.5");
  apply_override(scene, "models.boundary.slip=free_slip");  // bare word: a string
  apply_override(scene, "domain.walls=[\"left\",\"bottom\"]");
  CHECK(scene["models"]["viscosity"][0]["alpha"] == 0.01);
  CHECK(scene["run"]["t_end"] == 0.5);
  CHECK(scene["models"]["boundary"]["slip"] == "free_slip");
  CHECK(scene["domain"]["walls"] == json{"left", "bottom"});
  CHECK(resolve_scene(scene).resolved["models"]["boundary"]["slip"] == "free_slip");
}

TEST_CASE("bad overrides are refused with the path named") {
  json scene = small_scene();
  CHECK_THROWS_WITH(apply_override(scene, "models.viscosity.3.alpha=1"), Catch::Contains("'3' is not an index"));
  CHECK_THROWS_WITH(apply_override(scene, "run.t_end"), Catch::Contains("expected KEY=VALUE"));
  CHECK_THROWS_WITH(apply_override(scene, "run..t_end=1"), Catch::Contains("empty key"));
  CHECK_THROWS_WITH(apply_override(scene, "dimension.x=1"), Catch::Contains("is a value"));
  // An unknown key is caught by validation, with its pointer.
  apply_override(scene, "run.t_edn=1");
  const auto issues = issues_of(scene);
  REQUIRE(issues.size() == 1);
  CHECK(issues[0].pointer == "/run/t_edn");
  CHECK_THAT(issues[0].message, Catch::Contains("did you mean 't_end'"));
}

TEST_CASE("the memory estimate covers the neighbour grid of a large domain with little fluid") {
  json scene = small_scene();
  scene["domain"]["max"] = {20.0, 20.0};  // 100 particles in a 0.2 m square, 387 x 387 cells of R
  for (const char* cell_size : {"support", "support/2"}) {
    INFO(cell_size);
    scene["run"]["cell_size"] = cell_size;
    const auto s = test::make_simulation(scene);
    const auto estimate = s->composition()["derived"]["memory_estimate_bytes"].get<std::size_t>();
    const CellGrid& grid = s->grid();
    CHECK(estimate_grid_cells(s->context(), grid.reach()) == grid.cells(0) * grid.cells(1));
    CHECK(estimate >= grid.memory_bytes());
    CHECK(estimate < 2 * grid.memory_bytes() + 100'000);  // not far above: the grid and 100 particles
  }
}
