#include "sphlab/periodic_halo.hpp"

namespace sphlab {

void PeriodicHalo::migrate(ParticleSet& p) {
  const SceneContext& c = context_;
  for (int a = 0; a < c.dimension; ++a) {
    if (!c.periodic[a]) continue;
    double* x = p.field(ParticleSet::position_names()[a]);
    const double lo = c.domain_lo[a], hi = c.domain_hi[a], period = hi - lo;
    for (std::size_t i = 0; i < p.fluid_count(); ++i) {
      if (x[i] < lo)
        x[i] += period;
      else if (x[i] >= hi)
        x[i] -= period;
    }
  }
}

void PeriodicHalo::append_halos(ParticleSet& p) {
  const SceneContext& c = context_;
  for (int a = 0; a < c.dimension; ++a) {
    if (!c.periodic[a]) continue;
    const double lo = c.domain_lo[a], hi = c.domain_hi[a], period = hi - lo, reach = c.support_radius;
    const std::size_t count = p.total_count();
    sources_.clear();
    shifts_.clear();
    const double* x = p.field(ParticleSet::position_names()[a]);
    for (std::size_t k = 0; k < count; ++k) {
      if (x[k] < lo + reach) {
        sources_.push_back(static_cast<std::uint32_t>(k));
        shifts_.push_back(period);
      }
      if (x[k] >= hi - reach) {
        sources_.push_back(static_cast<std::uint32_t>(k));
        shifts_.push_back(-period);
      }
    }
    p.resize_halos(p.halo_count() + sources_.size());
    p.copy_particles(sources_, count);
    double* shifted = p.field(ParticleSet::position_names()[a]);
    for (std::size_t m = 0; m < sources_.size(); ++m) shifted[count + m] += shifts_[m];
  }
}

}  // namespace sphlab
