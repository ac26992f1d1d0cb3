// Continuity equation with the interface velocity of a linearised Riemann solver (Zhang, Hu &
// Adams 2017, eqs. 6-8). Along e = (x_j - x_i) / r (left state i, right j, u_L = v_i . e,
// u_R = v_j . e):
//   U* = (u_L + u_R) / 2 + (P_L - P_R) / (2 rhobar c0)                       (eq. 7)
//   d rho_i/dt = 2 rho_i sum_j (m_j / rho_j) (v_i - v*) . grad_i W_ij        (eq. 8)
// Only the normal part of v* enters, so with grad_i W_ij = F x_ij this is
//   d rho_i/dt = rho_i sum_j V_j [ v_ij . x_ij F + (P_L - P_R) r F / (rhobar c0) ],
// the continuity equation (paper eq. 18) plus a pressure-difference diffusion. Zhang et al.
// apply no limiter here. With hydrostatic_correction, P_L - P_R is taken less its hydrostatic
// part rho0 g . x_ij, so that a column at rest is not diffused against gravity (as Fourtakas
// et al. 2019 do for delta-SPH). Pair with pressure_gradient "riemann".
#include <cmath>

#include "sphlab/pair_pass.hpp"

namespace sphlab {
namespace {

class RiemannContinuity : public PairTerm {
 public:
  RiemannContinuity(const Params& params, const SceneContext& context) : c0_(context.c0), hydrostatic_{0, 0, 0} {
    if (params.boolean("hydrostatic_correction"))
      for (int d = 0; d < 3; ++d) hydrostatic_[d] = context.rho0 * context.gravity[d];
  }
  bool needs_relative_velocity() const override { return true; }
  /// Every kind that integrates its density: the fluid, and dynamic wall particles (DBC).
  bool acts_on(Kind kind, const StateLayout& layout) const override { return layout.integrates(kind, "rho"); }
  void prepare(const SweepView& view) override {
    fields_ = PairFields(view.particles);
    pressure_ = view.particles.field("p");
    drho_ = view.particles.field("drho");
  }
  void accumulate(const PairBlock& block) const override {
    const double *rho = fields_.rho, *volume = fields_.volume, *pressure = pressure_, *r2 = block.r2, *F = block.F;
    const std::uint32_t* jj = block.j;
    const double inverse_c0 = 1.0 / c0_;
    for_each_particle(block, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      const double rhoi = rho[i], pi = pressure[i];
      double sum = 0;
      for (std::uint32_t k = begin; k < end; ++k) {
        const std::uint32_t j = jj[k];
        double hydrostatic = 0;  // rho0 g . x_ij
        for (int d = 0; d < D; ++d) hydrostatic += hydrostatic_[d] * block.dx[d][k];
        const double dynamic_difference = pi - pressure[j] - hydrostatic;
        const double rho_mean = 0.5 * (rhoi + rho[j]);
        sum += volume[j] * F[k] *
               (pair_dot<D>(block.dv, block.dx, k) + dynamic_difference * std::sqrt(r2[k]) * inverse_c0 / rho_mean);
      }
      drho_[i] += rhoi * sum;
    });
  }

 private:
  double c0_;
  double hydrostatic_[3];  ///< rho0 g, or 0 without the hydrostatic correction
  PairFields fields_;
  const double* pressure_ = nullptr;
  double* drho_ = nullptr;
};

const Registrar<RiemannContinuity> registrar{
    {"density_rate",
     "riemann",
     "d rho_i/dt = 2 rho_i sum_j (m_j/rho_j) (v_i - v*) . grad W_ij, v* from a linearised Riemann solver",
     "Zhang, Hu & Adams, J. Comput. Phys. 335 (2017) 605, eqs. 7, 8; Fourtakas et al., Comput. Fluids 190 (2019) "
     "346 (hydrostatic part)",
     {ParamSpec::boolean("hydrostatic_correction", true,
                         "diffuse the pressure difference less its hydrostatic part rho0 g . x_ij")}}};

}  // namespace
}  // namespace sphlab
