// One simulation over several MPI ranks (issue 15) against the same scene in one process:
// the particles, matched by id, must be bit-identical after 200 steps on 1 to 4 ranks, the
// observers' series equal to 1e-12, with the per-particle pair sweep (each pair once sums
// over halos in another order on another rank count, so auto does not select it on ranks). Registered when the build
// has MPI (label "mpi"); the ranks are oversubscribed on small machines, which costs time, not correctness.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>

#include "helpers.hpp"
#include "sphlab/output.hpp"

using namespace sphlab;

namespace {

/// A run that hangs (ranks waiting on each other) fails the test after 5 minutes instead. Under
/// AddressSanitizer, OpenMPI's own allocations at MPI_Init are not ours to report as leaks.
std::string mpirun(int ranks) {
  return "timeout 300 env ASAN_OPTIONS=detect_leaks=0 mpirun --allow-run-as-root --oversubscribe -np " +
         std::to_string(ranks) + " ";
}

/// The last VTU frame a run wrote, by particle id: position and every array.
std::map<long, std::vector<double>> last_frame(const std::filesystem::path& run) {
  std::filesystem::path last;
  for (const auto& entry : std::filesystem::directory_iterator(run / "particles"))
    if (entry.path().extension() == ".vtu" && entry.path() > last) last = entry.path();
  const VtuData frame = parse_vtu(test::read_text(last));
  const auto& ids = frame.array("id");
  std::map<long, std::vector<double>> particles;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    std::vector<double> values(frame.points.begin() + 3 * i, frame.points.begin() + 3 * i + 3);
    for (const auto& array : frame.arrays)
      for (int c = 0; c < array.components; ++c) values.push_back(array.values[i * array.components + c]);
    particles[std::lround(ids[i])] = values;
  }
  return particles;
}

/// Runs `scene` for 200 steps in one process and on 1..4 ranks and compares them.
void check_ranks_match_one_process(const std::string& scene, const std::string& settings,
                                   const std::vector<std::string>& series) {
  const std::string arguments = std::string(SPHLAB_SOURCE_DIR) + "/scenes/" + scene + " " + settings +
                                " --set run.pair_sweep=per_particle --threads 1 --no-progress -q --out ";
  const auto single = test::fresh_folder("single_" + scene);
  const auto serial = test::run_sphlab("run " + arguments + single.string());
  INFO(serial.output);
  REQUIRE((serial.exit_code == 0 || serial.exit_code == kExitUnstable));  // breaches are compared too
  const json serial_summary = json::parse(test::read_text(single / "run_summary.json"));
  const auto expected = last_frame(single);
  REQUIRE(expected.size() > 100);
  for (int ranks = 1; ranks <= 4; ++ranks) {
    const auto folder = test::fresh_folder("ranks" + std::to_string(ranks) + "_" + scene);
    const auto run = test::run_command(mpirun(ranks) + SPHLAB_BINARY + " run " + arguments + folder.string());
    INFO(ranks << " ranks: " << run.output);
    REQUIRE(run.exit_code == serial.exit_code);
    const auto actual = last_frame(folder);
    REQUIRE(actual.size() == expected.size());
    std::size_t differing = 0;
    for (const auto& [id, values] : expected) {
      const auto it = actual.find(id);
      if (it == actual.end() || it->second != values) ++differing;
    }
    CHECK(differing == 0);  // bit for bit, every field of every particle
    for (const auto& file : series) {
      const auto a = test::read_csv_columns(single / file), b = test::read_csv_columns(folder / file);
      REQUIRE(a.size() == b.size());
      for (const auto& [column, values] : a) {
        REQUIRE(b.at(column).size() == values.size());
        for (std::size_t k = 0; k < values.size(); ++k)
          CHECK(std::abs(b.at(column)[k] - values[k]) <= 1e-12 * std::max(1.0, std::abs(values[k])));
      }
    }
    const json summary = json::parse(test::read_text(folder / "run_summary.json"));
    for (const char* key : {"fluid_particles", "escaped_particles", "steps", "verdict"})
      CHECK(summary[key] == serial_summary[key]);
    CHECK(summary["breaches"].size() == serial_summary["breaches"].size());
    if (ranks > 1) {
      CHECK(summary["ranks"]["ranks"] == ranks);
      CHECK(summary["ranks"]["halo_particles_per_rank_mean"].get<double>() > 0);
    }
  }
}

}  // namespace

// To t = 0.3 s (3000 steps): the collapse moves the cuts and particles migrate between ranks.
TEST_CASE("mpi: the paper's 2D dam break on 1-4 ranks gives the particles of one process, bit for bit", "[mpi]") {
  check_ranks_match_one_process("dam_break_paper_800_alpha0.06.json",
                                "--set run.t_end=0.3 --set output.interval=0.1 --set run.monitor.action=record",
                                {"energy.csv", "mean_density.csv", "surge_front.csv", "wall_force_right.csv"});
}

TEST_CASE("mpi: the hydrostatic tank on 1-4 ranks gives the particles of one process, bit for bit", "[mpi]") {
  check_ranks_match_one_process(
      "hydrostatic_tank.json",
      "--set run.t_end=0.04 --set output.interval=0.02 --set 'output.formats=[\"vtu\"]' --set "
      "'models.observers=[\"energy\",\"mean_density\",{\"type\":\"snapshots\",\"every\":0.02}]'",
      {"energy.csv", "mean_density.csv"});
}

TEST_CASE("mpi: the 3D dam break with a box, wall particles, on 1-4 ranks gives the particles of one process",
          "[mpi]") {
  // Snapshots every 0.02 s (the scene's 0.05 would leave only the initial frame to compare).
  check_ranks_match_one_process("dam_break_3d_box_obstacle.json",
                                "--set run.t_end=0.04 --set output.interval=0.02 --set fluid.0.spacing=0.1 "
                                "--set 'fluid.0.max=[3.22,0.6,1.0]' --set 'models.observers=[\"mean_density\","
                                "\"energy\",{\"type\":\"snapshots\",\"every\":0.02}]'",
                                {"energy.csv", "mean_density.csv"});
}

TEST_CASE("mpi: resume continues on the same rank count and refuses another", "[mpi]") {
  const std::string scene = std::string(SPHLAB_SOURCE_DIR) + "/scenes/dam_break_paper_800_alpha0.06.json";
  const std::string settings = " --threads 1 --no-progress -q --set output.interval=0.01 --set run.t_end=";
  const auto whole = test::fresh_folder("mpi_whole"), split = test::fresh_folder("mpi_split");
  REQUIRE(test::run_command(mpirun(2) + SPHLAB_BINARY + " run " + scene + settings + "0.02 --out " + whole.string())
              .exit_code == 0);
  REQUIRE(test::run_command(mpirun(2) + SPHLAB_BINARY + " run " + scene + settings + "0.01 --out " + split.string())
              .exit_code == 0);
  CHECK(std::filesystem::exists(split / "checkpoint.rank-1.bin"));
  const auto other = test::run_command(mpirun(3) + SPHLAB_BINARY + " run --resume " + split.string() +
                                       " --threads 1 -q --set run.t_end=0.02");
  CHECK(other.exit_code == kExitBadInput);
  CHECK_THAT(other.output, Catch::Contains("no checkpoint.rank-2.bin") || Catch::Contains("2 ranks, resumed on 3"));
  {  // a rank's checkpoint of another step (a run killed between the ranks' writes) is refused
    const auto mixed = test::fresh_folder("mpi_mixed");
    std::filesystem::copy(split, mixed);
    std::filesystem::copy_file(whole / "checkpoint.rank-1.bin", mixed / "checkpoint.rank-1.bin",
                               std::filesystem::copy_options::overwrite_existing);
    const auto r = test::run_command(mpirun(2) + SPHLAB_BINARY + " run --resume " + mixed.string() +
                                     " --threads 1 -q --set run.t_end=0.02");
    CHECK(r.exit_code == kExitBadInput);
    CHECK_THAT(r.output, Catch::Contains("checkpoints are of different steps"));
    std::filesystem::remove(mixed / "checkpoint.rank-1.bin");  // one rank without its file
    const auto missing = test::run_command(mpirun(2) + SPHLAB_BINARY + " run --resume " + mixed.string() +
                                           " --threads 1 -q --set run.t_end=0.02");
    CHECK(missing.exit_code == kExitBadInput);
    CHECK_THAT(missing.output, Catch::Contains("another rank's checkpoint cannot be read"));
  }
  {  // slabs cut on cells of another size (a checkpoint of a build before run.cell_size) are refused
    const auto other_cells = test::fresh_folder("mpi_other_cells");
    std::filesystem::copy(split, other_cells);
    json resolved = json::parse(test::read_text(other_cells / "scene.resolved.json"));
    resolved["run"]["cell_size"] = "support/2";
    std::ofstream(other_cells / "scene.resolved.json") << resolved.dump(2);
    const auto r = test::run_command(mpirun(2) + SPHLAB_BINARY + " run --resume " + other_cells.string() +
                                     " --threads 1 -q --set run.t_end=0.02");
    CHECK(r.exit_code == kExitBadInput);
    CHECK_THAT(r.output, Catch::Contains("are not slabs of this run's grid") && Catch::Contains("run.cell_size"));
  }
  const auto resumed = test::run_command(mpirun(2) + SPHLAB_BINARY + " run --resume " + split.string() +
                                         " --threads 1 -q --set run.t_end=0.02");
  INFO(resumed.output);
  REQUIRE(resumed.exit_code == 0);
  CHECK(last_frame(split) == last_frame(whole));
  CHECK(test::read_text(split / "energy.csv") == test::read_text(whole / "energy.csv"));
  // run.pair_sweep auto: on 2 ranks, the per-particle sweep, with the reason in the summary
  const json summary = json::parse(test::read_text(whole / "run_summary.json"));
  CHECK_THAT(summary["pair_sweep"].get<std::string>(), Catch::StartsWith("per_particle (the run is on 2 ranks"));
}

TEST_CASE("mpi: bad input on every rank is one clear error and exit code 2", "[mpi]") {
  const auto folder = test::fresh_folder("mpi_bad");
  const auto r = test::run_command(mpirun(2) + SPHLAB_BINARY + " run " + SPHLAB_SOURCE_DIR +
                                   "/scenes/taylor_green_re100.json --threads 1 -q --out " + folder.string());
  CHECK(r.exit_code == kExitBadInput);
  CHECK_THAT(r.output, Catch::Contains("error at /domain/periodic") || Catch::Contains("does not run over several"));
  CHECK(!std::filesystem::exists(folder / "run_summary.json"));
  const auto once = test::run_command(mpirun(2) + SPHLAB_BINARY + " run " + SPHLAB_SOURCE_DIR +
                                      "/scenes/hydrostatic_tank.json --set run.pair_sweep=each_pair_once --threads 1 "
                                      "-q --out " +
                                      folder.string());
  CHECK(once.exit_code == kExitBadInput);
  CHECK_THAT(once.output, Catch::Contains("error at /run/pair_sweep") && Catch::Contains("2 ranks"));
  // Too many ranks for the slabs: refused with the most the grid allows and the smaller cells
  // (run.cell_size) that allow more; hydrostatic_tank has 22 columns of cells of R in 2D.
  const std::string tank = std::string(SPHLAB_SOURCE_DIR) +
                           "/scenes/hydrostatic_tank.json --threads 1 -q --set run.t_end=0.002 "
                           "--set output.interval=0.002 --out ";
  const auto many =
      test::run_command(mpirun(5) + SPHLAB_BINARY + " run " + tank + test::fresh_folder("mpi_ranks_refused").string());
  CHECK(many.exit_code == kExitBadInput);
  CHECK_THAT(many.output, Catch::Contains("too short for 5 slabs") && Catch::Contains("at most 4 ranks") &&
                              Catch::Contains("run.cell_size"));
  const auto smaller =
      test::run_command(mpirun(5) + SPHLAB_BINARY + " run " + tank +
                        test::fresh_folder("mpi_ranks_smaller_cells").string() + " --set run.cell_size=support/2");
  INFO(smaller.output);
  CHECK(smaller.exit_code == 0);
  const auto study = test::run_command(mpirun(2) + SPHLAB_BINARY + " study x.json");
  CHECK(study.exit_code == kExitBadInput);
  CHECK_THAT(study.output, Catch::Contains("not under mpirun"));
}
