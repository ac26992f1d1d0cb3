// Pair terms against the paper's formulas evaluated directly on three particles (no walls,
// no gravity): continuity (eq. 18), pressure gradient (eq. 21), artificial viscosity (eq. 22),
// XSPH (eq. 29); laminar viscosity (Morris 1997, Lo & Shao 2002) and delta-SPH density
// diffusion (Molteni & Colagrossi 2009, Fourtakas et al. 2019); the Riemann-solver pressure
// gradient and continuity (Zhang, Hu & Adams 2017).
#include <catch2/catch.hpp>
#include <cmath>

#include "helpers.hpp"

using namespace sphlab;

namespace {

struct Particle {
  double x, y, u, v, rho;
};
const std::vector<Particle> kParticles = {
    {0.50, 0.50, 0.3, -0.1, 1001.0}, {0.52, 0.51, -0.2, 0.05, 998.0}, {0.49, 0.53, 0.1, 0.4, 1003.0}};
constexpr double kDx = 0.02, kH = 1.3 * kDx, kC0 = 20.0, kRho0 = 1000.0, kMass = kRho0 * kDx * kDx;

double cubic_w(double r) {
  const double q = r / kH, s = 10.0 / (7.0 * M_PI * kH * kH);
  return q < 1 ? s * (1 - 1.5 * q * q + 0.75 * q * q * q) : q < 2 ? s * 0.25 * std::pow(2 - q, 3) : 0.0;
}
double cubic_dw(double r) {
  const double q = r / kH, s = 10.0 / (7.0 * M_PI * kH * kH);
  return q < 1 ? s * (-3 * q + 2.25 * q * q) / kH : q < 2 ? -0.75 * s * (2 - q) * (2 - q) / kH : 0.0;
}
double tait(double rho) { return kC0 * kC0 * kRho0 / 7.0 * (std::pow(rho / kRho0, 7) - 1); }
double sound(double rho) { return kC0 * std::pow(rho / kRho0, 3); }

std::unique_ptr<Simulation> three_particles(const json& viscosity, const json& diffusion = json::array(),
                                            double gravity = 0.0, const json& models = json::object(),
                                            const std::string& pair_sweep = "auto") {
  json scene = test::small_scene();
  scene["run"]["pair_sweep"] = pair_sweep;
  scene["domain"]["walls"] = json::array();
  scene["material"] = {{"gravity", {0, gravity}}, {"c0", kC0}};
  scene["fluid"][0] = {{"min", {0.4, 0.4}}, {"max", {0.46, 0.42}}, {"spacing", kDx}};
  scene["models"]["viscosity"] = viscosity;
  scene["models"]["density_diffusion"] = diffusion;
  for (const auto& [slot, selection] : models.items()) scene["models"][slot] = selection;
  auto s = test::make_simulation(scene);
  auto& p = s->particles();
  for (std::size_t i = 0; i < 3; ++i) {
    p.field("x")[i] = kParticles[i].x;
    p.field("y")[i] = kParticles[i].y;
    p.field("vx")[i] = kParticles[i].u;
    p.field("vy")[i] = kParticles[i].v;
    p.field("rho")[i] = kParticles[i].rho;
  }
  s->refresh();
  s->compute_rates();
  return s;
}

/// Direct evaluation of the paper's sums for particle i.
struct Expected {
  double drho = 0, ax = 0, ay = 0, cx = 0, cy = 0;
};
Expected expected(std::size_t i, double alpha, double epsilon) {
  Expected e;
  const Particle& a = kParticles[i];
  for (std::size_t j = 0; j < 3; ++j) {
    if (j == i) continue;
    const Particle& b = kParticles[j];
    const double dx = a.x - b.x, dy = a.y - b.y, r = std::hypot(dx, dy);
    const double gx = cubic_dw(r) * dx / r, gy = cubic_dw(r) * dy / r;
    const double du = a.u - b.u, dv = a.v - b.v;
    e.drho += a.rho * kMass / b.rho * (du * gx + dv * gy);
    double pi = 0;
    const double vx = du * dx + dv * dy;
    if (vx < 0) {
      const double phi = kH * vx / (r * r + 0.01 * kH * kH);
      pi = -alpha * 0.5 * (sound(a.rho) + sound(b.rho)) * phi / (0.5 * (a.rho + b.rho));
    }
    const double s = kMass * (tait(a.rho) / (a.rho * a.rho) + tait(b.rho) / (b.rho * b.rho) + pi);
    e.ax -= s * gx;
    e.ay -= s * gy;
    e.cx -= epsilon * kMass / b.rho * du * cubic_w(r);
    e.cy -= epsilon * kMass / b.rho * dv * cubic_w(r);
  }
  return e;
}

}  // namespace

TEST_CASE("continuity and symmetric pressure gradient match eqs. 18 and 21") {
  auto s = three_particles(json::array());
  const auto& p = s->particles();
  for (std::size_t i = 0; i < 3; ++i) {
    const Expected e = expected(i, 0.0, 0.0);
    INFO("particle " << i);
    CHECK(p.field("drho")[i] == Approx(e.drho).epsilon(1e-10));
    CHECK(p.field("ax")[i] == Approx(e.ax).epsilon(1e-10));
    CHECK(p.field("ay")[i] == Approx(e.ay).epsilon(1e-10));
  }
}

TEST_CASE("Monaghan artificial viscosity matches eq. 22 and acts only on approaching pairs") {
  auto s = three_particles({{{"type", "monaghan_artificial"}, {"alpha", 0.5}}});
  const auto& p = s->particles();
  bool some_viscous = false;
  for (std::size_t i = 0; i < 3; ++i) {
    const Expected with = expected(i, 0.5, 0.0), without = expected(i, 0.0, 0.0);
    some_viscous |= std::abs(with.ax - without.ax) > 1e-6;
    CHECK(p.field("ax")[i] == Approx(with.ax).epsilon(1e-10));
    CHECK(p.field("ay")[i] == Approx(with.ay).epsilon(1e-10));
  }
  CHECK(some_viscous);
}

TEST_CASE("XSPH (eq. 29) corrects the position velocity only and combines with viscosity") {
  auto s = three_particles({{{"type", "monaghan_artificial"}, {"alpha", 0.5}}, {{"type", "xsph"}, {"epsilon", 0.3}}});
  const auto& p = s->particles();
  for (std::size_t i = 0; i < 3; ++i) {
    const Expected e = expected(i, 0.5, 0.3);
    CHECK(p.field("vcorr_x")[i] == Approx(e.cx).epsilon(1e-10));
    CHECK(p.field("vcorr_y")[i] == Approx(e.cy).epsilon(1e-10));
    CHECK(p.field("ax")[i] == Approx(e.ax).epsilon(1e-10));  // forces unchanged by XSPH
  }
}

TEST_CASE("a scene without XSPH has no position-correction fields") {
  auto s = three_particles(json::array());
  CHECK_FALSE(s->particles().has_field("vcorr_x"));
  CHECK_FALSE(s->particles().has_field("c"));  // no viscosity, no sound-speed field
}

TEST_CASE("laminar viscosity matches Morris et al. (1997) and Lo & Shao (2002)") {
  const double nu = 0.05, eta2 = 0.01 * kH * kH;
  for (const char* form : {"morris", "lo_shao"}) {
    INFO(form);
    auto s = three_particles({{{"type", "laminar"}, {"nu", nu}, {"form", form}}});
    const auto& p = s->particles();
    for (std::size_t i = 0; i < 3; ++i) {
      const Expected inviscid = expected(i, 0.0, 0.0);
      double ax = inviscid.ax, ay = inviscid.ay;
      const Particle& a = kParticles[i];
      for (std::size_t j = 0; j < 3; ++j) {
        if (j == i) continue;
        const Particle& b = kParticles[j];
        const double dx = a.x - b.x, dy = a.y - b.y, r = std::hypot(dx, dy);
        const double x_dot_grad = cubic_dw(r) * r;  // x_ij . grad_i W_ij
        const double factor = std::string(form) == "morris" ? (a.rho + b.rho) / (a.rho * b.rho) : 4.0 / (a.rho + b.rho);
        const double c = kMass * nu * factor * x_dot_grad / (r * r + eta2);
        ax += c * (a.u - b.u);
        ay += c * (a.v - b.v);
      }
      CHECK(p.field("ax")[i] == Approx(ax).epsilon(1e-10));
      CHECK(p.field("ay")[i] == Approx(ay).epsilon(1e-10));
      CHECK(std::abs(ax - inviscid.ax) > 1e-6);
    }
  }
}

TEST_CASE("delta-SPH diffusion matches Molteni & Colagrossi (2009) and the Fourtakas et al. (2019) correction") {
  const double delta = 0.2, g = -9.81, eta2 = 0.01 * kH * kH;
  for (const char* form : {"molteni_colagrossi", "fourtakas"}) {
    INFO(form);
    const bool fourtakas = std::string(form) == "fourtakas";
    auto with = three_particles(json::array(), {{{"type", "delta_sph"}, {"delta", delta}, {"form", form}}}, g);
    auto without = three_particles(json::array(), json::array(), g);
    for (std::size_t i = 0; i < 3; ++i) {
      const Particle& a = kParticles[i];
      double diffusion = 0;
      for (std::size_t j = 0; j < 3; ++j) {
        if (j == i) continue;
        const Particle& b = kParticles[j];
        const double dx = a.x - b.x, dy = a.y - b.y, r = std::hypot(dx, dy);
        // rho_j^H - rho_i^H = rho0 g . (x_j - x_i) / c0^2
        const double hydrostatic = fourtakas ? kRho0 * g * (b.y - a.y) / (kC0 * kC0) : 0.0;
        const double psi_dot_grad = 2 * (b.rho - a.rho - hydrostatic) * -(cubic_dw(r) * r) / (r * r + eta2);
        diffusion += delta * kH * kC0 * psi_dot_grad * kMass / b.rho;
      }
      const double added = with->particles().field("drho")[i] - without->particles().field("drho")[i];
      CHECK(added == Approx(diffusion).epsilon(1e-8));
      CHECK(std::abs(diffusion) > 1e-3);
    }
  }
}

TEST_CASE(
    "Riemann pressure gradient and continuity match Zhang, Hu & Adams (2017) eqs. 6-9 and 11, per particle and each "
    "pair once") {
  const double g = -9.81;
  for (const double eta : {0.0, 3.0, 1e6})
    for (const bool hydrostatic_correction : {true, false})
      for (const char* pair_sweep : {"per_particle", "each_pair_once"}) {
        INFO("eta " << eta << ", hydrostatic correction " << hydrostatic_correction << ", " << pair_sweep);
        auto s = three_particles(
            json::array(), json::array(), g,
            {{"pressure_gradient", {{"type", "riemann"}, {"eta", eta}}},
             {"density_rate", {{"type", "riemann"}, {"hydrostatic_correction", hydrostatic_correction}}}},
            pair_sweep);
        REQUIRE(s->pairs_once() == (std::string(pair_sweep) == "each_pair_once"));
        const auto& p = s->particles();
        double momentum_x = 0, momentum_y = 0;
        bool some_dissipation = false;
        for (std::size_t i = 0; i < 3; ++i) {
          const Particle& a = kParticles[i];
          double drho = 0, ax = 0, ay = g;
          for (std::size_t j = 0; j < 3; ++j) {
            if (j == i) continue;
            const Particle& b = kParticles[j];
            const double r = std::hypot(b.x - a.x, b.y - a.y), ex = (b.x - a.x) / r, ey = (b.y - a.y) / r;
            const double u_left = a.u * ex + a.v * ey, u_right = b.u * ex + b.v * ey;  // eq. 6
            const double rho_mean = 0.5 * (a.rho + b.rho);
            const double difference =
                tait(a.rho) - tait(b.rho) - (hydrostatic_correction ? kRho0 * g * (a.y - b.y) : 0);
            const double u_star = 0.5 * (u_left + u_right) + difference / (2 * rho_mean * kC0);  // eq. 7
            const double beta = std::min(eta * std::max(u_left - u_right, 0.0), kC0);            // eq. 11
            const double p_star = 0.5 * (tait(a.rho) + tait(b.rho)) + 0.5 * beta * rho_mean * (u_left - u_right);
            some_dissipation |= beta > 0;
            const double gx = cubic_dw(r) * -ex, gy = cubic_dw(r) * -ey;  // grad_i W_ij
            // eq. 8, v* = U* e + (vbar - Ubar e): only its normal part meets grad W
            const double v_star_x = u_star * ex + 0.5 * (a.u + b.u) - 0.5 * (u_left + u_right) * ex;
            const double v_star_y = u_star * ey + 0.5 * (a.v + b.v) - 0.5 * (u_left + u_right) * ey;
            drho += 2 * a.rho * kMass / b.rho * ((a.u - v_star_x) * gx + (a.v - v_star_y) * gy);
            ax -= 2 * kMass * p_star / (a.rho * b.rho) * gx;  // eq. 9
            ay -= 2 * kMass * p_star / (a.rho * b.rho) * gy;
          }
          CHECK(p.field("drho")[i] == Approx(drho).epsilon(1e-10));
          CHECK(p.field("ax")[i] == Approx(ax).epsilon(1e-10));
          CHECK(p.field("ay")[i] == Approx(ay).epsilon(1e-10));
          momentum_x += kMass * p.field("ax")[i];
          momentum_y += kMass * (p.field("ay")[i] - g);
        }
        CHECK(some_dissipation == (eta > 0));
        // P* is symmetric in i and j: the pressure forces cancel pair by pair.
        CHECK(std::abs(momentum_x) < 1e-12 * kMass * 1e4);
        CHECK(std::abs(momentum_y) < 1e-12 * kMass * 1e4);
      }
}
