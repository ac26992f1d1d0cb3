#include "sphlab/params.hpp"

#include <catch2/catch.hpp>

using namespace sphlab;

namespace {
const std::vector<ParamSpec> specs = {
    ParamSpec::number("alpha", 0.06, 0.0, 10.0, "-", "linear coefficient"),
    ParamSpec::positive("dt", nullptr, "s", "time step").must_be_given(),
    ParamSpec::integer("points", 10, 2, 100, "sample count"),
    ParamSpec::choice("slip", "no_slip", {"no_slip", "free_slip"}, "wall slip"),
    ParamSpec::boolean("flag", false, "a switch"),
};
}

TEST_CASE("defaults are filled in and given values kept") {
  IssueList issues;
  const json r = resolve_params(specs, json{{"type", "x"}, {"dt", 1e-4}, {"alpha", 0.5}}, "/m", issues);
  REQUIRE(issues.empty());
  CHECK(r["type"] == "x");
  CHECK(r["alpha"] == 0.5);
  CHECK(r["points"] == 10);
  CHECK(r["slip"] == "no_slip");
  CHECK(r["flag"] == false);
}

TEST_CASE("every problem of a parameter object is reported with its pointer") {
  IssueList issues;
  resolve_params(specs, json{{"alhpa", 1}, {"points", 2.5}, {"slip", "noslip"}, {"flag", 1}}, "/m", issues);
  std::vector<std::string> pointers;
  for (const auto& i : issues.items()) pointers.push_back(i.pointer);
  CHECK(pointers == std::vector<std::string>{"/m/alhpa", "/m/dt", "/m/points", "/m/slip", "/m/flag"});
  CHECK_THAT(issues.items()[0].message, Catch::Contains("did you mean 'alpha'"));
  CHECK_THAT(issues.items()[1].message, Catch::Contains("missing required parameter 'dt'"));
  CHECK_THAT(issues.items()[2].message, Catch::Contains("expected integer"));
  CHECK_THAT(issues.items()[3].message, Catch::Contains("did you mean 'no_slip'"));
  CHECK_THAT(issues.items()[4].message, Catch::Contains("expected boolean"));
}

TEST_CASE("ranges are enforced including exclusive lower bounds") {
  IssueList issues;
  resolve_params(specs, json{{"dt", 0.0}, {"alpha", 11.0}, {"points", 1}}, "/m", issues);
  REQUIRE(issues.items().size() == 3);
  CHECK(issues.items()[0].pointer == "/m/alpha");
  CHECK_THAT(issues.items()[0].message, Catch::Contains("out of range [0, 10]"));
  CHECK(issues.items()[1].pointer == "/m/dt");
  CHECK_THAT(issues.items()[1].message, Catch::Contains("(0, inf)"));
  CHECK(issues.items()[2].pointer == "/m/points");
}

TEST_CASE("edit distance and did-you-mean") {
  CHECK(edit_distance("kitten", "sitting") == 3);
  CHECK(did_you_mean("xsp", {"xsph", "monaghan_artificial"}) == "; did you mean 'xsph'?");
  CHECK(did_you_mean("completely_different", {"xsph"}).empty());
}
