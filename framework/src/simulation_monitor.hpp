#pragma once
// The stability monitor's state and the phase clock (private to the engine: simulation*.cpp).
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "sphlab/simulation.hpp"

namespace sphlab {

/// Phase timing of the engine (PhaseTimes).
using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Stability monitor: cheap checks on every step (NaN/Inf, density band, speed, leaving the
// domain, total energy rising); the first breach of each criterion is recorded.
struct Simulation::Monitor {
  struct Breach {
    std::string criterion;
    std::string detail;
    double time = 0;
    std::size_t step = 0;
    std::size_t particle = 0;
    std::array<double, 3> position{0, 0, 0};
    std::size_t neighbours = 0;
  };
  double density_band = 0.2;
  double speed_limit = 0;
  double energy_rise = 0.01;
  bool stop_on_breach = true;
  std::vector<std::string> stop_on;  ///< criteria that stop the run in stop mode
  double initial_energy = 0;
  double initial_potential = 0;
  std::vector<Breach> breaches;
  /// A left_domain breach of this step, recorded once the step's refresh has rebuilt the grid
  /// around where the particle left (Simulation::advance).
  std::optional<Breach> pending_escape;

  /// The record of a breach at particle i of `p` (none for i past the persistent particles),
  /// without its neighbour count.
  static Breach breach_at(const ParticleSet& p, const std::string& criterion, std::size_t i, const std::string& detail,
                          double time, std::size_t step);
  /// Logs the breach and adds it to the records.
  void add(Breach b, int dimension);
  bool recorded(const std::string& criterion) const {
    for (const auto& b : breaches)
      if (b.criterion == criterion) return true;
    return false;
  }
  void restore(const json& state) {
    initial_energy = state["initial_energy"];
    initial_potential = state["initial_potential"];
    breaches.clear();
    for (const auto& b : state["breaches"])
      breaches.push_back({b["criterion"], b["detail"], b["time"], b["step"], b["particle"],
                          b["position"].get<std::array<double, 3>>(), b["neighbours"]});
  }
  json to_json() const {
    json list = json::array();
    for (const auto& b : breaches)
      list.push_back({{"criterion", b.criterion},
                      {"detail", b.detail},
                      {"time", b.time},
                      {"step", b.step},
                      {"particle", b.particle},
                      {"position", b.position},
                      {"neighbours", b.neighbours}});
    return {{"density_band", density_band},
            {"speed_limit", speed_limit},
            {"energy_rise", energy_rise},
            {"initial_energy", initial_energy},
            {"initial_potential", initial_potential},
            {"breaches", list}};
  }
};

}  // namespace sphlab
