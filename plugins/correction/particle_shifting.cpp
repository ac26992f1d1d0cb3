// Particle shifting, in velocity form: particles are advected with v + dv_shift (the position
// update only, like XSPH), where
//   dv_shift_i = -A h U grad C_i,   grad C_i = sum_j V_j [1 + R (W_ij / W(dx))^n] grad_i W_ij,
// the displacement dr = dv_shift dt of Lind et al. 2012 (eq. 21-24) with D = A h U dt of
// Skillen et al. 2013 (eq. 13). form "fickian": U = |v_i|. form "delta_plus" (Sun et al. 2017,
// eq. 12-15): U = the scene's v_max, and the free-surface treatment from the kernel gradient
// correction's lambda_i (smallest eigenvalue of M_i) and normal n_i = <grad lambda_i> /
// |<grad lambda_i>|, <grad lambda_i> = sum_j (lambda_j - lambda_i) L_i grad_i W_ij V_j:
//   lambda_i < 0.4: no shift (at the surface); 0.4 <= lambda_i <= 0.75: (I - n n) dv_shift;
//   lambda_i > 0.75: dv_shift. (With kernel_gradient_correction's min_eigenvalue above 0.4,
//   the normal of particles below it is taken with L_i = I.)
// With taylor_correction the fields follow the shifted particle (an ALE correction):
//   dv_i/dt += (grad v)_i dv_shift_i,  drho_i/dt += grad rho_i . dv_shift_i,
//   (grad v)_i = sum_j V_j (v_j - v_i) (x) grad_i W_ij (Xu et al. 2009, eq. 34, in rate form).
#include <utility>

#include "sphlab/pair_pass.hpp"

namespace sphlab {
namespace {

class ParticleShifting : public PositionCorrectionTerm {
 public:
  ParticleShifting(const Params& params, const SceneContext& context)
      : coefficient_(params.number("coefficient") * context.h),
        tensile_(params.number("tensile_coefficient")),
        tensile_power_(params.integer("tensile_power")),
        delta_plus_(params.string("form") == "delta_plus"),
        taylor_(params.boolean("taylor_correction")),
        reference_speed_(context.v_max),
        spacing_(context.spacing) {}
  bool needs_relative_velocity() const override { return true; }
  std::vector<std::string> neighbour_fields() const override { return {"volume"}; }
  std::vector<std::string> reads() const override {
    return delta_plus_ ? std::vector<std::string>{"kgc_L", "kgc_lambda"} : std::vector<std::string>{};
  }
  void prepare(const SweepView& view) override {
    ParticleSet& p = view.particles;
    fields_ = PairFields(p);
    correction_ = p.vector_field(ParticleSet::position_correction_names());
    a_ = p.vector_field(ParticleSet::acceleration_names());
    drho_ = p.field("drho");
    if (delta_plus_) {
      L_ = std::as_const(p).matrix_field("kgc_L");
      lambda_ = p.field("kgc_lambda");
    }
    inverse_W_dx_ = 1.0 / view.kernel.value(spacing_);
  }
  void accumulate(const PairBlock& block) const override {
    const PairFields& f = fields_;
    const double *volume_j = block.at_neighbours(f.volume), *rho = f.rho, *W = block.W, *F = block.F;
    const std::uint32_t* jj = block.j;
    const double inverse_W_dx = inverse_W_dx_, tensile = tensile_;
    const int tensile_power = tensile_power_;
    for_each_particle(block, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      const Vector<D> grad_C = weighted_sum<D>(block, block.dx, begin, end, [&](std::uint32_t k) {
        double power = 1.0, base = W[k] * inverse_W_dx;  // (W_ij / W(dx))^n, by the bits of n <= 16
        for (int bit = 0; bit < 5; ++bit, base *= base) power *= (tensile_power >> bit & 1) != 0 ? base : 1.0;
        return volume_j[k] * (1.0 + tensile * power) * F[k];
      });
      const double speed = delta_plus_ ? reference_speed_ : row<D>(f.v, i).norm();
      Vector<D> shift = -coefficient_ * speed * grad_C;
      if (delta_plus_) shift = surface_treatment<D>(block, i, begin, end, shift);
      add_to_row<D>(correction_, i, shift);
      if (!taylor_) return;
      Matrix<D> grad_v = Matrix<D>::Zero();  // (grad v)_ab = d v_a / d x_b
      Vector<D> grad_rho = Vector<D>::Zero();
      for (std::uint32_t k = begin; k < end; ++k) {  // v_j - v_i = -v_ij, grad W = F x_ij
        const double w = volume_j[k] * F[k];
        const Vector<D> x_ij = row<D>(block.dx, k);
        grad_v.noalias() -= w * row<D>(block.dv, k) * x_ij.transpose();
        grad_rho += w * (rho[jj[k]] - rho[i]) * x_ij;
      }
      add_to_row<D>(a_, i, grad_v * shift);
      drho_[i] += grad_rho.dot(shift);
    });
  }

 private:
  template <int D>
  Vector<D> surface_treatment(const PairBlock& block, std::size_t i, std::uint32_t begin, std::uint32_t end,
                              const Vector<D>& shift) const {
    const double lambda_i = lambda_[i];
    if (lambda_i > 0.75) return shift;
    if (lambda_i < 0.4) return Vector<D>::Zero();
    const double *volume_j = block.at_neighbours(fields_.volume), *F = block.F;
    const Vector<D> grad_lambda =
        matrix_row<D>(L_, i) * weighted_sum<D>(block, block.dx, begin, end, [&](std::uint32_t k) {
          return (lambda_[block.j[k]] - lambda_i) * volume_j[k] * F[k];
        });
    const double norm = grad_lambda.norm();
    if (!(norm > 0)) return shift;
    const Vector<D> n = grad_lambda / norm;
    return shift - n * n.dot(shift);
  }

  double coefficient_;  ///< A h
  double tensile_;
  int tensile_power_;
  bool delta_plus_, taylor_;
  double reference_speed_, spacing_;
  double inverse_W_dx_ = 1;
  PairFields fields_;
  std::array<double*, 3> correction_{}, a_{};
  double* drho_ = nullptr;
  std::array<const double*, 9> L_{};
  const double* lambda_ = nullptr;
};

const Registrar<ParticleShifting> registrar{
    {"correction",
     "particle_shifting",
     "particle shifting dv = -A h U grad C (Fickian, Lind 2012 / Skillen 2013; delta-plus, Sun 2017)",
     "Lind et al., J. Comput. Phys. 231 (2012) 1499; Skillen et al., CMAME 265 (2013) 163; Sun et al., CMAME 315 "
     "(2017) 25",
     {ParamSpec::choice("form", "fickian", {"fickian", "delta_plus"},
                        "fickian: U = |v_i|; delta_plus: U = v_max and the free-surface treatment (needs "
                        "kernel_gradient_correction)"),
      ParamSpec::number("coefficient", 4.0, 0.0, 100.0, "-", "A (Skillen: 1-6; delta-plus: 4, from CFL Ma (2h)^2)"),
      ParamSpec::number("tensile_coefficient", 0.2, 0.0, 10.0, "-", "R of the anti-clustering term (Lind: 0.2)"),
      ParamSpec::integer("tensile_power", 4, 0, 16, "n of the anti-clustering term (Lind: 4)"),
      ParamSpec::boolean("taylor_correction", false,
                         "correct velocity and density for the shift: (grad v) dv, grad rho . dv")}}};

}  // namespace
}  // namespace sphlab
