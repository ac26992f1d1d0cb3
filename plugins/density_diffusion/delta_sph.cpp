// delta-SPH density diffusion, added to the continuity equation (x_ij = x_i - x_j,
// x_ij . grad_i W_ij = F r^2, eta^2 = 0.01 h^2, V_j = m_j / rho_j):
//   d rho_i/dt += delta h c0 sum_j psi_ij . grad_i W_ij V_j
//   molteni_colagrossi  psi_ij = 2 (rho_j - rho_i) x_ji / (r^2 + eta^2), every neighbour
//                       (Molteni & Colagrossi 2009, eq. 9)
//   fourtakas           (rho_j - rho_i) - (rho_j^H - rho_i^H) in place of rho_j - rho_i, with the
//                       hydrostatic difference rho_j^H - rho_i^H = -rho0 g . x_ij / c0^2 (the
//                       linearised Tait form), fluid neighbours only (Fourtakas et al. 2019)
//   antuono             psi_ij = 2 (rho_j - rho_i) x_ji / r^2 - (<grad rho>_i + <grad rho>_j), with the
//                       renormalised gradient of renormalised_density_gradient (Antuono et al.
//                       2010, eq. 7): zero for a linear density field, every neighbour (mirror
//                       ghosts carry their source's gradient, unmirrored)
// The hydrostatic correction removes the diffusion's flux against gravity in a tank at rest.
// Each pair once: g_ij = delta h c0 psi_ij . grad_i W_ij changes sign with the pair (through
// rho_j - rho_i, the hydrostatic x_ij and the gradients' (g_i + g_j) . x_ij; x . grad W does
// not), so i gets g_ij V_j and j gets -g_ij V_i. That sweep sees every pair, mirror ghosts
// (role wall) included: Fourtakas' pairs carry the factor fluid_i fluid_j of the field
// fluid_role (1 for the fluid role, else 0).
#include <utility>

#include "sphlab/pair_pass.hpp"

namespace sphlab {
namespace {

class DeltaSph : public PairTerm {
 public:
  DeltaSph(const Params& params, const SceneContext& context)
      : coefficient_(2.0 * params.number("delta") * context.h * context.c0),
        eta2_(0.01 * context.h * context.h),
        dimension_(context.dimension),
        fourtakas_(params.string("form") == "fourtakas"),
        antuono_(params.string("form") == "antuono"),
        hydrostatic_{-context.rho0 * context.gravity[0] / (context.c0 * context.c0),
                     -context.rho0 * context.gravity[1] / (context.c0 * context.c0),
                     -context.rho0 * context.gravity[2] / (context.c0 * context.c0)} {}
  bool reads_from(Kind kind) const override { return !fourtakas_ || kind == Kind::fluid; }
  std::vector<std::string> reads() const override {
    return antuono_ ? std::vector<std::string>{"grad_rho"} : std::vector<std::string>{};
  }
  void add_fields(ParticleSet& particles) const override {
    if (fourtakas_) particles.add_field("fluid_role");
  }
  void prepare(const SweepView& view) override {
    fields_ = PairFields(view.particles);
    drho_ = view.particles.field("drho");
    if (fourtakas_) {
      double* fluid = view.particles.field("fluid_role");
      const std::uint8_t* kind = view.particles.kind();
      for_each_row_in_parallel(view.particles, [&](std::size_t i) {
        fluid[i] = kind[i] == static_cast<std::uint8_t>(Kind::fluid) ? 1.0 : 0.0;
      });
      fluid_ = fluid;
    }
    if (antuono_)
      gradient_ = std::as_const(view.particles).vector_field(ParticleSet::vector_component_names("grad_rho"));
  }
  /// The same in both sweeps: rho, V, the fluid role (fourtakas) and the gradient (antuono) at j.
  std::vector<std::string> neighbour_fields() const override {
    std::vector<std::string> names{"rho", "volume"};
    if (fourtakas_) names.push_back("fluid_role");
    if (antuono_)
      for (const auto& name : component_names(ParticleSet::vector_component_names("grad_rho"), dimension_))
        names.push_back(name);
    return names;
  }
  bool accumulates_pairs_once() const override { return true; }
  std::vector<std::string> shared_fields(int) const override { return {"drho"}; }
  void accumulate_once(const PairOnceBlock& block) const override {
    const double *rho_i = block.at_rows(fields_.rho), *rho_j = block.at_neighbours(fields_.rho),
                 *volume_i = block.at_rows(fields_.volume), *volume_j = block.at_neighbours(fields_.volume),
                 *r2 = block.r2, *F = block.F;
    const double coefficient = coefficient_, eta2 = eta2_;
    double* shares = block.shares_of(drho_);
    with_dimension(block.dimension, [&](auto dim) {
      constexpr int D = decltype(dim)::value;
      const auto dx = block.dx;
      if (antuono_) {  // g = -2 delta h c0 F [(rho_j - rho_i) + (g_i + g_j) . x_ij / 2]
        std::array<const double*, D> gradient_i, gradient_j;
        for (int d = 0; d < D; ++d) {
          gradient_i[d] = block.at_rows(gradient_[d]);
          gradient_j[d] = block.at_neighbours(gradient_[d]);
        }
        add_symmetric(block, nullptr, drho_, shares, [&](std::uint32_t k) {
          double mean_gradient = 0;
          for (int d = 0; d < D; ++d) mean_gradient += (gradient_i[d][k] + gradient_j[d][k]) * dx[d][k];
          const double g = -coefficient * (rho_j[k] - rho_i[k] + 0.5 * mean_gradient) * F[k];
          return PairWeights{g * volume_j[k], -g * volume_i[k]};
        });
        return;
      }
      if (fourtakas_) {
        const double *fluid_i = block.at_rows(fluid_), *fluid_j = block.at_neighbours(fluid_);
        const double* hydrostatic = hydrostatic_;
        add_symmetric(block, nullptr, drho_, shares, [&](std::uint32_t k) {
          double difference = rho_j[k] - rho_i[k];
          for (int d = 0; d < D; ++d) difference -= hydrostatic[d] * dx[d][k];
          const double g = -coefficient * fluid_i[k] * fluid_j[k] * difference * F[k] * r2[k] / (r2[k] + eta2);
          return PairWeights{g * volume_j[k], -g * volume_i[k]};
        });
        return;
      }
      add_symmetric(block, nullptr, drho_, shares, [&](std::uint32_t k) {
        const double g = -coefficient * (rho_j[k] - rho_i[k]) * F[k] * r2[k] / (r2[k] + eta2);
        return PairWeights{g * volume_j[k], -g * volume_i[k]};
      });
    });
  }
  void accumulate(const PairBlock& block) const override {
    const double *rho_j = block.at_neighbours(fields_.rho), *volume_j = block.at_neighbours(fields_.volume),
                 *r2 = block.r2, *F = block.F;
    const double eta2 = eta2_;
    const auto dx = block.dx;
    for_each_particle(block, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      const double rho_i = fields_.rho[i];
      double sum;
      if (antuono_) {  // psi . grad W = -2 F [(rho_j - rho_i) + (g_i + g_j) . x_ij / 2]
        const Vector<D> g_i = row<D>(gradient_, i);
        std::array<const double*, D> gradient_j;
        for (int d = 0; d < D; ++d) gradient_j[d] = block.at_neighbours(gradient_[d]);
        sum = weighted_total(block, begin, end, [&](std::uint32_t k) {
          double mean_gradient = 0;
          for (int d = 0; d < D; ++d) mean_gradient += (g_i[d] + gradient_j[d][k]) * dx[d][k];
          return -(rho_j[k] - rho_i + 0.5 * mean_gradient) * F[k] * volume_j[k];
        });
      } else if (fourtakas_) {  // fluid pairs only (images too): fluid_j is 0 for the others
        const double* fluid_j = block.at_neighbours(fluid_);
        const double* hydrostatic = hydrostatic_;
        sum = weighted_total(block, begin, end, [&](std::uint32_t k) {
          double difference = rho_j[k] - rho_i;  // minus rho_j^H - rho_i^H
          for (int d = 0; d < D; ++d) difference -= hydrostatic[d] * dx[d][k];
          return -fluid_j[k] * difference * F[k] * r2[k] / (r2[k] + eta2) * volume_j[k];
        });
      } else {  // psi_ij . grad_i W_ij = 2 (rho_j - rho_i) (-x_ij) . F x_ij / (r^2 + eta^2)
        sum = weighted_total(block, begin, end, [&](std::uint32_t k) {
          return -(rho_j[k] - rho_i) * F[k] * r2[k] / (r2[k] + eta2) * volume_j[k];
        });
      }
      drho_[i] += coefficient_ * sum;
    });
  }

 private:
  double coefficient_;  ///< 2 delta h c0
  double eta2_;
  int dimension_;
  bool fourtakas_, antuono_;
  double hydrostatic_[3];  ///< -rho0 g / c0^2: rho_j^H - rho_i^H = hydrostatic_ . x_ij
  PairFields fields_;
  double* drho_ = nullptr;
  const double* fluid_ = nullptr;            ///< fluid_role (form fourtakas)
  std::array<const double*, 3> gradient_{};  ///< <grad rho> (form antuono)
};

const Registrar<DeltaSph> registrar{
    {"density_diffusion",
     "delta_sph",
     "delta-SPH density diffusion, delta h c0 sum psi_ij . grad W_ij V_j (Molteni-Colagrossi, Fourtakas or Antuono)",
     "Molteni & Colagrossi, Comput. Phys. Commun. 180 (2009) 861; Fourtakas et al., Comput. Fluids 190 (2019) 346; "
     "Antuono et al., Comput. Phys. Commun. 181 (2010) 532",
     {ParamSpec::number("delta", 0.1, 0.0, 1.0, "-", "diffusion coefficient (0.1 is the usual choice)"),
      ParamSpec::choice(
          "form", "molteni_colagrossi", {"molteni_colagrossi", "fourtakas", "antuono"},
          "molteni_colagrossi: every neighbour; fourtakas: hydrostatic part removed, fluid pairs only; antuono: "
          "renormalised gradients removed (needs renormalised_density_gradient)")}}};

}  // namespace
}  // namespace sphlab
