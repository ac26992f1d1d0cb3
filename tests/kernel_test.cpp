#include <catch2/catch.hpp>
#include <cmath>

#include "helpers.hpp"

using namespace sphlab;

namespace {

std::unique_ptr<Kernel> make_kernel(const std::string& name, int dimension, double h) {
  SceneContext context;
  context.dimension = dimension;
  context.h = h;
  const PluginInfo& info = Registry::instance().find("kernel", name);
  IssueList issues;
  const json params = resolve_params(info.params, json{{"type", name}}, "", issues);
  return Registry::instance().create<Kernel>("kernel", name, Params(params), context);
}

/// sum over a lattice of spacing s of f(x) W(|x|) s^D, for f = 1 and f = x_0.
std::pair<double, double> lattice_moments(const Kernel& kernel, int dimension, double h, double s) {
  const int n = static_cast<int>(std::ceil(kernel.support_factor() * h / s)) + 1;
  double zeroth = 0, first = 0;
  const double cell = std::pow(s, dimension);
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = (dimension == 3 ? -n : 0); k <= (dimension == 3 ? n : 0); ++k) {
        // Offset lattice (not symmetric about 0) so the first moment is a real test.
        const double x = (i + 0.3) * s, y = (j + 0.1) * s, z = dimension == 3 ? (k + 0.2) * s : 0.0;
        const double w = kernel.value(std::sqrt(x * x + y * y + z * z)) * cell;
        zeroth += w;
        first += x * w;
      }
  return {zeroth, first};
}

double kernel_gradient_x(const Kernel& kernel, double dx, double dy) {
  return kernel.gradient_factor(std::sqrt(dx * dx + dy * dy)) * dx;
}

}  // namespace

TEST_CASE("cubic spline: unit integral and zero first moment in 2D and 3D") {
  for (int dimension : {2, 3}) {
    INFO("dimension " << dimension);
    const double h = 0.1;
    auto kernel = make_kernel("cubic_spline", dimension, h);
    const auto [zeroth, first] = lattice_moments(*kernel, dimension, h, h / (dimension == 2 ? 40 : 16));
    CHECK(zeroth == Approx(1.0).epsilon(1e-3));
    CHECK(std::abs(first) < 1e-3 * h);
  }
}

TEST_CASE("cubic spline: normalisation constants and values (Monaghan 1994)") {
  const double h = 0.5;
  auto k2 = make_kernel("cubic_spline", 2, h);
  auto k3 = make_kernel("cubic_spline", 3, h);
  CHECK(k2->value(0) == Approx(10.0 / (7.0 * M_PI * h * h)));
  CHECK(k3->value(0) == Approx(1.0 / (M_PI * h * h * h)));
  CHECK(k2->value(h) == Approx(10.0 / (7.0 * M_PI * h * h) * 0.25));
  CHECK(k2->value(1.5 * h) == Approx(10.0 / (7.0 * M_PI * h * h) * 0.25 * 0.125));
}

TEST_CASE("cubic spline: compact support at 2h") {
  const double h = 0.2;
  auto kernel = make_kernel("cubic_spline", 2, h);
  CHECK(kernel->support_factor() == 2.0);
  CHECK(kernel->value(2 * h) == 0.0);
  CHECK(kernel->value(2.5 * h) == 0.0);
  CHECK(kernel->gradient_factor(2 * h) == 0.0);
  CHECK(kernel->value(1.999 * h) > 0.0);
  CHECK(kernel->gradient_factor(1.999 * h) < 0.0);
}

TEST_CASE("cubic spline: gradient matches finite differences of W") {
  for (int dimension : {2, 3}) {
    const double h = 0.1;
    auto kernel = make_kernel("cubic_spline", dimension, h);
    for (double q : {0.05, 0.3, 0.7, 0.99, 1.01, 1.4, 1.9}) {
      const double r = q * h, e = 1e-7 * h;
      const double numeric = (kernel->value(r + e) - kernel->value(r - e)) / (2 * e);
      INFO("q = " << q);
      CHECK(kernel->gradient_factor(r) * r == Approx(numeric).epsilon(1e-6));
    }
    CHECK(kernel->gradient_factor(0.0) == 0.0);
  }
}

TEST_CASE("cubic spline: pair gradients are antisymmetric and W symmetric") {
  json scene = test::small_scene();
  scene["fluid"][0] = {{"min", {0.4, 0.4}}, {"max", {0.44, 0.42}}, {"spacing", 0.02}};
  auto simulation = test::make_simulation(scene);
  auto& p = simulation->particles();
  p.field("x")[1] = 0.431;  // not on a lattice
  p.field("y")[1] = 0.417;
  simulation->refresh();
  const auto rows = test::swept_neighbours(*simulation);
  auto find_pair = [&](std::uint32_t i, std::uint32_t j) {
    for (const auto& pair : rows[i])
      if (pair.j == j) return pair;
    FAIL("pair not found");
    return test::SweptPair{};
  };
  const auto ij = find_pair(0, 1), ji = find_pair(1, 0);
  const double dx = p.field("x")[0] - p.field("x")[1], dy = p.field("y")[0] - p.field("y")[1];
  // grad_i W_ij = F_ij x_ij must equal -grad_j W_ji = -F_ji x_ji = -F_ji (-x_ij).
  CHECK(ij.W == Approx(ji.W));
  CHECK(ij.W > 0);
  CHECK(ij.W == Approx(simulation->kernel().value(std::hypot(dx, dy))).epsilon(1e-14));
  CHECK(ij.F * dx == Approx(-(ji.F * -dx)));
  CHECK(ij.F * dy == Approx(-(ji.F * -dy)));
  CHECK(ij.F * dx == Approx(kernel_gradient_x(simulation->kernel(), dx, dy)));
}
