// Free-surface detection (paper eq. 36): f_i = sum_j V_j / (pi (kappa h)^2) in 2D,
// / ((4/3) pi (kappa h)^3) in 3D, V_j = m_j / rho_j. The sum runs over i itself and all
// neighbours within kappa h, ghosts included (a wall is not a free surface). Particles with
// f_i <= threshold are flagged: field free_surface = 1, else 0; f_i is kept in
// free_surface_ratio.
#include <cmath>

#include "sphlab/pair_pass.hpp"

namespace sphlab {
namespace {

class FreeSurface : public PairTerm {
 public:
  FreeSurface(const Params& params, const SceneContext& context) : threshold_(params.number("threshold")) {
    const double r = context.support_radius;
    support_volume_ = context.dimension == 2 ? M_PI * r * r : 4.0 / 3.0 * M_PI * r * r * r;
  }
  void add_fields(ParticleSet& particles) const override {
    particles.add_field("free_surface");
    particles.add_field("free_surface_ratio");
  }
  void prepare(const SweepView& view) override {
    ParticleSet& particles = view.particles;
    volume_ = particles.field("volume");
    flag_ = particles.field("free_surface");
    ratio_ = particles.field("free_surface_ratio");
  }
  void accumulate(const PairBlock& block) const override {
    for (std::size_t i = block.first; i < block.last; ++i) {
      double volume = volume_[i];
      for (std::uint32_t k = block.begin(i); k < block.end(i); ++k) volume += volume_[block.j[k]];
      ratio_[i] = volume / support_volume_;
      flag_[i] = ratio_[i] <= threshold_ ? 1.0 : 0.0;
    }
  }

 private:
  double threshold_;
  double support_volume_;
  const double* volume_ = nullptr;
  double* flag_ = nullptr;
  double* ratio_ = nullptr;
};

const Registrar<FreeSurface> registrar{
    {"tracker",
     "free_surface",
     "flags particles whose neighbour volume fraction f_i <= threshold (paper eq. 36; i and ghosts counted)",
     "Zheng & Duan (2010) eq. 36",
     {ParamSpec::number("threshold", 0.75, 0.0, 1.0, "-", "free surface where f_i <= threshold (paper: 0.75)")}}};

}  // namespace
}  // namespace sphlab
