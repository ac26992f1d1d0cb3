// Pressure gradient from a low-dissipation linearised Riemann solver at each pair's interface
// (Zhang, Hu & Adams 2017, eqs. 6, 7, 9, 11). Along e = (x_j - x_i) / r, the left state is
// particle i and the right one j, u_L = v_i . e, u_R = v_j . e (eq. 6), and
//   P* = (P_i + P_j) / 2 + beta rhobar (u_L - u_R) / 2,                     (eq. 7)
//   beta = min(eta max(u_L - u_R, 0), c0)                                    (eq. 11)
//   dv_i/dt = -2 sum_j m_j P* / (rho_i rho_j) grad_i W_ij                    (eq. 9)
// The dissipation acts only on approaching pairs and is limited to eta times their normal
// speed (eta -> infinity gives the full acoustic dissipation rhobar c0 (u_L - u_R) / 2; eta = 0
// the plain form -sum_j m_j (P_i + P_j) / (rho_i rho_j) grad_i W_ij). P* is symmetric in i
// and j, so momentum is conserved pair by pair. Pair with density_rate "riemann".
#include <algorithm>
#include <cmath>

#include "sphlab/pair_pass.hpp"

namespace sphlab {
namespace {

class RiemannPressureGradient : public PairTerm {
 public:
  RiemannPressureGradient(const Params& params, const SceneContext& context)
      : eta_(params.number("eta")), c0_(context.c0) {}
  bool needs_relative_velocity() const override { return true; }
  std::vector<std::string> neighbour_fields() const override { return {"mass", "rho", "p"}; }
  void prepare(const SweepView& view) override {
    fields_ = PairFields(view.particles);
    pressure_ = view.particles.field("p");
    a_ = view.particles.vector_field(ParticleSet::acceleration_names());
  }
  bool accumulates_pairs_once() const override { return true; }
  std::vector<std::string> shared_fields(int dimension) const override {
    return component_names(ParticleSet::acceleration_names(), dimension);
  }
  /// j's share by Newton's third law: P* is symmetric in i and j, grad_j W_ji = -grad_i W_ij.
  void accumulate_once(const PairOnceBlock& block) const override {
    const double *mass_i = block.at_rows(fields_.mass), *rho_i = block.at_rows(fields_.rho),
                 *p_i = block.at_rows(pressure_);
    const double *mass_j = block.at_neighbours(fields_.mass), *rho_j = block.at_neighbours(fields_.rho),
                 *p_j = block.at_neighbours(pressure_);
    const double *r2 = block.r2, *F = block.F;
    const double eta = eta_, c0 = c0_;
    with_dimension(block.dimension, [&](auto dim) {
      constexpr int D = decltype(dim)::value;
      add_antisymmetric<D>(block, block.dx, -1.0, a_, vector_shares(block, a_), [&](std::uint32_t k) {
        const double g =
            pair_factor(pair_dot<D>(block.dv, block.dx, k), r2[k], rho_i[k], rho_j[k], p_i[k], p_j[k], eta, c0) * F[k];
        return PairWeights{mass_j[k] * g, mass_i[k] * g};
      });
    });
  }
  void accumulate(const PairBlock& block) const override {
    const double *rho = fields_.rho, *pressure = pressure_, *r2 = block.r2, *F = block.F;
    const double *mass_j = block.at_neighbours(fields_.mass), *rho_j = block.at_neighbours(fields_.rho),
                 *p_j = block.at_neighbours(pressure_);
    const double eta = eta_, c0 = c0_;
    for_each_particle(block, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      const double rhoi = rho[i], pi = pressure[i];
      const Vector<D> sum = weighted_sum<D>(block, block.dx, begin, end, [&](std::uint32_t k) {
        return mass_j[k] * pair_factor(pair_dot<D>(block.dv, block.dx, k), r2[k], rhoi, rho_j[k], pi, p_j[k], eta, c0) *
               F[k];  // grad_i W_ij = F x_ij
      });
      add_to_row<D>(a_, i, -sum);
    });
  }

 private:
  /// 2 P* / (rho_i rho_j) of a pair (eqs. 7, 9, 11), from v_ij . x_ij and r^2: the same seen
  /// from either particle.
  static double pair_factor(double v_dot_x, double r2, double rho_i, double rho_j, double p_i, double p_j, double eta,
                            double c0) {
    const double approach = -v_dot_x / std::sqrt(r2);  // u_L - u_R = v_ij . e = -v_ij . x_ij / r
    const double beta = std::min(eta * std::max(approach, 0.0), c0);
    const double p_star = 0.5 * (p_i + p_j) + 0.25 * beta * (rho_i + rho_j) * approach;
    return 2.0 * p_star / (rho_i * rho_j);
  }

  double eta_, c0_;
  PairFields fields_;
  const double* pressure_ = nullptr;
  std::array<double*, 3> a_{};
};

const Registrar<RiemannPressureGradient> registrar{
    {"pressure_gradient",
     "riemann",
     "-2 sum_j m_j P*/(rho_i rho_j) grad W_ij, P* from a low-dissipation linearised Riemann solver",
     "Zhang, Hu & Adams, J. Comput. Phys. 335 (2017) 605, eqs. 7, 9, 11",
     {ParamSpec::number("eta", 3.0, 0.0, 1e6, "-",
                        "dissipation limiter: beta = min(eta max(u_L - u_R, 0), c0) (Zhang et al.: 3; 0: none)")}}};

}  // namespace
}  // namespace sphlab
