// Pressure at fixed sensor points (on a wall or an obstacle face), interpolated from the
// fluid particles within the support, as gauge pressure p - p(rho0):
//   shepard:   p(x) = sum_j V_j W_j p_j / sum_j V_j W_j;
//   corrected: the first-order (linear) moving least-squares fit, p(x) = a from
//              min sum_j V_j W_j (p_j - a - b . (x_j - x))^2, exact for linear fields also
//              where the support is cut by a wall (Shepard's value there is the average over
//              the fluid side, biased by the gradient across it); Shepard where the fit's
//              moment matrix is ill-conditioned (a few particles only).
// A point where sum_j V_j W_j < dry_threshold is dry: p = 0 (as a sensor in air reads).
// With sensor_size > 0 the value is the mean over the sensor face (experiments report the
// face mean): a segment (2D) or a disc (3D) of that diameter normal to `normal`, sampled at
// sensor_points points along each tangential direction. With standoff > 0 the sensor samples
// that far from its position along its normal, into the fluid: a wall of particles has its
// effective surface about dx/2 beyond its outer layer, which need not be the solid's surface
// (the wall particles sit on the fluid lattice), and wall-particle models keep the fluid a
// further gap away, so a sensor exactly on the solid's face can read dry.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "fluid_sampling.hpp"
#include "sphlab/dimension.hpp"
#include "sphlab/series_observer.hpp"

namespace sphlab {
namespace {

class PressureProbe : public SeriesObserver {
 public:
  PressureProbe(const Params& params, const SceneContext& context)
      : SeriesObserver(params, context, params.string("file"), sensor_columns(params, "p", "_Pa")),
        corrected_(params.string("method") == "corrected"),
        dry_threshold_(params.number("dry_threshold")),
        dimension_(context.dimension) {
    const auto positions = params.vector_list("positions");
    for (std::size_t k = 0; k < positions.size(); ++k)
      if (static_cast<int>(positions[k].size()) != dimension_)
        throw InputError(
            "/positions/" + std::to_string(k),
            "has " + std::to_string(positions[k].size()) + " components in a " + std::to_string(dimension_) + "D scene",
            "give each position as [x, y" + std::string(dimension_ == 3 ? ", z]" : "]"));
    const double size = params.number("sensor_size"), standoff = params.number("standoff");
    const auto normals = sensor_normals(params, positions.size(), size > 0 || standoff > 0);
    for (std::size_t k = 0; k < positions.size(); ++k) {
      std::vector<std::array<double, 3>> points;
      for (const auto& offset : sensor_offsets(normals[k], size, params.integer("sensor_points"))) {
        std::array<double, 3> point{0, 0, 0};
        for (int d = 0; d < dimension_; ++d) point[d] = positions[k][d] + standoff * normals[k][d] + offset[d];
        points.push_back(point);
      }
      sensors_.push_back(std::move(points));
    }
  }
  bool runs_on_ranks() const override { return true; }
  void observe(const Simulation& simulation) override {
    const double reference = simulation.equation_of_state().pressure(simulation.context().rho0);
    const double* pressure = simulation.particles().field("p");
    std::vector<double> row{simulation.time()};
    for (const auto& points : sensors_) {
      double sum = 0;
      for (const auto& point : points)
        if (simulation.owns_point(point.data()))
          sum += with_dimension(dimension_, [&](auto dim) {
            return interpolate<decltype(dim)::value>(simulation, pressure, reference, point.data());
          });
      row.push_back(sum / static_cast<double>(points.size()));
    }
    simulation.reductions().sum(row.data() + 1, row.size() - 1);  // each point on one rank
    append(row);
  }

 private:
  /// Each sensor's unit normal, from `normals` (one per position) or `normal` (all); zero when
  /// none is needed and none is given.
  std::vector<Eigen::Vector3d> sensor_normals(const Params& params, std::size_t count, bool needed) const {
    const auto listed = params.has("normals") ? params.vector_list("normals") : std::vector<std::vector<double>>{};
    if (!listed.empty() && listed.size() != count)
      throw InputError(
          "/normals", "gives " + std::to_string(listed.size()) + " normals for " + std::to_string(count) + " positions",
          "give one normal per position, or one for all in normal");
    std::vector<Eigen::Vector3d> normals;
    for (std::size_t k = 0; k < count; ++k) {
      const auto given = listed.empty() ? params.vector("normal") : listed[k];
      const std::string pointer = listed.empty() ? "/normal" : "/normals/" + std::to_string(k);
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      for (std::size_t d = 0; d < given.size() && d < 3; ++d) n[static_cast<int>(d)] = given[d];
      const bool valid = static_cast<int>(given.size()) == dimension_ && n.norm() > 0;
      if (needed && !valid)
        throw InputError(pointer,
                         "sensor_size > 0 or standoff > 0 needs the sensor face's normal, a nonzero " +
                             std::to_string(dimension_) + "-vector pointing into the fluid",
                         "give normal (or normals), e.g. [-1, 0] for a sensor on a right-hand wall");
      normals.push_back(valid ? n.normalized() : n);
    }
    return normals;
  }

  /// Offsets of the sample points over a sensor face from its centre (one point: the centre).
  std::vector<std::array<double, 3>> sensor_offsets(const Eigen::Vector3d& n, double size, int m) const {
    if (size == 0) return {{0, 0, 0}};
    // Tangents: 2D the in-plane perpendicular; 3D two orthonormal vectors perpendicular to n.
    Eigen::Vector3d t1 =
        dimension_ == 2
            ? Eigen::Vector3d(-n.y(), n.x(), 0)
            : n.cross(std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).normalized();
    const Eigen::Vector3d t2 = n.cross(t1);
    std::vector<std::array<double, 3>> offsets;
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < (dimension_ == 3 ? m : 1); ++b) {
        const double u = size * ((a + 0.5) / m - 0.5), w = dimension_ == 3 ? size * ((b + 0.5) / m - 0.5) : 0;
        if (dimension_ == 3 && u * u + w * w > 0.25 * size * size) continue;  // inside the disc
        const Eigen::Vector3d offset = u * t1 + w * t2;
        offsets.push_back({offset.x(), offset.y(), offset.z()});
      }
    return offsets;
  }

  template <int D>
  double interpolate(const Simulation& simulation, const double* pressure, double reference,
                     const double* point) const {
    using Basis = Eigen::Matrix<double, D + 1, 1>;
    Eigen::Matrix<double, D + 1, D + 1> moments = Eigen::Matrix<double, D + 1, D + 1>::Zero();
    Basis rhs = Basis::Zero();
    double weight = 0, weighted = 0;
    for_each_fluid_sample(simulation, point, [&](std::uint32_t j, double vw, const double* d) {
      const double p = pressure[j] - reference;
      weight += vw;
      weighted += vw * p;
      if (!corrected_) return;
      Basis basis;
      basis[0] = 1;
      for (int a = 0; a < D; ++a) basis[a + 1] = d[a];
      moments.noalias() += vw * basis * basis.transpose();
      rhs += (vw * p) * basis;
    });
    if (weight < dry_threshold_) return 0.0;
    if (corrected_) {
      // Scaled by h so the condition number compares like terms.
      const double h = simulation.context().h;
      Eigen::Matrix<double, D + 1, D + 1> scale = Eigen::Matrix<double, D + 1, D + 1>::Identity();
      for (int a = 1; a <= D; ++a) scale(a, a) = 1 / h;
      const Eigen::Matrix<double, D + 1, D + 1> scaled = scale * moments * scale;
      const Eigen::LDLT<Eigen::Matrix<double, D + 1, D + 1>> fit(scaled);
      const auto pivots = fit.vectorD().cwiseAbs();
      if (fit.info() == Eigen::Success && pivots.minCoeff() > 1e-6 * pivots.maxCoeff())
        return fit.solve(scale * rhs)[0];
    }
    return weighted / weight;
  }

  bool corrected_;
  double dry_threshold_;
  int dimension_;
  std::vector<std::vector<std::array<double, 3>>> sensors_;  ///< sample points of each sensor
};

const Registrar<PressureProbe> registrar{
    {"observer",
     "pressure_probe",
     "writes FILE (pressure_probes.csv): gauge pressure at sensor points, one column per probe",
     "first-order MLS interpolation: Belytschko et al., J. Comput. Appl. Math. 74 (1996) 111",
     {observer_interval_param(),
      ParamSpec::vector_list("positions", nullptr, "m", "sensor centres, [x, y] or [x, y, z] each").must_be_given(),
      ParamSpec::string_list("names", json::array(), "column names, one per position (default p1, p2, ...)"),
      ParamSpec::choice("method", "corrected", {"corrected", "shepard"},
                        "corrected: first-order MLS (exact for linear p); shepard: kernel-weighted mean"),
      ParamSpec::number("sensor_size", 0.0, 0.0, 1.0, "m", "sensor face diameter to average over (0: a point)"),
      ParamSpec::vector("normal", json::array({0, 0}), "-",
                        "normal of the sensor faces, into the fluid (with sensor_size > 0 or standoff > 0)"),
      ParamSpec::vector_list("normals", nullptr, "-", "one normal per position instead of normal"),
      ParamSpec::number("standoff", 0.0, 0.0, 1.0, "m",
                        "distance along the normal into the fluid where the sensor samples (0: at the position)"),
      ParamSpec::integer("sensor_points", 5, 1, 50, "sample points across the sensor face, per direction"),
      ParamSpec::number("dry_threshold", 0.1, 0.0, 1.0, "-", "kernel sum below which a point is dry (p = 0)"),
      ParamSpec::string("file", "pressure_probes.csv",
                        "output file name (several probes observers need distinct names)")}}};

}  // namespace
}  // namespace sphlab
