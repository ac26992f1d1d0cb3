// XSPH position correction (paper eq. 29): particles move with
//   v_i - epsilon sum_j (m_j / rho_j) v_ij W_ij
// (Monaghan 1989/1994 writes the pair mean rhobar_ij for rho_j: option "density").
// The correction enters the position update only, through the vcorr_* fields.
#include "sphlab/pair_pass.hpp"

namespace sphlab {
namespace {

class Xsph : public PairTerm {
 public:
  Xsph(const Params& params, const SceneContext&)
      : epsilon_(params.number("epsilon")), pair_mean_(params.string("density") == "pair_mean") {}
  void add_fields(ParticleSet& particles) const override {
    for (int d = 0; d < particles.dimension(); ++d) particles.add_field(ParticleSet::position_correction_names()[d]);
  }
  std::vector<std::string> accumulated_fields(int dimension) const override {
    const auto& names = ParticleSet::position_correction_names();
    return {names.begin(), names.begin() + dimension};
  }
  void accumulate(Simulation& simulation) const override {
    ParticleSet& particles = simulation.particles();
    const PairFields f(particles);
    const auto correction = particles.vector_field(ParticleSet::position_correction_names());
    const NeighbourList& list = simulation.neighbours();
    for_each_fluid_particle(simulation, [&](auto dim, std::size_t i, std::uint32_t begin, std::uint32_t end) {
      constexpr int D = decltype(dim)::value;
      double sum[3] = {0, 0, 0};
      for (std::uint32_t k = begin; k < end; ++k) {
        const std::uint32_t j = list.index[k];
        const double density = pair_mean_ ? 0.5 * (f.rho[i] + f.rho[j]) : f.rho[j];
        const double s = f.mass[j] / density * list.W[k];
        for (int d = 0; d < D; ++d) sum[d] += s * (f.v[d][i] - f.v[d][j]);
      }
      for (int d = 0; d < D; ++d) correction[d][i] -= epsilon_ * sum[d];
    });
  }

 private:
  double epsilon_;
  bool pair_mean_;
};

const Registrar<Xsph> registrar{
    {"viscosity",
     "xsph",
     "XSPH position correction, v_i - eps sum_j (m_j/rho_j) v_ij W_ij (paper eq. 29)",
     "Monaghan, J. Comput. Phys. 82 (1989) 1; Zheng & Duan (2010) eq. 29",
     {ParamSpec::number("epsilon", 0.03, 0.0, 1.0, "-", "correction strength (paper: 0.03)"),
      ParamSpec::choice("density", "neighbour", {"neighbour", "pair_mean"},
                        "rho_j as in the paper, or the pair mean (rho_i + rho_j)/2 as in Monaghan 1994")}}};

}  // namespace
}  // namespace sphlab
