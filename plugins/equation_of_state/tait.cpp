// Tait equation of state (paper eq. 26): P = B [(rho/rho0)^gamma - 1] + P_b, B = c0^2 rho0 / gamma,
// with an optional background pressure P_b (0 in the paper; it keeps P positive in flows
// without gravity, against the tensile instability).
#include <algorithm>
#include <cmath>

#include "sphlab/interfaces.hpp"

namespace sphlab {
namespace {

class Tait : public EquationOfState {
 public:
  Tait(const Params& params, const SceneContext& context)
      : gamma_(params.number("gamma")),
        rho0_(context.rho0),
        c0_(context.c0),
        b_(c0_ * c0_ * rho0_ / gamma_),
        background_(params.number("background_pressure")),
        floor_(params.boolean("clamp_negative") ? 0.0 : -b_ + background_) {}
  double pressure(double rho) const override {
    return std::max(floor_, b_ * (std::pow(rho / rho0_, gamma_) - 1.0) + background_);
  }
  double density(double p) const override { return rho0_ * std::pow((p - background_) / b_ + 1.0, 1.0 / gamma_); }
  double sound_speed(double rho) const override { return c0_ * std::pow(rho / rho0_, 0.5 * (gamma_ - 1.0)); }
  void update(const double* rho, double* p, double* c, std::size_t n) const override {
    const auto count = static_cast<std::ptrdiff_t>(n);
    const bool seven = gamma_ == 7.0;  // the paper's gamma: integer powers, no pow()
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t i = 0; i < count; ++i) {
      const double ratio = rho[i] / rho0_;
      double power;
      if (seven) {
        const double r2 = ratio * ratio;
        power = r2 * r2 * r2 * ratio;
      } else {
        power = std::pow(ratio, gamma_);
      }
      p[i] = std::max(floor_, b_ * (power - 1.0) + background_);
      if (c != nullptr) c[i] = std::sqrt(gamma_ * b_ * power / rho[i]);  // c^2 = dP/drho
    }
  }

 private:
  double gamma_, rho0_, c0_, b_, background_;
  double floor_;  ///< lowest pressure: P_b - B (none) or 0 (clamp_negative)
};

const Registrar<Tait> registrar{
    {"equation_of_state",
     "tait",
     "weakly compressible Tait EOS, c0 from the scene's material (paper eq. 26)",
     "Batchelor (1967); Monaghan, J. Comput. Phys. 110 (1994) 399",
     {ParamSpec::number("gamma", 7.0, 1.0, 10.0, "-", "polytropic exponent (paper: 7)"),
      ParamSpec::number("background_pressure", 0.0, 0.0, 1e9, "Pa", "P_b added to the Tait pressure (paper: 0)"),
      ParamSpec::boolean("clamp_negative", false,
                         "clamp negative pressures to 0 (no tension at free surfaces; paper: off)")}}};

}  // namespace
}  // namespace sphlab
