#include "sphlab/output.hpp"

#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>

#include "helpers.hpp"

using namespace sphlab;

TEST_CASE("VTU output is binary with vector velocity, integer ids and kinds, and parses back exactly") {
  ParticleSet p(2);
  for (const char* name : {"x", "y", "vx", "vy", "rho", "id"}) p.add_field(name);
  p.resize_persistent(3, 1);
  for (std::size_t i = 0; i < 4; ++i) {
    p.field("x")[i] = 0.1 * i;
    p.field("y")[i] = 1.0 / 3.0 - 0.25 * i;
    p.field("vx")[i] = 2.0 * i;
    p.field("vy")[i] = -1.0 / 7.0;
    p.field("rho")[i] = 1000 + i;
    p.field("id")[i] = 10 + i;
  }
  const std::vector<VtuArray> arrays = {{"velocity", VtuArray::Type::float64, {"vx", "vy"}},
                                        {"rho", VtuArray::Type::float64, {"rho"}},
                                        {"id", VtuArray::Type::int64, {"id"}},
                                        {"kind", VtuArray::Type::kind, {}}};
  const std::string text = vtu_text(p, 4, arrays);
  CHECK_THAT(text, Catch::Contains("<AppendedData encoding=\"raw\">"));
  CHECK_THAT(text, Catch::Contains("Name=\"velocity\" NumberOfComponents=\"3\""));
  CHECK(text.size() < 4 * (3 * 8 + 3 * 8 + 8 + 8 + 1 + 8 + 8 + 1) + 2000);  // binary: bytes per value, not digits
  const VtuData data = parse_vtu(text);
  REQUIRE(data.points.size() == 12);
  CHECK(data.at("velocity").components == 3);
  CHECK(data.at("id").type == "Int64");
  CHECK(data.at("kind").type == "UInt8");
  for (std::size_t i = 0; i < 4; ++i) {
    CHECK(data.points[3 * i] == p.field("x")[i]);  // bit for bit
    CHECK(data.points[3 * i + 1] == p.field("y")[i]);
    CHECK(data.points[3 * i + 2] == 0.0);
    CHECK(data.array("velocity")[3 * i] == p.field("vx")[i]);
    CHECK(data.array("velocity")[3 * i + 1] == p.field("vy")[i]);
    CHECK(data.array("velocity")[3 * i + 2] == 0.0);
    CHECK(data.array("rho")[i] == p.field("rho")[i]);
    CHECK(data.array("id")[i] == 10 + i);
    CHECK(data.array("kind")[i] == (i < 3 ? 0 : 1));  // three fluid, one wall particle
  }
  CHECK_THROWS(data.array("acceleration"));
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
