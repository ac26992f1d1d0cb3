#include <catch2/catch.hpp>
#include <cmath>

#include "helpers.hpp"

using namespace sphlab;

TEST_CASE("tait: P = B((rho/rho0)^gamma - 1) with B = c0^2 rho0 / gamma (eq. 26) and its inverse") {
  SceneContext c;
  c.rho0 = 1000;
  c.c0 = 20;
  IssueList issues;
  for (double gamma : {7.0, 1.5}) {
    const json params = resolve_params(Registry::instance().find("equation_of_state", "tait").params,
                                       json{{"gamma", gamma}}, "", issues);
    auto eos = Registry::instance().create<EquationOfState>("equation_of_state", "tait", Params(params), c);
    const double B = 20.0 * 20.0 * 1000.0 / gamma;
    for (double rho : {990.0, 1000.0, 1003.0, 1050.0}) {
      INFO("gamma " << gamma << " rho " << rho);
      CHECK(eos->pressure(rho) == Approx(B * (std::pow(rho / 1000.0, gamma) - 1.0)).margin(1e-9));
      CHECK(eos->density(eos->pressure(rho)) == Approx(rho));
      CHECK(eos->sound_speed(rho) == Approx(20.0 * std::pow(rho / 1000.0, 0.5 * (gamma - 1))));
      double p = 0, s = 0;
      eos->update(&rho, &p, &s, 1);
      CHECK(p == Approx(eos->pressure(rho)).margin(1e-9));
      CHECK(s == Approx(eos->sound_speed(rho)));
    }
    CHECK(eos->sound_speed(1000) == Approx(20.0));
  }
  REQUIRE(issues.empty());
}

TEST_CASE("tait: clamp_negative removes tension only") {
  SceneContext c;
  c.rho0 = 1000;
  c.c0 = 20;
  IssueList issues;
  const json params = resolve_params(Registry::instance().find("equation_of_state", "tait").params,
                                     json{{"clamp_negative", true}}, "", issues);
  auto eos = Registry::instance().create<EquationOfState>("equation_of_state", "tait", Params(params), c);
  CHECK(eos->pressure(990) == 0.0);
  CHECK(eos->pressure(1010) > 0.0);
}
