// Fixed time step (the paper: dt = 1e-4 s), refused when beyond the stability limits
// dt <= max_courant h / c0 (acoustic CFL, Monaghan 1992) and dt <= max_force_number sqrt(h/|g|).
#include <fmt/format.h>

#include <cmath>

#include "sphlab/interfaces.hpp"

namespace sphlab {
namespace {

class FixedTimeStep : public TimeStep {
 public:
  FixedTimeStep(const Params& params, const SceneContext& context) : dt_(params.number("dt")) {
    IssueList issues;
    const double acoustic_limit = params.number("max_courant") * context.h / context.c0;
    if (dt_ > acoustic_limit)
      issues.add(
          "/dt",
          fmt::format("dt = {:g} s exceeds the acoustic limit max_courant h / c0 = {:.3g} s (Courant number {:.3g})",
                      dt_, acoustic_limit, dt_ * context.c0 / context.h),
          fmt::format("use dt <= {:.3g} s, or raise max_courant to study instability", acoustic_limit));
    const double g = context.gravity_magnitude();
    if (g > 0) {
      const double force_limit = params.number("max_force_number") * std::sqrt(context.h / g);
      if (dt_ > force_limit)
        issues.add("/dt",
                   fmt::format("dt = {:g} s exceeds the body-force limit max_force_number sqrt(h/g) = {:.3g} s", dt_,
                               force_limit),
                   fmt::format("use dt <= {:.3g} s, or raise max_force_number", force_limit));
    }
    issues.throw_if_any();
  }
  double next_dt(const Simulation&) const override { return dt_; }
  double nominal_dt() const override { return dt_; }

 private:
  double dt_;
};

const Registrar<FixedTimeStep> registrar{
    {"time_step",
     "fixed",
     "constant dt, checked against the acoustic and body-force stability limits",
     "Monaghan, Annu. Rev. Astron. Astrophys. 30 (1992) 543 (CFL); Zheng & Duan (2010): dt = 1e-4 s",
     {ParamSpec::positive("dt", nullptr, "s", "time step").must_be_given(),
      ParamSpec::positive("max_courant", 0.4, "-", "largest accepted dt c0 / h"),
      ParamSpec::positive("max_force_number", 0.25, "-", "largest accepted dt / sqrt(h / |g|)")}}};

}  // namespace
}  // namespace sphlab
