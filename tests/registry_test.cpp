#include "sphlab/registry.hpp"

#include <catch2/catch.hpp>

#include "helpers.hpp"
#include "sphlab/scene.hpp"

using namespace sphlab;

TEST_CASE("every shipped plugin is registered (none dropped by the linker)") {
  const std::vector<std::pair<std::string, std::string>> shipped = {
      {"kernel", "cubic_spline"},
      {"kernel", "wendland_c2"},
      {"kernel", "quintic_spline"},
      {"correction", "kernel_gradient_correction"},
      {"correction", "particle_shifting"},
      {"correction", "renormalised_density_gradient"},
      {"correction", "transport_velocity"},
      {"correction", "transport_velocity_stress"},
      {"density_diffusion", "delta_sph"},
      {"viscosity", "laminar"},
      {"observer", "taylor_green_error"},
      {"observer", "poiseuille_error"},
      {"observer", "pressure_probe"},
      {"observer", "body_force"},
      {"observer", "wave_gauge"},
      {"integrator", "symplectic"},
      {"integrator", "verlet"},
      {"time_step", "cfl"},
      {"boundary", "repulsive_force"},
      {"equation_of_state", "tait"},
      {"density_rate", "continuity"},
      {"density_rate", "riemann"},
      {"pressure_gradient", "symmetric"},
      {"pressure_gradient", "riemann"},
      {"viscosity", "monaghan_artificial"},
      {"viscosity", "xsph"},
      {"boundary", "ghost_mirror"},
      {"boundary", "dynamic_particles"},
      {"boundary", "generalised_wall"},
      {"boundary", "modified_dynamic"},
      {"shape", "box"},
      {"shape", "circle"},
      {"shape", "cylinder"},
      {"shape", "polygon"},
      {"shape", "stl_mesh"},
      {"tracker", "free_surface"},
      {"integrator", "improved_euler"},
      {"integrator", "euler"},
      {"time_step", "fixed"},
      {"observer", "mean_density"},
      {"observer", "energy"},
      {"observer", "wall_pressure_integral"},
      {"observer", "boundary_force"},
      {"observer", "surge_front"},
      {"observer", "snapshots"},
  };
  for (const auto& [category, name] : shipped) {
    INFO(category << "/" << name);
    CHECK(Registry::instance().contains(category, name));
  }
  CHECK(Registry::instance().all().size() == shipped.size());
}

TEST_CASE("the category table is the one list of slots: every category resolves from it") {
  const Scene scene = resolve_scene(test::small_scene());
  for (const CategoryInfo& category : Registry::categories()) {
    INFO(category.name);
    CHECK(&Registry::category(category.name) == &category);
    CHECK(scene.resolved.contains(json::json_pointer(category.slot)));
    const auto& selections = scene.models(category.name);
    if (!category.is_list) {
      REQUIRE(selections.size() == 1);
      CHECK(selections.front().pointer == category.slot);
      CHECK(Registry::instance().contains(category.name, selections.front().type));
    }
  }
  CHECK_THROWS_AS(Registry::category("no_such_category"), std::logic_error);
}

TEST_CASE("every plugin documents itself and its parameters") {
  for (const PluginInfo* info : Registry::instance().all()) {
    INFO(info->category << "/" << info->name);
    CHECK_FALSE(info->description.empty());
    CHECK_FALSE(info->reference.empty());
    for (const auto& p : info->params) {
      INFO(p.name);
      CHECK_FALSE(p.doc.empty());
      CHECK_FALSE(p.units.empty());
      // A default must satisfy its own spec (type, range, choices).
      if (!p.required && !p.default_value.is_null()) {
        IssueList issues;
        resolve_params({p}, json{{p.name, p.default_value}}, "", issues);
        CHECK(issues.empty());
      }
    }
  }
}

TEST_CASE("a duplicate plugin name is rejected") {
  PluginInfo info{"viscosity", "xsph", "duplicate", "none", {}};
  CHECK_THROWS_WITH(Registry::instance().add(info), Catch::Contains("duplicate viscosity plugin name 'xsph'"));
}

TEST_CASE("an unknown category is rejected at registration") {
  PluginInfo info{"no_such_category", "x", "d", "r", {}};
  CHECK_THROWS_WITH(Registry::instance().add(info), Catch::Contains("unknown category"));
}

TEST_CASE("an unknown name lists the available models and the closest one") {
  try {
    Registry::instance().find("viscosity", "monaghan_artifical", "/models/viscosity/0/type");
    FAIL("expected an InputError");
  } catch (const InputError& e) {
    const std::string message = e.what();
    CHECK_THAT(message, Catch::Contains("/models/viscosity/0/type"));
    CHECK_THAT(message, Catch::Contains("available: laminar, monaghan_artificial, xsph"));
    CHECK_THAT(message, Catch::Contains("did you mean 'monaghan_artificial'"));
  }
}

namespace {
class VersionProbe : public Plugin {
 public:
  VersionProbe(const Params&, const SceneContext&) {}
};
}  // namespace

TEST_CASE("a model built against another framework version is refused and reported") {
  Registry::instance().take_refusals();
  const Registrar<VersionProbe> stale({"observer", "version_probe", "d", "r", {}}, "0.0.0");
  CHECK_FALSE(Registry::instance().contains("observer", "version_probe"));
  const auto refusals = Registry::instance().take_refusals();
  REQUIRE(refusals.size() == 1);
  CHECK_THAT(refusals[0], Catch::Contains("built against sphlab 0.0.0, this is sphlab " + std::string(kVersion)));
}

TEST_CASE("a duplicate name from a registrar is reported, not thrown from a static initialiser") {
  Registry::instance().take_refusals();
  const Registrar<VersionProbe> duplicate({"viscosity", "xsph", "d", "r", {}});
  const auto refusals = Registry::instance().take_refusals();
  REQUIRE(refusals.size() == 1);
  CHECK_THAT(refusals[0], Catch::Contains("duplicate viscosity plugin name 'xsph'"));
}
