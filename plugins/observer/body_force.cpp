// Force and moment on one body, the tank's walls or a solid of /solids, as the boundary model
// applies them: the reaction to the force the body exerts on the fluid (Simulation::body_loads:
// the rate terms swept with that body's wall-role neighbours, plus, for the tank, the
// boundary's own forces), F_body = -sum_i m_i a_i^body, and its moment about `moment_centre`,
// M = -sum_i (x_i - c) x m_i a_i^body, taken at the fluid particles (the pair forces act
// between particles up to one support apart, so the lever arm is uncertain by about h).
// 2D: per metre of depth, and only M_z.
#include <string>

#include "sphlab/series_observer.hpp"

namespace sphlab {
namespace {

std::vector<std::string> load_columns(int dimension) {
  if (dimension == 2) return {"t [s]", "fx_N", "fy_N", "mz_Nm"};
  return {"t [s]", "fx_N", "fy_N", "fz_N", "mx_Nm", "my_Nm", "mz_Nm"};
}

class BodyForce : public SeriesObserver {
 public:
  BodyForce(const Params& params, const SceneContext& context)
      : SeriesObserver(params, context, file_name(params), load_columns(context.dimension)),
        solid_(params.integer("solid")),
        dimension_(context.dimension) {
    if (solid_ >= static_cast<int>(context.solid_count))
      throw InputError("/solid",
                       "solid " + std::to_string(solid_) + " does not exist (the scene has " +
                           std::to_string(context.solid_count) + " in /solids)",
                       "give -1 for the tank or an index into /solids");
    const auto centre = params.vector("moment_centre");
    if (centre.size() != static_cast<std::size_t>(dimension_) && centre.size() != 3)
      throw InputError(
          "/moment_centre",
          "has " + std::to_string(centre.size()) + " components in a " + std::to_string(dimension_) + "D scene",
          "give a point with one component per axis");
    for (int d = 0; d < dimension_; ++d) centre_[d] = centre[d];  // in 2D a third component is ignored
  }
  bool needs_boundary_force() const override { return true; }
  bool runs_on_ranks() const override { return true; }
  void observe(const Simulation& simulation) override {
    const Simulation::BodyLoad& load = simulation.body_loads().at(static_cast<std::size_t>(solid_ + 1));
    // On the body: minus the load on the fluid; about c: M_c = M_0 - c x F (on the fluid).
    const auto& F = load.force;
    const auto& c = centre_;
    const double moment[3] = {load.moment[0] - (c[1] * F[2] - c[2] * F[1]),
                              load.moment[1] - (c[2] * F[0] - c[0] * F[2]),
                              load.moment[2] - (c[0] * F[1] - c[1] * F[0])};
    std::vector<double> row{simulation.time()};
    for (int d = 0; d < dimension_; ++d) row.push_back(-F[d]);
    for (int d = dimension_ == 2 ? 2 : 0; d < 3; ++d) row.push_back(-moment[d]);
    append(row);
  }

 private:
  static std::string file_name(const Params& params) {
    const int solid = params.integer("solid");
    return solid < 0 ? "body_force_tank.csv" : "body_force_solid" + std::to_string(solid) + ".csv";
  }
  int solid_;
  int dimension_;
  std::array<double, 3> centre_{0, 0, 0};
};

const Registrar<BodyForce> registrar{
    {"observer",
     "body_force",
     "writes body_force_tank.csv or body_force_solidK.csv: force and moment the fluid exerts on a body",
     "reaction to the boundary model's force on the fluid (momentum balance, as boundary_force)",
     {observer_interval_param(),
      ParamSpec::integer("solid", -1, -1, 253, "-1: the tank's walls; K: solid K of /solids"),
      ParamSpec::vector("moment_centre", json::array({0, 0, 0}), "m", "point the moment is taken about")}}};

}  // namespace
}  // namespace sphlab
