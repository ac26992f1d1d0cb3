#include "sphlab/output.hpp"

#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>

#include "helpers.hpp"

using namespace sphlab;

TEST_CASE("VTU output parses back to the same points and fields") {
  ParticleSet p(3);
  for (const char* name : {"x", "y", "z", "rho", "p"}) p.add_field(name);
  p.resize_persistent(4);
  for (std::size_t i = 0; i < 4; ++i) {
    p.field("x")[i] = 0.1 * i;
    p.field("y")[i] = -0.25 * i;
    p.field("z")[i] = 1.0 / 3.0 + i;
    p.field("rho")[i] = 1000 + i;
    p.field("p")[i] = -5.5 * i;
  }
  const VtuData data = parse_vtu(vtu_text(p, 4, {"rho", "p"}));
  REQUIRE(data.points.size() == 12);
  for (std::size_t i = 0; i < 4; ++i) {
    CHECK(data.points[3 * i] == Approx(p.field("x")[i]).margin(1e-12));
    CHECK(data.points[3 * i + 1] == Approx(p.field("y")[i]).margin(1e-12));
    CHECK(data.points[3 * i + 2] == Approx(p.field("z")[i]).epsilon(1e-9));
    CHECK(data.array("rho")[i] == Approx(1000 + i));
    CHECK(data.array("p")[i] == Approx(-5.5 * i).margin(1e-12));
  }
  CHECK_THROWS(data.array("velocity"));
}

TEST_CASE("atomic writes leave no temporary file and replace old content") {
  const auto folder = test::fresh_folder("atomic");
  std::filesystem::create_directories(folder);
  write_file_atomic(folder / "a.txt", "first");
  write_file_atomic(folder / "a.txt", "second");
  std::ifstream in(folder / "a.txt");
  std::stringstream s;
  s << in.rdbuf();
  CHECK(s.str() == "second");
  CHECK(std::distance(std::filesystem::directory_iterator(folder), std::filesystem::directory_iterator()) == 1);
}

TEST_CASE("CSV series keep a header and every appended row") {
  const auto folder = test::fresh_folder("csv");
  std::filesystem::create_directories(folder);
  CsvSeries series(folder / "s.csv", {"t", "value"});
  series.append({0.0, 1.5});
  series.append({0.1, -2.0});
  CHECK_THROWS(series.append({1.0}));
  std::ifstream in(folder / "s.csv");
  std::stringstream s;
  s << in.rdbuf();
  CHECK(s.str() == "t,value\n0,1.5\n0.1,-2\n");
}
