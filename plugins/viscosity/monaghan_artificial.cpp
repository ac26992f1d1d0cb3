// Monaghan artificial viscosity (paper eq. 22, with Monaghan's optional beta term):
//   Pi_ij = (-alpha cbar_ij phi_ij + beta phi_ij^2) / rhobar_ij   if v_ij . x_ij < 0, else 0
//   phi_ij = h v_ij . x_ij / (|x_ij|^2 + 0.01 h^2);  dv_i/dt -= sum_j m_j Pi_ij grad_i W_ij
// cbar uses each particle's sound speed from the EOS (c = c0 at rho0).
#include "sphlab/pair_pass.hpp"

namespace sphlab {
namespace {

class MonaghanArtificial : public PairTerm {
 public:
  MonaghanArtificial(const Params& params, const SceneContext& context)
      : alpha_(params.number("alpha")), beta_(params.number("beta")), h_(context.h), correction_(params) {}
  std::vector<std::string> reads() const override { return correction_.reads(); }
  bool needs_sound_speed() const override { return true; }
  bool needs_relative_velocity() const override { return true; }
  std::vector<std::string> neighbour_fields() const override { return {"mass", "rho", "c"}; }
  void prepare(const SweepView& view) override {
    fields_ = PairFields(view.particles);
    c_ = view.particles.field("c");
    a_ = view.particles.vector_field(ParticleSet::acceleration_names());
    correction_.prepare(view.particles);
  }
  bool accumulates_pairs_once() const override { return !correction_.enabled; }
  std::vector<std::string> shared_fields(int dimension) const override {
    return component_names(ParticleSet::acceleration_names(), dimension);
  }
  /// j's share by Newton's third law (Pi_ij = Pi_ji, grad_j W_ji = -grad_i W_ij).
  void accumulate_once(const PairOnceBlock& block) const override {
    const PairFields& f = fields_;
    const double eta2 = 0.01 * h_ * h_, h = h_, alpha = alpha_, beta = beta_;
    const double *r2 = block.r2, *F = block.F;
    const double *mass_i = block.at_rows(f.mass), *rho_i = block.at_rows(f.rho), *c_i = block.at_rows(c_);
    const double *mass_j = block.at_neighbours(f.mass), *rho_j = block.at_neighbours(f.rho),
                 *c_j = block.at_neighbours(c_);
    with_dimension(block.dimension, [&](auto dim) {
      constexpr int D = decltype(dim)::value;
      add_antisymmetric<D>(block, block.dx, -1.0, a_, vector_shares(block, a_), [&](std::uint32_t k) {
        const double v_dot_x = pair_dot<D>(block.dv, block.dx, k);
        const double q2 = r2[k] + eta2, hv = h * v_dot_x;
        const double pi_ij =
            hv * (-alpha * 0.5 * (c_i[k] + c_j[k]) * q2 + beta * hv) / (q2 * q2 * 0.5 * (rho_i[k] + rho_j[k]));
        const double g = v_dot_x < 0 ? pi_ij * F[k] : 0.0;  // approaching pairs only
        return PairWeights{mass_j[k] * g, mass_i[k] * g};
      });
    });
  }
  void accumulate(const PairBlock& block) const override {
    const PairFields& f = fields_;
    const double eta2 = 0.01 * h_ * h_, h = h_, alpha = alpha_, beta = beta_;
    const double *c = c_, *rho = f.rho, *r2 = block.r2, *F = block.F;
    const double *mass_j = block.at_neighbours(f.mass), *rho_j = block.at_neighbours(f.rho),
                 *c_j = block.at_neighbours(c_);
    for_each_particle(block, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      const double ci = c[i], rhoi = rho[i];
      const Vector<D> sum = weighted_sum<D>(block, block.dx, begin, end, [&](std::uint32_t k) {
        const double v_dot_x = pair_dot<D>(block.dv, block.dx, k);
        // Pi_ij with one division: phi = h v.x / q2, Pi = h v.x (-alpha cbar q2 + beta h v.x) / (q2^2 rhobar).
        const double q2 = r2[k] + eta2, hv = h * v_dot_x;
        const double pi_ij = hv * (-alpha * 0.5 * (ci + c_j[k]) * q2 + beta * hv) / (q2 * q2 * 0.5 * (rhoi + rho_j[k]));
        return v_dot_x < 0 ? mass_j[k] * pi_ij * F[k] : 0.0;  // approaching pairs only
      });
      add_to_row<D>(a_, i, -correction_.apply<D>(i, sum));
    });
  }

 private:
  double alpha_, beta_, h_;
  GradientCorrection correction_;
  PairFields fields_;
  const double* c_ = nullptr;
  std::array<double*, 3> a_{};
};

const Registrar<MonaghanArtificial> registrar{
    {"viscosity",
     "monaghan_artificial",
     "Monaghan artificial viscosity for approaching pairs (paper eq. 22; beta term optional)",
     "Monaghan, Annu. Rev. Astron. Astrophys. 30 (1992) 543; Zheng & Duan (2010) eq. 22",
     {ParamSpec::number("alpha", 0.06, 0.0, 10.0, "-", "linear coefficient (paper: 0.01 unstable, 0.06 stable)"),
      ParamSpec::number("beta", 0.0, 0.0, 10.0, "-", "quadratic coefficient (paper: 0)"), corrected_gradient_param()}}};

}  // namespace
}  // namespace sphlab
