#pragma once
// Shared test helpers: a small valid scene and a way to run the sphlab binary.
#include <omp.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "sphlab/scene.hpp"
#include "sphlab/simulation.hpp"

namespace sphlab::test {

/// Sets the OpenMP thread count for a scope and restores the previous one at its end (also
/// when a REQUIRE fails inside it).
class ScopedThreads {
 public:
  explicit ScopedThreads(int threads) : previous_(omp_get_max_threads()) { omp_set_num_threads(threads); }
  ~ScopedThreads() { omp_set_num_threads(previous_); }
  ScopedThreads(const ScopedThreads&) = delete;
  ScopedThreads& operator=(const ScopedThreads&) = delete;

 private:
  int previous_;
};

/// A valid 2D scene: 0.2 x 0.2 block (dx 0.02) in a 1 x 1 tank with walls left, right, bottom.
inline json small_scene() {
  return json::parse(R"({
    "name": "small", "dimension": 2,
    "domain": {"min": [0, 0], "max": [1, 1], "walls": ["left", "right", "bottom"]},
    "fluid": [{"min": [0, 0], "max": [0.2, 0.2], "spacing": 0.02}],
    "models": {"viscosity": [{"type": "monaghan_artificial", "alpha": 0.06}]},
    "run": {"t_end": 0.05, "time_step": {"type": "fixed", "dt": 1e-4}}
  })");
}

/// Builds and initialises a simulation from a raw scene.
inline std::unique_ptr<Simulation> make_simulation(const json& raw) {
  auto simulation = std::make_unique<Simulation>(resolve_scene(raw));
  simulation->initialise();
  return simulation;
}

struct CommandResult {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr
};

/// One neighbour of a fluid particle as the solver's sweep sees it.
struct SweptPair {
  std::uint32_t j;
  double W, F;
};
/// The neighbour rows of all fluid particles from the solver's own sweep (grid and kernel).
inline std::vector<std::vector<SweptPair>> swept_neighbours(const Simulation& s) {
  std::vector<std::vector<SweptPair>> rows(s.particles().fluid_count());
  SweepScratch scratch;
  sweep_pairs(s.grid(), s.particles(), 0, s.particles().fluid_count(), s.context().support_radius, s.kernel(), false,
              scratch, [&](const PairBlock& block) {
                for (std::size_t i = block.first; i < block.last; ++i)
                  for (std::uint32_t k = block.begin(i); k < block.end(i); ++k)
                    rows[i].push_back({block.j[k], block.W[k], block.F[k]});
              });
  return rows;
}

/// Runs a shell command line, stdout and stderr together.
inline CommandResult run_command(const std::string& line) {
  const std::string command = "(" + line + ") 2>&1";
  CommandResult result;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr) result.output += buffer.data();
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

/// Runs the sphlab binary with `arguments` (a shell-quoted string).
inline CommandResult run_sphlab(const std::string& arguments) {
  return run_command(std::string(SPHLAB_BINARY) + " " + arguments);
}

/// This test process's scratch folder (unique per process, so concurrent test runs never share
/// files), removed when the process ends.
inline const std::filesystem::path& scratch_root() {
  struct Root {
    std::filesystem::path path = std::filesystem::temp_directory_path() / ("sphlab_test_" + std::to_string(::getpid()));
    ~Root() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Root root;
  return root.path;
}

/// A fresh empty folder path (not created) in the scratch folder.
inline std::filesystem::path fresh_folder(const std::string& name) {
  std::filesystem::create_directories(scratch_root());
  const auto path = scratch_root() / name;
  std::filesystem::remove_all(path);
  return path;
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs(text.c_str(), f);
  std::fclose(f);
}

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The columns of a CSV series written by an observer (header row, then numbers), by name
/// without the unit ("t [s]" is "t").
inline std::map<std::string, std::vector<double>> read_csv_columns(const std::filesystem::path& path) {
  std::istringstream lines(read_text(path));
  std::string header;
  std::getline(lines, header);
  std::vector<std::string> names;
  std::stringstream cells(header);
  for (std::string name; std::getline(cells, name, ',');) names.push_back(name.substr(0, name.find(" [")));
  std::map<std::string, std::vector<double>> columns;
  for (std::string line; std::getline(lines, line);) {
    std::stringstream values(line);
    std::size_t k = 0;
    for (std::string v; std::getline(values, v, ',') && k < names.size(); ++k)
      columns[names[k]].push_back(std::stod(v));
  }
  return columns;
}

/// Writes a scene to a fresh folder and returns the file's path.
inline std::filesystem::path write_scene(const std::string& name, const json& scene) {
  const std::filesystem::path folder = fresh_folder("scenes_" + name);
  std::filesystem::create_directories(folder);
  const std::filesystem::path path = folder / (name + ".json");
  write_text(path, scene.dump(2));
  return path;
}

}  // namespace sphlab::test
