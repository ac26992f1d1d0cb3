// Dynamic boundary particles (DBC; Crespo, Gomez-Gesteira & Dalrymple 2007), as in
// DualSPHysics: the solid walls of the domain are filled with `layers` layers of wall
// particles on the fluid's lattice (framework/src/wall_geometry.cpp). Wall particles keep
// their positions and zero velocity but obey the same continuity equation (the scene's
// density_rate) and EOS as the fluid, so a fluid particle approaching a wall raises the wall
// particles' density and pressure and is pushed back by the ordinary pressure-gradient and
// viscosity terms, which see wall particles as neighbours like any other. Wall density is
// kept at or above rho0 (DualSPHysics does the same: a wall below rho0 would attract fluid).
// Layers: enough to fill the kernel support of a fluid particle at the wall face,
// ceil(kappa h / dx) when `layers` is 0 (3 for the cubic spline with h = 1.3 dx).
#include <algorithm>
#include <cmath>

#include "boundary/wall_particle_params.hpp"

namespace sphlab {
namespace {

class DynamicParticles : public Boundary {
 public:
  DynamicParticles(const Params& params, const SceneContext& context)
      : layers_(wall_layers(params, context, "dynamic_particles")),
        hydrostatic_start_(params.string("initial_density") == "hydrostatic"),
        clamp_(params.boolean("clamp_density")),
        rho0_(context.rho0) {}

  WallParticleSpec wall_particles() const override { return {layers_, true, hydrostatic_start_}; }

  std::size_t enforce(ParticleSet& particles) const override {
    if (!clamp_) return 0;
    double* rho = particles.field("rho");
    const std::size_t first = particles.first(Kind::wall), last = first + particles.wall_count();
    for (std::size_t i = first; i < last; ++i) rho[i] = std::max(rho[i], rho0_);
    return 0;
  }

  void update_ghosts(ParticleSet& particles) const override { particles.resize_halos(0); }

 private:
  int layers_;
  bool hydrostatic_start_;
  bool clamp_;
  double rho0_;
};

const Registrar<DynamicParticles> registrar{
    {"boundary",
     "dynamic_particles",
     "dynamic boundary particles (DBC): wall particles with continuity and EOS, fixed in place",
     "Crespo, Gomez-Gesteira & Dalrymple, CMC 5 (2007) 173; Crespo et al., Comput. Phys. Commun. 187 (2015) 204",
     {wall_layers_param(),
      ParamSpec::choice("initial_density", "hydrostatic", {"reference", "hydrostatic"},
                        "reference: rho0; hydrostatic: from the fluid column above (walls under or beside it)"),
      ParamSpec::boolean("clamp_density", true, "keep wall density >= rho0 (DualSPHysics)")}}};

}  // namespace
}  // namespace sphlab
