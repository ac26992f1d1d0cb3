// Generalised wall boundary (Adami, Hu & Adams 2012), as PySPH and TrixiParticles use it: the
// solid walls of the domain are filled with `layers` layers of wall particles
// (framework/src/wall_geometry.cpp) that are not integrated. Before the rate sweep, a
// wall_state sweep gives each wall particle w the pressure the fluid implies there (eq. 27):
//   p_w = [ sum_f p_f W_wf + (g - a_w) . sum_f rho_f (x_w - x_f) W_wf ] / sum_f W_wf
// over its fluid neighbours f (a_w = 0: the walls are at rest), the density from the
// inverse EOS, rho_w = rho(p_w) (eq. 28), and the volume m_w / rho_w; a wall particle
// without fluid neighbours takes p_w = 0. The rate terms then see wall particles as
// neighbours like any other. Walls carry their own (zero) velocity into every term; the
// no-slip velocity extrapolation of Adami's viscous term is not implemented.
#include <cmath>

#include "boundary/wall_particle_params.hpp"
#include "sphlab/pair_pass.hpp"

namespace sphlab {
namespace {

/// The wall_state sweep: wall pressure, density, volume (and sound speed) from the fluid.
class WallPressureFromFluid : public PairTerm {
 public:
  explicit WallPressureFromFluid(const SceneContext& context) : gravity_(context.gravity) {}
  SweepStage stage() const override { return SweepStage::wall_state; }
  bool acts_on(Kind kind, const StateLayout&) const override { return kind == Kind::wall; }
  bool reads_from(Kind kind) const override { return kind == Kind::fluid; }
  /// The wall state it sets, which periodic images of wall particles must carry too.
  std::vector<std::string> provides() const override { return {"p", "rho", "volume", "c"}; }
  void prepare(const SweepView& view) override {
    ParticleSet& p = view.particles;
    eos_ = &view.equation_of_state;
    fields_ = PairFields(p);
    kind_ = p.kind();
    pressure_ = p.field("p");
    rho_ = p.field("rho");
    volume_ = p.field("volume");
    sound_speed_ = p.has_field("c") ? p.field("c") : nullptr;
  }
  void accumulate(const PairBlock& block) const override {
    const PairFields& f = fields_;
    for_each_particle(block, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      double shepard = 0, pressure_sum = 0, hydrostatic = 0;
      for (std::uint32_t k = begin; k < end; ++k) {
        const std::uint32_t j = block.j[k];
        if (kind_[j] != static_cast<std::uint8_t>(Kind::fluid)) continue;
        const double W = block.W[k];
        double g_dot_x = 0;  // g . (x_w - x_f)
        for (int d = 0; d < D; ++d) g_dot_x += gravity_[d] * block.dx[d][k];
        shepard += W;
        pressure_sum += pressure_[j] * W;
        hydrostatic += f.rho[j] * g_dot_x * W;
      }
      const double p_w = shepard > 0 ? (pressure_sum + hydrostatic) / shepard : 0.0;
      pressure_[i] = p_w;
      rho_[i] = eos_->density(p_w);
      volume_[i] = f.mass[i] / rho_[i];
      if (sound_speed_ != nullptr) sound_speed_[i] = eos_->sound_speed(rho_[i]);
    });
  }

 private:
  std::array<double, 3> gravity_;
  const EquationOfState* eos_ = nullptr;
  PairFields fields_;
  const std::uint8_t* kind_ = nullptr;
  double *pressure_ = nullptr, *rho_ = nullptr, *volume_ = nullptr, *sound_speed_ = nullptr;
};

class GeneralisedWall : public Boundary {
 public:
  GeneralisedWall(const Params& params, const SceneContext& context)
      : context_(context), layers_(wall_layers(params, context, "generalised_wall")) {}
  WallParticleSpec wall_particles() const override { return {layers_, false, true}; }
  std::vector<std::unique_ptr<PairTerm>> pair_terms() const override {
    std::vector<std::unique_ptr<PairTerm>> terms;
    terms.push_back(std::make_unique<WallPressureFromFluid>(context_));
    return terms;
  }
  void update_ghosts(ParticleSet& particles) const override { particles.resize_halos(0); }

 private:
  SceneContext context_;
  int layers_;
};

const Registrar<GeneralisedWall> registrar{
    {"boundary",
     "generalised_wall",
     "generalised wall boundary: wall-particle pressure from the fluid by a Shepard sum with the hydrostatic term",
     "Adami, Hu & Adams, J. Comput. Phys. 231 (2012) 7057, eqs. 27-28",
     {wall_layers_param()}}};

}  // namespace
}  // namespace sphlab
