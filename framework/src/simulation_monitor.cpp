// The stability monitor's checks, its breach records and the last good state it rolls back to.
#include "simulation_monitor.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdint>
#include <iterator>

namespace sphlab {

void Simulation::save_last_good() {
  if (!monitor_->stop_on_breach) return;  // record mode never rolls back
  if (field_names_.empty()) field_names_ = particles_.field_names();
  last_good_.resize(field_names_.size());
  for (std::size_t k = 0; k < field_names_.size(); ++k)
    last_good_[k].assign(particles_.field(field_names_[k]),
                         particles_.field(field_names_[k]) + particles_.persistent_count());
  last_good_counts_ = {particles_.fluid_count(), particles_.wall_count()};
  last_good_escapes_ = escapes_;
  last_good_time_ = time_;
  last_good_steps_ = steps_;
}

void Simulation::restore_last_good() {
  if (last_good_.empty()) return;
  particles_.resize_persistent(last_good_counts_[0], last_good_counts_[1]);
  for (std::size_t k = 0; k < field_names_.size(); ++k)
    std::copy(last_good_[k].begin(), last_good_[k].end(), particles_.field(field_names_[k]));
  escapes_ = last_good_escapes_;
  escaped_total_ = 0;
  for (const auto& e : escapes_) escaped_total_ += e.count;
  time_ = last_good_time_;
  steps_ = last_good_steps_;
  refresh();
}

Simulation::Monitor::Breach Simulation::Monitor::breach_at(const ParticleSet& p, const std::string& criterion,
                                                           std::size_t i, const std::string& detail, double time,
                                                           std::size_t step) {
  Breach b{criterion, detail, time, step, 0, {0, 0, 0}, 0};
  if (i < p.persistent_count()) {  // a run can lose every fluid particle
    const auto x = p.vector_field(ParticleSet::position_names());
    b.particle = static_cast<std::size_t>(p.field("id")[i]);
    b.position = {x[0][i], x[1][i], p.dimension() == 3 ? x[2][i] : 0.0};
  }
  return b;
}

void Simulation::Monitor::add(Breach b, int dimension) {
  spdlog::warn("stability: {} at t = {:.5f} s (step {}), particle {} at ({:.4g}, {:.4g}{}), {} neighbours: {}",
               b.criterion, b.time, b.step, b.particle, b.position[0], b.position[1],
               dimension == 3 ? fmt::format(", {:.4g}", b.position[2]) : "", b.neighbours, b.detail);
  breaches.push_back(std::move(b));
}

void Simulation::record_breach(const std::string& criterion, std::size_t i, const std::string& detail) {
  if (monitor_->recorded(criterion)) return;
  Monitor::Breach b = Monitor::breach_at(particles_, criterion, i, detail, time_, steps_);
  if (i < particles_.persistent_count()) b.neighbours = neighbour_count(i);
  monitor_->add(std::move(b), particles_.dimension());
}

void Simulation::hold_escape_breach(std::size_t i, const std::string& detail) {
  if (!monitor_->recorded("left_domain"))
    monitor_->pending_escape = Monitor::breach_at(particles_, "left_domain", i, detail, time_, steps_);
}

void Simulation::record_escape_breach() {
  if (!monitor_->pending_escape) return;
  Monitor::Breach b = std::move(*monitor_->pending_escape);
  monitor_->pending_escape.reset();
  b.neighbours = neighbours_around(b.position, SIZE_MAX);  // the particle itself is gone
  monitor_->add(std::move(b), particles_.dimension());
}

json Simulation::stability_record() const { return monitor_->to_json(); }

void Simulation::check_stability() {
  const ParticleSet& p = particles_;
  const SceneContext& c = scene_.context;
  const int D = c.dimension;
  const auto x = p.vector_field(ParticleSet::position_names());
  const auto v = p.vector_field(ParticleSet::velocity_names());
  const double* rho = p.field("rho");
  const Monitor& m = *monitor_;
  // Leaving the domain is recorded by the step itself, after its refresh (advance()).
  for (std::size_t i = 0; i < p.fluid_count(); ++i) {
    double v2 = 0;
    bool finite = std::isfinite(rho[i]);
    for (int d = 0; d < D; ++d) {
      finite &= std::isfinite(x[d][i]) && std::isfinite(v[d][i]);
      v2 += v[d][i] * v[d][i];
    }
    if (!finite) record_breach("not_finite", i, "NaN or Inf in position, velocity or density");
    if (std::abs(rho[i] / c.rho0 - 1.0) > m.density_band)
      record_breach("density", i, fmt::format("rho = {:.6g} outside rho0 (1 +- {})", rho[i], m.density_band));
    if (v2 > m.speed_limit * m.speed_limit)
      record_breach("speed", i, fmt::format("|v| = {:.4g} m/s above {:.4g} m/s", std::sqrt(v2), m.speed_limit));
  }
  const double energy = monitored_energy().total();
  if (energy > m.initial_energy + m.energy_rise * std::abs(m.initial_potential))
    record_breach("energy_rise", p.persistent_count(),
                  fmt::format("total energy {:.6g} J above its start {:.6g} J", energy, m.initial_energy));
  share_breaches();
}

void Simulation::share_breaches() {
  if (!communicator_.distributed()) return;
  static const char* const criteria[] = {"not_finite", "density", "speed", "left_domain", "energy_rise"};
  constexpr std::size_t n = std::size(criteria);
  const int ranks = communicator_.size(), me = communicator_.rank();
  double recorded[n];
  for (std::size_t k = 0; k < n; ++k) recorded[k] = monitor_->recorded(criteria[k]) ? 1.0 : 0.0;
  communicator_.sum(recorded, n);
  bool missing = false;
  for (std::size_t k = 0; k < n; ++k) missing |= recorded[k] > 0 && recorded[k] < ranks;
  if (!missing) return;
  // The lowest rank that recorded a criterion sends its record (numbers, then the detail's
  // characters) to the ranks that did not.
  constexpr std::size_t kDetail = 200, kRecord = 7 + kDetail;
  double owner[n];
  for (std::size_t k = 0; k < n; ++k) owner[k] = monitor_->recorded(criteria[k]) ? ranks - me : 0.0;
  communicator_.max(owner, n);
  std::vector<double> records(n * kRecord, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    if (ranks - static_cast<int>(owner[k]) != me) continue;
    for (const auto& b : monitor_->breaches)
      if (b.criterion == criteria[k]) {
        double* r = &records[k * kRecord];
        r[0] = b.time, r[1] = static_cast<double>(b.step), r[2] = static_cast<double>(b.particle);
        r[3] = b.position[0], r[4] = b.position[1], r[5] = b.position[2], r[6] = static_cast<double>(b.neighbours);
        for (std::size_t c = 0; c < std::min(kDetail, b.detail.size()); ++c)
          r[7 + c] = static_cast<unsigned char>(b.detail[c]);
      }
  }
  communicator_.sum(records.data(), records.size());
  for (std::size_t k = 0; k < n; ++k) {
    if (recorded[k] == 0 || monitor_->recorded(criteria[k])) continue;
    const double* r = &records[k * kRecord];
    std::string detail;
    for (std::size_t c = 0; c < kDetail && r[7 + c] != 0; ++c) detail += static_cast<char>(r[7 + c]);
    Monitor::Breach b{criteria[k],
                      detail,
                      r[0],
                      static_cast<std::size_t>(r[1]),
                      static_cast<std::size_t>(r[2]),
                      {r[3], r[4], r[5]},
                      static_cast<std::size_t>(r[6])};
    monitor_->breaches.push_back(b);
    spdlog::warn(
        "stability: {} at t = {:.5f} s (step {}), particle {} at ({:.4g}, {:.4g}, {:.4g}) on rank {}, {} "
        "neighbours: {}",
        b.criterion, b.time, b.step, b.particle, b.position[0], b.position[1], b.position[2],
        ranks - static_cast<int>(owner[k]), b.neighbours, b.detail);
  }
}

}  // namespace sphlab
