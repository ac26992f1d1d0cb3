// Kernel gradient correction (plugins/correction/kernel_gradient_correction.cpp) and the terms
// that apply it: exactness for linear fields on a disordered set, the free-surface fallback,
// the corrected pressure gradient against L_i times the uncorrected one, and the composition
// check for a corrected term without the correction.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "helpers.hpp"
#include "sphlab/pair_pass.hpp"

using namespace sphlab;

namespace {

/// A doubly periodic 1 x 1 box of 20 x 20 particles (no walls, no gravity).
json periodic_scene() {
  return json::parse(R"({
    "name": "kgc", "dimension": 2,
    "domain": {"min": [0, 0], "max": [1, 1], "walls": [], "periodic": ["x", "y"]},
    "fluid": [{"min": [0, 0], "max": [1, 1], "spacing": 0.05}],
    "material": {"gravity": [0, 0], "c0": 10},
    "models": {"corrections": ["kernel_gradient_correction"]},
    "run": {"t_end": 0.1, "time_step": {"type": "fixed", "dt": 1e-4}}
  })");
}

/// Moves every fluid particle by up to +-amplitude * dx along each axis (fixed seed).
void jitter(Simulation& s, double amplitude) {
  ParticleSet& p = s.particles();
  std::mt19937 random(7);
  std::uniform_real_distribution<double> offset(-amplitude, amplitude);
  auto x = p.vector_field(ParticleSet::position_names());
  for (std::size_t i = 0; i < p.fluid_count(); ++i)
    for (int d = 0; d < 2; ++d) x[d][i] += offset(random) * s.context().spacing;
  s.refresh();
}

}  // namespace

TEST_CASE("the corrected gradient of a linear field is exact on a disordered particle set") {
  auto s = test::make_simulation(periodic_scene());
  jitter(*s, 0.25);
  s->compute_rates();  // the correction stage writes kgc_L
  const ParticleSet& p = s->particles();
  const auto x = p.vector_field(ParticleSet::position_names());
  const auto L = p.matrix_field("kgc_L");
  const double* volume = p.field("volume");
  const auto f = [&](std::size_t i) { return 3.0 * x[0][i] - 2.0 * x[1][i] + 1.0; };
  const auto rows = test::swept_neighbours(*s);
  double worst_corrected = 0, worst_plain = 0;
  for (std::size_t i = 0; i < p.fluid_count(); ++i) {
    Vector<2> plain = Vector<2>::Zero();  // sum_j V_j (f_j - f_i) grad_i W_ij
    for (const auto& pair : rows[i]) {
      const Vector<2> x_ij(x[0][i] - x[0][pair.j], x[1][i] - x[1][pair.j]);
      plain += volume[pair.j] * (f(pair.j) - f(i)) * pair.F * x_ij;
    }
    const Vector<2> corrected = matrix_row<2>(L, i) * plain;
    worst_corrected = std::max(worst_corrected, (corrected - Vector<2>(3, -2)).norm());
    worst_plain = std::max(worst_plain, (plain - Vector<2>(3, -2)).norm());
  }
  INFO("uncorrected error " << worst_plain << ", corrected " << worst_corrected);
  CHECK(worst_plain > 0.05);           // the disorder spoils the plain gradient
  CHECK(worst_corrected < 1e-12 * 3);  // machine precision relative to |grad f|
}

TEST_CASE("fields a stage provides reach the periodic images before the next stage reads them") {
  auto s = test::make_simulation(periodic_scene());
  jitter(*s, 0.25);
  s->compute_rates();
  const ParticleSet& p = s->particles();
  REQUIRE(p.halo_count() > 0);
  const double* lambda = p.field("kgc_lambda");
  for (std::size_t h = 0; h < p.halo_count(); ++h) {
    INFO(h);
    REQUIRE(lambda[p.persistent_count() + h] == lambda[p.halo_source()[h]]);
    CHECK(lambda[p.persistent_count() + h] > 0.5);  // computed this evaluation, not the zero of add_field
  }
}

TEST_CASE(
    "the correction's and the density gradient's sums each pair once give their per-particle fields (2D, 3D, walls)") {
  json periodic_3d = periodic_scene();
  periodic_3d["dimension"] = 3;
  periodic_3d["domain"] = {
      {"min", {0, 0, 0}}, {"max", {0.4, 0.4, 0.4}}, {"walls", json::array()}, {"periodic", {"x", "y", "z"}}};
  periodic_3d["fluid"][0]["min"] = {0, 0, 0};
  periodic_3d["fluid"][0]["max"] = {0.4, 0.4, 0.4};
  periodic_3d["material"]["gravity"] = {0, 0, 0};
  json walls = test::small_scene();  // DBC: the correction acts on the wall particles too
  walls["models"]["boundary"] = "dynamic_particles";
  walls["models"]["pressure_gradient"] = {{"type", "symmetric"}, {"corrected_gradient", true}};
  for (json raw : {periodic_scene(), periodic_3d, walls}) {
    raw["models"]["corrections"] = {"kernel_gradient_correction", "renormalised_density_gradient"};
    std::vector<std::vector<double>> fields[2];
    for (const char* sweep : {"per_particle", "auto"}) {
      json scene = raw;
      scene["run"]["pair_sweep"] = sweep;
      auto s = test::make_simulation(scene);
      for (const SweepStage stage : {SweepStage::correction, SweepStage::gradient})
        CHECK(s->pairs_once(stage) == (std::string(sweep) == "auto"));
      std::mt19937 random(3);  // the same disorder in both runs
      std::uniform_real_distribution<double> offset(-0.2, 0.2);
      ParticleSet& p = s->particles();
      double* rho = p.field("rho");  // a density gradient to renormalise
      for (std::size_t i = 0; i < p.fluid_count(); ++i) rho[i] *= 1.0 + 0.01 * std::sin(7.0 * p.field("x")[i]);
      for (int d = 0; d < p.dimension(); ++d)
        for (std::size_t i = 0; i < p.fluid_count(); ++i)
          p.field(ParticleSet::position_names()[d])[i] += offset(random) * s->context().spacing;
      s->refresh();
      s->compute_rates();
      auto& kept = fields[std::string(sweep) == "auto"];
      for (const std::string& name : ParticleSet::matrix_component_names("kgc_L"))
        if (p.has_field(name)) kept.emplace_back(p.field(name), p.field(name) + p.persistent_count());
      kept.emplace_back(p.field("kgc_lambda"), p.field("kgc_lambda") + p.persistent_count());
      for (int d = 0; d < p.dimension(); ++d) {
        const double* gradient = p.field(ParticleSet::vector_component_names("grad_rho")[d]);
        kept.emplace_back(gradient, gradient + p.persistent_count());
      }
    }
    INFO(raw["name"] << " in " << raw["dimension"] << "D");
    REQUIRE(fields[0].size() == fields[1].size());
    for (std::size_t f = 0; f < fields[0].size(); ++f) {
      double largest = 0, difference = 0;
      for (std::size_t i = 0; i < fields[0][f].size(); ++i) {
        largest = std::max(largest, std::abs(fields[0][f][i]));
        difference = std::max(difference, std::abs(fields[1][f][i] - fields[0][f][i]));
      }
      INFO("component " << f << ": " << difference << " of " << largest);
      CHECK(largest > 0);
      CHECK(difference <= 1e-12 * largest);
    }
  }
}

TEST_CASE("at a free surface the correction falls back to the plain gradient") {
  json scene = test::small_scene();
  scene["models"]["corrections"] = {"kernel_gradient_correction"};
  auto s = test::make_simulation(scene);
  s->compute_rates();
  const ParticleSet& p = s->particles();
  const auto x = p.vector_field(ParticleSet::position_names());
  const double* lambda = p.field("kgc_lambda");
  const auto L = p.matrix_field("kgc_L");
  std::size_t corner = 0, inside = 0;  // the top right corner of the block; one deep inside
  for (std::size_t i = 0; i < p.fluid_count(); ++i) {
    if (x[0][i] + x[1][i] > x[0][corner] + x[1][corner]) corner = i;
    if (std::abs(x[0][i] - 0.09) < 1e-9 && std::abs(x[1][i] - 0.09) < 1e-9) inside = i;
  }
  CHECK(lambda[corner] < 0.4);  // below the default min_eigenvalue
  CHECK(matrix_row<2>(L, corner) == Matrix<2>::Identity());
  CHECK(lambda[inside] == Approx(1.0).margin(0.05));
  CHECK_FALSE(matrix_row<2>(L, inside) == Matrix<2>::Identity());
}

TEST_CASE("the corrected pressure gradient is L_i times the uncorrected one") {
  json scene = periodic_scene();
  scene["models"]["pressure_gradient"] = {{"type", "symmetric"}, {"corrected_gradient", false}};
  auto plain = test::make_simulation(scene);
  scene["models"]["pressure_gradient"]["corrected_gradient"] = true;
  auto corrected = test::make_simulation(scene);
  for (Simulation* s : {plain.get(), corrected.get()}) {
    ParticleSet& p = s->particles();
    double* rho = p.field("rho");
    const double* x = p.field("x");
    for (std::size_t i = 0; i < p.fluid_count(); ++i) rho[i] = 1000.0 * (1.0 + 0.01 * std::sin(2 * M_PI * x[i]));
    jitter(*s, 0.2);
    s->compute_rates();
  }
  const ParticleSet &a = plain->particles(), &b = corrected->particles();
  const auto L = b.matrix_field("kgc_L");
  const auto ap = a.vector_field(ParticleSet::acceleration_names());
  const auto ac = b.vector_field(ParticleSet::acceleration_names());
  for (std::size_t i = 0; i < a.fluid_count(); ++i) {
    const Vector<2> expected = matrix_row<2>(L, i) * row<2>(ap, i);  // no gravity: a is the pressure term
    CHECK((row<2>(ac, i) - expected).norm() <= 1e-12 * expected.norm() + 1e-300);
  }
}

TEST_CASE("a corrected term without the correction is refused, naming its slot") {
  json scene = test::small_scene();
  scene["models"]["pressure_gradient"] = {{"type", "symmetric"}, {"corrected_gradient", true}};
  try {
    Simulation s(resolve_scene(scene));
    FAIL("accepted");
  } catch (const InputError& e) {
    const std::string what = e.what();
    CHECK(what.find("/models/pressure_gradient") != std::string::npos);
    CHECK(what.find("kgc_L") != std::string::npos);
    CHECK(what.find("/models/corrections") != std::string::npos);
  }
}

TEST_CASE("Antuono's density diffusion vanishes for a linear density field, Molteni-Colagrossi's does not") {
  // A 0.4 x 0.4 block at rest with rho linear in x and y, slightly disordered: continuity gives
  // 0, so drho is the diffusion alone. Checked where every neighbour's support is full.
  auto drho_of = [](const std::string& form) {
    json scene = test::small_scene();
    scene["fluid"][0]["max"] = {0.4, 0.4};
    scene["models"]["density_diffusion"] = {{{"type", "delta_sph"}, {"form", form}}};
    if (form == "antuono")
      scene["models"]["corrections"] = {"kernel_gradient_correction", "renormalised_density_gradient"};
    auto s = test::make_simulation(scene);
    ParticleSet& p = s->particles();
    std::mt19937 random(5);
    std::uniform_real_distribution<double> offset(-0.1, 0.1);
    auto x = p.vector_field(ParticleSet::position_names());
    double* rho = p.field("rho");
    for (std::size_t i = 0; i < p.fluid_count(); ++i) {
      for (int d = 0; d < 2; ++d) x[d][i] += offset(random) * 0.02;
      rho[i] = 1000.0 + 20.0 * x[0][i] - 50.0 * x[1][i];
    }
    s->refresh();
    s->compute_rates();
    std::vector<double> inside;
    const double* drho = p.field("drho");
    for (std::size_t i = 0; i < p.fluid_count(); ++i)
      if (std::min({x[0][i], x[1][i], 0.4 - x[0][i], 0.4 - x[1][i]}) > 2.2 * s->context().support_radius)
        inside.push_back(drho[i]);
    return inside;
  };
  const auto antuono = drho_of("antuono"), molteni = drho_of("molteni_colagrossi");
  REQUIRE(antuono.size() > 10);
  double largest_antuono = 0, largest_molteni = 0;
  for (double v : antuono) largest_antuono = std::max(largest_antuono, std::abs(v));
  for (double v : molteni) largest_molteni = std::max(largest_molteni, std::abs(v));
  INFO("max |drho|: antuono " << largest_antuono << ", molteni_colagrossi " << largest_molteni);
  CHECK(largest_molteni > 1e-3);
  CHECK(largest_antuono < 1e-9 * largest_molteni);
}

TEST_CASE("Antuono's form without the renormalised gradient is refused") {
  json scene = test::small_scene();
  scene["models"]["density_diffusion"] = {{{"type", "delta_sph"}, {"form", "antuono"}}};
  scene["models"]["corrections"] = {"kernel_gradient_correction"};
  CHECK_THROWS_WITH(Simulation(resolve_scene(scene)), Catch::Contains("grad_rho"));
}
