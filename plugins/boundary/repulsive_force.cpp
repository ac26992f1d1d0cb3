// Repulsive-force walls (Monaghan 1994, section 5; the alternative the paper rejects): each
// wall is a plane that pushes a fluid particle at distance y < r0 back along its normal with
// the Lennard-Jones-like acceleration
//   a = D [ (r0/y)^p1 - (r0/y)^p2 ] / y,   p1 = 12, p2 = 4,   D = strength v_max^2,  r0 = range dx,
// (D of the order of 5 g H = 2.5 v_max^2 in Monaghan's dam break). r0 = dx/2 by default: the
// lattice's first row sits there, where the force is zero. No ghost particles: the kernel
// support is truncated at walls.
#include <algorithm>
#include <cmath>

#include "sphlab/interfaces.hpp"

namespace sphlab {
namespace {

class RepulsiveForce : public Boundary {
 public:
  RepulsiveForce(const Params& params, const SceneContext& context)
      : walls_(context.walls),
        strength_(params.number("strength") * context.v_max * context.v_max),
        range_(params.number("range") * context.spacing) {}
  void update_ghosts(ParticleSet& particles) const override { particles.resize_halos(0); }
  void add_forces(ParticleSet& particles) const override {
    const auto x = particles.vector_field(ParticleSet::position_names());
    const auto a = particles.vector_field(ParticleSet::acceleration_names());
    const std::size_t n = particles.fluid_count();
    for (const Wall& wall : walls_) {
      const double inward = -wall.outward_normal_sign();
      const double* position = x[wall.axis];
      double* acceleration = a[wall.axis];
      for (std::size_t i = 0; i < n; ++i) {
        // Distance from the wall; a particle past it (y <= 0) gets the force at y = r0 / 10.
        const double y = std::max((position[i] - wall.position) * inward, 0.1 * range_);
        if (y >= range_) continue;
        const double ratio2 = (range_ / y) * (range_ / y), ratio4 = ratio2 * ratio2;
        acceleration[i] += inward * strength_ * (ratio4 * ratio4 * ratio4 - ratio4) / y;
      }
    }
  }

 private:
  std::vector<Wall> walls_;
  double strength_, range_;
};

const Registrar<RepulsiveForce> registrar{
    {"boundary",
     "repulsive_force",
     "walls as planes with a Lennard-Jones repulsion a = D[(r0/y)^12 - (r0/y)^4]/y (Monaghan 1994)",
     "Monaghan, J. Comput. Phys. 110 (1994) 399, section 5",
     {ParamSpec::positive("strength", 2.5, "-", "D in units of v_max^2 (2.5 v_max^2 = 5 g H)"),
      ParamSpec::positive("range", 0.5, "-", "r0 in units of the particle spacing (the first row is at dx/2)")}}};

}  // namespace
}  // namespace sphlab
