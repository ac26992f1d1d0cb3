// Particle shifting (plugins/correction/particle_shifting.cpp): the shift velocity against a
// direct evaluation, a uniform lattice stays put, the delta-plus free-surface treatment, and
// a shifted run that keeps every particle and its mass.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "helpers.hpp"
#include "sphlab/pair_pass.hpp"

using namespace sphlab;

namespace {

json periodic_scene(const json& shifting) {
  json scene = json::parse(R"({
    "name": "shift", "dimension": 2,
    "domain": {"min": [0, 0], "max": [1, 1], "walls": [], "periodic": ["x", "y"]},
    "fluid": [{"min": [0, 0], "max": [1, 1], "spacing": 0.05, "velocity": [0.3, -0.4]}],
    "material": {"gravity": [0, 0], "c0": 10},
    "run": {"t_end": 0.1, "time_step": {"type": "fixed", "dt": 1e-4}}
  })");
  scene["models"]["corrections"] = {"kernel_gradient_correction", shifting};
  return scene;
}

void jitter(Simulation& s, double amplitude) {
  std::mt19937 random(11);
  std::uniform_real_distribution<double> offset(-amplitude, amplitude);
  auto x = s.particles().vector_field(ParticleSet::position_names());
  for (std::size_t i = 0; i < s.particles().fluid_count(); ++i)
    for (int d = 0; d < 2; ++d) x[d][i] += offset(random) * s.context().spacing;
  s.refresh();
}

Vector<2> shift_of(const Simulation& s, std::size_t i) {
  return row<2>(s.particles().vector_field(ParticleSet::position_correction_names()), i);
}

}  // namespace

TEST_CASE("the Fickian shift velocity matches a direct evaluation of -A h |v_i| grad C_i, for every tensile power") {
  for (const char* sweep : {"per_particle", "auto"})  // auto: each pair once, the shift after the sweep
    for (int power : {0, 1, 3, 4, 7, 16}) {           // (W / W(dx))^n from the bits of n
      json scene = periodic_scene({{"type", "particle_shifting"}, {"coefficient", 3.0}, {"tensile_power", power}});
      scene["run"]["pair_sweep"] = sweep;
      auto s = test::make_simulation(scene);
      CHECK(s->pairs_once() == (std::string(sweep) == "auto"));
      jitter(*s, 0.2);
      s->compute_rates();
      const ParticleSet& p = s->particles();
      const auto x = p.vector_field(ParticleSet::position_names());
      const double* volume = p.field("volume");
      const double h = s->context().h, W_dx = s->kernel().value(s->context().spacing);
      const auto rows = test::swept_neighbours(*s);
      for (std::size_t i : {0ul, 77ul, 211ul, 399ul}) {
        Vector<2> grad_C = Vector<2>::Zero();
        for (const auto& pair : rows[i]) {
          const Vector<2> x_ij(x[0][i] - x[0][pair.j], x[1][i] - x[1][pair.j]);
          grad_C += volume[pair.j] * (1 + 0.2 * std::pow(pair.W / W_dx, power)) * pair.F * x_ij;
        }
        const Vector<2> expected = -3.0 * h * 0.5 * grad_C;  // |v| = 0.5
        INFO(sweep << ", n = " << power << ", particle " << i);
        CHECK((shift_of(*s, i) - expected).norm() <= 1e-12 * expected.norm());
        CHECK(expected.norm() > 0);
      }
    }
}

TEST_CASE("a uniform lattice is not shifted") {
  for (const char* form : {"fickian", "delta_plus"}) {
    auto s = test::make_simulation(periodic_scene({{"type", "particle_shifting"}, {"form", form}}));
    s->compute_rates();
    double largest = 0;
    for (std::size_t i = 0; i < s->particles().fluid_count(); ++i) largest = std::max(largest, shift_of(*s, i).norm());
    INFO(form);
    CHECK(largest < 1e-12);  // grad C vanishes on a full lattice (by symmetry: it pins no factor)
  }
}

TEST_CASE("delta-plus shifting leaves the free surface alone and is tangential just below it") {
  json scene = test::small_scene();
  scene["models"]["corrections"] = {"kernel_gradient_correction",
                                    {{"type", "particle_shifting"}, {"form", "delta_plus"}}};
  auto s = test::make_simulation(scene);
  jitter(*s, 0.1);
  s->compute_rates();
  const ParticleSet& p = s->particles();
  const double* lambda = p.field("kgc_lambda");
  const double* volume = p.field("volume");
  const auto x = p.vector_field(ParticleSet::position_names());
  const auto L = p.matrix_field("kgc_L");
  const auto rows = test::swept_neighbours(*s);
  std::size_t surface = 0, near = 0, inner = 0;
  for (std::size_t i = 0; i < p.fluid_count(); ++i) {
    const Vector<2> shift = shift_of(*s, i);
    if (lambda[i] < 0.4) {
      CHECK(shift.norm() == 0.0);
      ++surface;
    } else if (lambda[i] <= 0.75) {  // normal n = <grad lambda> / |<grad lambda>|: shift . n = 0
      Vector<2> grad_lambda = Vector<2>::Zero();
      for (const auto& pair : rows[i]) {
        const Vector<2> x_ij(x[0][i] - x[0][pair.j], x[1][i] - x[1][pair.j]);
        grad_lambda += (lambda[pair.j] - lambda[i]) * volume[pair.j] * pair.F * x_ij;
      }
      const Vector<2> n = (matrix_row<2>(L, i) * grad_lambda).normalized();
      CHECK(std::abs(shift.dot(n)) <= 1e-12 * shift.norm() + 1e-300);
      ++near;
    } else {
      ++inner;
    }
  }
  CHECK(surface > 0);
  CHECK(near > 0);
  CHECK(inner > 0);
}

TEST_CASE("a shifted run keeps every particle and evens out a disordered lattice") {
  json scene = periodic_scene({{"type", "particle_shifting"}, {"form", "delta_plus"}});
  auto s = test::make_simulation(scene);
  jitter(*s, 0.2);
  const std::size_t n = s->particles().fluid_count();
  auto spread = [&] {  // max - min of lambda_i, the smallest eigenvalue of M_i (uniform on a lattice)
    s->compute_rates();
    const double* lambda = s->particles().field("kgc_lambda");
    double low = 1e9, high = 0;
    for (std::size_t i = 0; i < n; ++i) {
      low = std::min(low, lambda[i]);
      high = std::max(high, lambda[i]);
    }
    return high - low;
  };
  const double before = spread();
  for (int k = 0; k < 200; ++k) s->advance();
  CHECK(s->particles().fluid_count() == n);  // none lost through the periodic faces
  INFO("lambda spread " << before << " -> " << spread());
  CHECK(spread() < 0.5 * before);  // shifting evens out the disorder
}
