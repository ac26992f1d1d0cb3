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
  std::vector<std::string> neighbour_fields() const override { return {"volume", "rho", "p"}; }
  /// Every kind that integrates its density: the fluid, and dynamic wall particles (DBC).
  bool acts_on(Kind kind, const StateLayout& layout) const override { return layout.integrates(kind, "rho"); }
  void prepare(const SweepView& view) override {
    fields_ = PairFields(view.particles);
    pressure_ = view.particles.field("p");
    drho_ = view.particles.field("drho");
  }
  bool accumulates_pairs_once() const override { return true; }
  std::vector<std::string> shared_fields(int) const override { return {"drho"}; }
  /// j's share: v_ij . x_ij is the same seen from j, the pressure difference (less its
  /// hydrostatic part) changes sign.
  void accumulate_once(const PairOnceBlock& block) const override {
    const double *volume_i = block.at_rows(fields_.volume), *rho_i = block.at_rows(fields_.rho),
                 *p_i = block.at_rows(pressure_);
    const double *volume_j = block.at_neighbours(fields_.volume), *rho_j = block.at_neighbours(fields_.rho),
                 *p_j = block.at_neighbours(pressure_);
    const double *r2 = block.r2, *F = block.F;
    const double inverse_c0 = 1.0 / c0_;
    const std::array<double, 3> hydrostatic = hydrostatic_;
    with_dimension(block.dimension, [&](auto dim) {
      constexpr int D = decltype(dim)::value;
      add_symmetric(block, fields_.rho, drho_, block.shares_of(drho_), [&](std::uint32_t k) {
        const double flux = pair_dot<D>(block.dv, block.dx, k) * F[k];
        const double diffusion =
            pressure_diffusion<D>(block.dx, k, hydrostatic, p_i[k], p_j[k], rho_i[k], rho_j[k], r2[k], inverse_c0) *
            F[k];
        return PairWeights{volume_j[k] * (flux + diffusion), rho_j[k] * volume_i[k] * (flux - diffusion)};
      });
    });
  }
  void accumulate(const PairBlock& block) const override {
    const double *rho = fields_.rho, *pressure = pressure_, *r2 = block.r2, *F = block.F;
    const double *volume_j = block.at_neighbours(fields_.volume), *rho_j = block.at_neighbours(fields_.rho),
                 *p_j = block.at_neighbours(pressure_);
    const double inverse_c0 = 1.0 / c0_;
    const std::array<double, 3> hydrostatic = hydrostatic_;
    for_each_particle(block, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      const double rhoi = rho[i], pi = pressure[i];
      const double sum = weighted_total(block, begin, end, [&](std::uint32_t k) {
        return volume_j[k] * F[k] *
               (pair_dot<D>(block.dv, block.dx, k) +
                pressure_diffusion<D>(block.dx, k, hydrostatic, pi, p_j[k], rhoi, rho_j[k], r2[k], inverse_c0));
      });
      drho_[i] += rhoi * sum;
    });
  }

 private:
  /// (P_L - P_R - rho0 g . x_ij) r / (rhobar c0) of pair k, seen from i: twice eq. 7's pressure
  /// part of U* (the 2 of eq. 8), times r; it changes sign seen from j.
  template <int D>
  static double pressure_diffusion(const std::array<const double*, 3>& dx, std::uint32_t k,
                                   const std::array<double, 3>& hydrostatic, double p_i, double p_j, double rho_i,
                                   double rho_j, double r2, double inverse_c0) {
    double hydrostatic_part = 0;  // rho0 g . x_ij
    for (int d = 0; d < D; ++d) hydrostatic_part += hydrostatic[d] * dx[d][k];
    return (p_i - p_j - hydrostatic_part) * std::sqrt(r2) * inverse_c0 / (0.5 * (rho_i + rho_j));
  }

  double c0_;
  std::array<double, 3> hydrostatic_;  ///< rho0 g, or 0 without the hydrostatic correction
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
