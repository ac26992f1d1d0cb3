// Transport velocity formulation (Adami, Hu & Adams 2013), the transport velocity: particles
// are advected with v~ = v + dv_tv (the position update only, like XSPH and shifting), where a
// uniform background pressure p_b pushes them towards an even distribution,
//   dv_tv_i = -(dt / 2) (p_b / m_i) sum_j (V_i^2 + V_j^2) grad_i W_ij   (eq. 13-14, with
// v~(t + dt/2) = v(t + dt/2) + dt/2 a_b of their kick-drift-kick step). dv_tv is kept in the
// field tvf_dv, which transport_velocity_stress reads for the momentum and density terms of
// v~ - v (eq. 9). p_b = ratio * rho0 c0^2 (their choice: ratio 1). Meant for confined flows:
// at a free surface the background pressure has no counterpart and pulls particles inwards.
#include "sphlab/pair_pass.hpp"

namespace sphlab {
namespace {

class TransportVelocity : public PositionCorrectionTerm {
 public:
  TransportVelocity(const Params& params, const SceneContext& context)
      : background_pressure_(params.number("background_pressure_ratio") * context.rho0 * context.c0 * context.c0) {}
  /// In the correction stage, so that the stress term of the rates stage reads every dv_tv_j.
  SweepStage stage() const override { return SweepStage::correction; }
  void add_fields(ParticleSet& particles) const override {
    PositionCorrectionTerm::add_fields(particles);
    particles.add_vector_field("tvf_dv");
  }
  std::vector<std::string> provides() const override { return {"tvf_dv"}; }
  void prepare(const SweepView& view) override {
    ParticleSet& p = view.particles;
    volume_ = p.field("volume");
    mass_ = p.field("mass");
    correction_ = p.vector_field(ParticleSet::position_correction_names());
    dv_ = p.vector_field(ParticleSet::vector_component_names("tvf_dv"));
    scale_ = -0.5 * view.dt * background_pressure_;
  }
  void accumulate(const PairBlock& block) const override {
    const double *volume = volume_, *F = block.F;
    const std::uint32_t* jj = block.j;
    for_each_particle(block, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      const double V_i2 = volume[i] * volume[i];
      const Vector<D> dv = (scale_ / mass_[i]) * weighted_sum<D>(block, block.dx, begin, end, [&](std::uint32_t k) {
                             const double V_j = volume[jj[k]];
                             return (V_i2 + V_j * V_j) * F[k];
                           });
      for (int d = 0; d < D; ++d) dv_[d][i] = dv[d];
      add_to_row<D>(correction_, i, dv);
    });
  }

 private:
  double background_pressure_;  ///< p_b [Pa]
  double scale_ = 0;            ///< -(dt / 2) p_b
  const double *volume_ = nullptr, *mass_ = nullptr;
  std::array<double*, 3> correction_{}, dv_{};
};

const Registrar<TransportVelocity> registrar{
    {"correction",
     "transport_velocity",
     "advection with v + dv, dv = -(dt/2) (p_b/m_i) sum (V_i^2 + V_j^2) grad W_ij (confined flows)",
     "Adami, Hu & Adams, J. Comput. Phys. 241 (2013) 292, eq. 13-14",
     {ParamSpec::number("background_pressure_ratio", 1.0, 0.0, 100.0, "-",
                        "p_b / (rho0 c0^2), the background pressure (Adami et al.: 1)")}}};

}  // namespace
}  // namespace sphlab
