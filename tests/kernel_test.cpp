#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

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

const char* const kKernels[] = {"cubic_spline", "wendland_c2", "quintic_spline"};

TEST_CASE("every kernel: unit integral and zero first moment in 2D and 3D") {
  for (const char* name : kKernels)
    for (int dimension : {2, 3}) {
      INFO(name << ", dimension " << dimension);
      const double h = 0.1;
      auto kernel = make_kernel(name, dimension, h);
      const auto [zeroth, first] = lattice_moments(*kernel, dimension, h, h / (dimension == 2 ? 40 : 16));
      CHECK(zeroth == Approx(1.0).epsilon(1e-3));
      CHECK(std::abs(first) < 1e-3 * h);
    }
}

TEST_CASE("every kernel: the vectorised evaluate() agrees with value() and gradient_factor()") {
  for (const char* name : kKernels) {
    INFO(name);
    const double h = 0.1;
    auto kernel = make_kernel(name, 2, h);
    std::vector<double> r2, W(64), F(64);
    for (int k = 0; k < 64; ++k) r2.push_back(std::pow(k * kernel->support_factor() * h / 60, 2));  // past the support
    kernel->evaluate(r2.data(), W.data(), F.data(), r2.size());
    for (std::size_t k = 0; k < r2.size(); ++k) {
      // q = r / h (scalar) and r * (1/h) (vectorised) differ in the last bit: relative to W(0).
      CHECK(W[k] == Approx(kernel->value(std::sqrt(r2[k]))).epsilon(1e-13).margin(1e-13 * W[0]));
      CHECK(F[k] == Approx(kernel->gradient_factor(std::sqrt(r2[k]))).epsilon(1e-12).margin(1e-12 * W[0] / (h * h)));
    }
    CHECK(F[0] == 0.0);
    CHECK(W[63] == 0.0);
  }
}

TEST_CASE("Wendland C2 and quintic spline: central values (Dehnen & Aly 2012, Morris 1996)") {
  const double h = 0.5;
  CHECK(make_kernel("wendland_c2", 2, h)->value(0) == Approx(7.0 / (4.0 * M_PI * h * h)));
  CHECK(make_kernel("wendland_c2", 3, h)->value(0) == Approx(21.0 / (16.0 * M_PI * h * h * h)));
  CHECK(make_kernel("wendland_c2", 2, h)->value(h) == Approx(7.0 / (4.0 * M_PI * h * h) * 0.0625 * 3));
  CHECK(make_kernel("quintic_spline", 2, h)->value(0) == Approx(7.0 / (478.0 * M_PI * h * h) * 66));
  CHECK(make_kernel("quintic_spline", 3, h)->value(0) == Approx(1.0 / (120.0 * M_PI * h * h * h) * 66));
  CHECK(make_kernel("quintic_spline", 2, h)->value(2 * h) == Approx(7.0 / (478.0 * M_PI * h * h)));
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

TEST_CASE("every kernel: compact support at kappa h (2h, 2h, 3h)") {
  const double h = 0.2;
  for (const auto& [name, kappa] : {std::pair{"cubic_spline", 2.0}, {"wendland_c2", 2.0}, {"quintic_spline", 3.0}}) {
    INFO(name);
    auto kernel = make_kernel(name, 2, h);
    CHECK(kernel->support_factor() == kappa);
    CHECK(kernel->value(kappa * h) == 0.0);
    CHECK(kernel->value((kappa + 0.5) * h) == 0.0);
    CHECK(kernel->gradient_factor(kappa * h) == 0.0);
    CHECK(kernel->value(0.9995 * kappa * h) > 0.0);
    CHECK(kernel->gradient_factor(0.9995 * kappa * h) < 0.0);
  }
}

TEST_CASE("every kernel: gradient matches finite differences of W") {
  for (const char* name : kKernels)
  for (int dimension : {2, 3}) {
    const double h = 0.1;
    auto kernel = make_kernel(name, dimension, h);
    for (double q : {0.05, 0.3, 0.7, 0.99, 1.01, 1.4, 1.9, 2.5}) {
      if (q >= kernel->support_factor()) continue;
      INFO(name);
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
