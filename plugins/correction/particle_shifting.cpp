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
// Without it the sweep sums grad C_i and <grad lambda>_i (each pair once where the scene
// allows: j's terms follow from i's) and finish_sweep makes the shift of them.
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
  bool needs_relative_velocity() const override { return taylor_; }  // grad v
  std::vector<std::string> neighbour_fields() const override { return {"volume"}; }
  std::vector<std::string> reads() const override {
    return delta_plus_ ? std::vector<std::string>{"kgc_L", "kgc_lambda"} : std::vector<std::string>{};
  }
  /// Without the Taylor correction the sweep sums grad C_i (and <grad lambda>_i) into fields,
  /// and finish_sweep makes the shift of them; with it the shift is made per particle.
  void add_fields(ParticleSet& particles) const override {
    PositionCorrectionTerm::add_fields(particles);
    for (const std::string& name : sums()) particles.add_vector_field(name);
  }
  std::vector<std::string> accumulated_fields(int dimension) const override {
    std::vector<std::string> names = PositionCorrectionTerm::accumulated_fields(dimension);
    for (const std::string& name : sum_components(dimension)) names.push_back(name);
    return names;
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
    if (!taylor_) {
      grad_C_ = p.vector_field(ParticleSet::vector_component_names(kGradC));
      if (delta_plus_) grad_lambda_ = p.vector_field(ParticleSet::vector_component_names(kGradLambda));
    }
    inverse_W_dx_ = 1.0 / view.kernel.value(spacing_);
  }
  /// Each pair once: grad C's pair vector changes sign with the pair, (lambda_j - lambda_i) x_ij
  /// does not.
  bool accumulates_pairs_once() const override { return !taylor_; }
  std::vector<std::string> pairs_once_neighbour_fields() const override {
    return delta_plus_ ? std::vector<std::string>{"volume", "kgc_lambda"} : std::vector<std::string>{"volume"};
  }
  std::vector<std::string> shared_fields(int dimension) const override { return sum_components(dimension); }
  void accumulate_once(const PairOnceBlock& block) const override {
    const double *volume_i = block.at_rows(fields_.volume), *volume_j = block.at_neighbours(fields_.volume),
                 *W = block.W, *F = block.F;
    const double inverse_W_dx = inverse_W_dx_, tensile = tensile_;
    const int tensile_power = tensile_power_;
    with_dimension(block.dimension, [&](auto dim) {
      constexpr int D = decltype(dim)::value;
      add_antisymmetric<D>(block, block.dx, 1.0, grad_C_, vector_shares(block, grad_C_), [&](std::uint32_t k) {
        const double g = (1.0 + tensile * tensile_factor(W[k] * inverse_W_dx, tensile_power)) * F[k];
        return PairWeights{volume_j[k] * g, volume_i[k] * g};
      });
      if (!delta_plus_) return;
      const double *lambda_i = block.at_rows(lambda_), *lambda_j = block.at_neighbours(lambda_);
      add_antisymmetric<D>(block, block.dx, 1.0, grad_lambda_, vector_shares(block, grad_lambda_),
                           [&](std::uint32_t k) {
                             const double g = (lambda_j[k] - lambda_i[k]) * F[k];
                             return PairWeights{volume_j[k] * g, -volume_i[k] * g};
                           });
    });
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
        return volume_j[k] * (1.0 + tensile * tensile_factor(W[k] * inverse_W_dx, tensile_power)) * F[k];
      });
      if (!taylor_) {
        add_to_row<D>(grad_C_, i, grad_C);
        if (delta_plus_ && in_surface_band(lambda_[i]))  // the only particles finish_sweep reads it of
          add_to_row<D>(grad_lambda_, i, weighted_sum<D>(block, block.dx, begin, end, [&](std::uint32_t k) {
                          return (lambda_[jj[k]] - lambda_[i]) * volume_j[k] * F[k];
                        }));
        return;
      }
      const Vector<D> shift = shift_of<D>(i, grad_C, [&] {
        return Vector<D>(weighted_sum<D>(block, block.dx, begin, end, [&](std::uint32_t k) {
          return (lambda_[jj[k]] - lambda_[i]) * volume_j[k] * F[k];
        }));
      });
      add_to_row<D>(correction_, i, shift);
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
  /// The shift of each fluid particle from its sums (without the Taylor correction).
  void finish_sweep(const SweepView& view) const override {
    if (taylor_) return;
    for_each_row(view.particles.dimension(), view.particles.fluid_count(), [&](auto dim, std::size_t i) {
      constexpr int D = decltype(dim)::value;
      add_to_row<D>(correction_, i, shift_of<D>(i, row<D>(grad_C_, i), [&] { return row<D>(grad_lambda_, i); }));
    });
  }

 private:
  static constexpr const char* kGradC = "shifting_grad_C";
  static constexpr const char* kGradLambda = "shifting_grad_lambda";
  /// The fields of the sums (none with the Taylor correction).
  std::vector<std::string> sums() const {
    if (taylor_) return {};
    return delta_plus_ ? std::vector<std::string>{kGradC, kGradLambda} : std::vector<std::string>{kGradC};
  }
  std::vector<std::string> sum_components(int dimension) const {
    std::vector<std::string> names;
    for (const std::string& sum : sums())
      for (const std::string& name : component_names(ParticleSet::vector_component_names(sum), dimension))
        names.push_back(name);
    return names;
  }
  /// (W_ij / W(dx))^n, by the bits of n <= 16.
  static double tensile_factor(double ratio, int power) {
    double factor = 1.0;
    for (int bit = 0; bit < 5; ++bit, ratio *= ratio) factor *= (power >> bit & 1) != 0 ? ratio : 1.0;
    return factor;
  }
  static bool in_surface_band(double lambda) { return lambda >= 0.4 && lambda <= 0.75; }
  /// -A h U grad C_i, with delta-plus' free-surface treatment; grad_lambda() gives the sum
  /// sum_j (lambda_j - lambda_i) grad_i W_ij V_j, asked for in the band only.
  template <int D, class GradLambda>
  Vector<D> shift_of(std::size_t i, const Vector<D>& grad_C, GradLambda&& grad_lambda) const {
    const double speed = delta_plus_ ? reference_speed_ : row<D>(fields_.v, i).norm();
    const Vector<D> shift = -coefficient_ * speed * grad_C;
    if (!delta_plus_) return shift;
    const double lambda_i = lambda_[i];
    if (lambda_i > 0.75) return shift;
    if (lambda_i < 0.4) return Vector<D>::Zero();
    const Vector<D> normal = matrix_row<D>(L_, i) * grad_lambda();
    const double norm = normal.norm();
    if (!(norm > 0)) return shift;
    const Vector<D> n = normal / norm;
    return shift - n * n.dot(shift);
  }

  double coefficient_;  ///< A h
  double tensile_;
  int tensile_power_;
  bool delta_plus_, taylor_;
  double reference_speed_, spacing_;
  double inverse_W_dx_ = 1;
  PairFields fields_;
  std::array<double*, 3> correction_{}, a_{}, grad_C_{}, grad_lambda_{};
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
