// Particle snapshots in the scene's output.formats: VTK XML (particles/frame_NNNNNN.vtu and
// the series particles.pvd for ParaView) and/or CSV (particles/frame_NNNNNN.csv with
// particles/frames.csv listing frame,t,file). The fields written are chosen by `fields`.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "sphlab/output.hpp"
#include "sphlab/simulation.hpp"

namespace sphlab {
namespace {

class Snapshots : public Observer {
 public:
  Snapshots(const Params& params, const SceneContext& context)
      : interval_(observer_interval(params, context)),
        formats_(context.output_formats),
        include_ghosts_(params.boolean("include_ghosts")),
        requested_(params.string_list("fields")) {
    if (formats_.empty())
      throw InputError("", "snapshots selected but /output/formats is empty",
                       "add \"vtu\" or \"csv\" to /output/formats");
  }
  double interval() const override { return interval_; }
  bool writes(const std::string& format) const {
    return std::find(formats_.begin(), formats_.end(), format) != formats_.end();
  }

  void start(const Simulation& simulation) override {
    if (include_ghosts_ && simulation.communicator().distributed())
      throw InputError("/include_ghosts", "ghosts are rebuilt on each rank and not gathered",
                       "set include_ghosts to false, or run on one process");
    output_dir_ = simulation.context().output_dir;
    folder_ = output_dir_ / "particles";
    arrays_ = choose_arrays(simulation.particles(), requested_);
    std::filesystem::create_directories(folder_);
  }

  bool runs_on_ranks() const override { return true; }
  void observe(const Simulation& simulation) override {
    const ParticleSet& p = simulation.gathered_particles();  // every rank's, on rank 0
    const std::size_t count = include_ghosts_ ? p.total_count() : p.fluid_count();
    const std::string stem = fmt::format("frame_{:06d}", frame_);
    if (writes("vtu")) {
      write_file_atomic(folder_ / (stem + ".vtu"), vtu_text(p, count, arrays_));
      series_.emplace_back(simulation.time(), "particles/" + stem + ".vtu");
      write_file_atomic(output_dir_ / "particles.pvd", pvd_text(series_));
    }
    if (writes("csv")) {
      write_file_atomic(folder_ / (stem + ".csv"), csv_text(p, count));
      frames_csv_ += fmt::format("{},{:.10g},{}.csv\n", frame_, simulation.time(), stem);
      write_file_atomic(folder_ / "frames.csv", "frame,t [s],file\n" + frames_csv_);
    }
    ++frame_;
  }

  json save_state() const override {
    json frames = json::array();
    for (const auto& [t, file] : series_) frames.push_back({t, file});
    return {{"frame", frame_}, {"vtu_frames", frames}, {"frames_csv", frames_csv_}};
  }
  void restore_state(const json& state) override {
    frame_ = state["frame"];
    series_.clear();
    for (const auto& f : state["vtu_frames"]) series_.emplace_back(f[0].get<double>(), f[1].get<std::string>());
    frames_csv_ = state["frames_csv"];
    if (!series_.empty()) write_file_atomic(output_dir_ / "particles.pvd", pvd_text(series_));
    if (writes("csv")) write_file_atomic(folder_ / "frames.csv", "frame,t [s],file\n" + frames_csv_);
  }

 private:
  /// The arrays for the requested names: [] the physical fields, "all" every stored field, else
  /// any of velocity, acceleration, id, kind and the stored fields (vector and matrix fields by
  /// their name).
  static std::vector<VtuArray> choose_arrays(const ParticleSet& p, std::vector<std::string> names) {
    if (names.empty()) {
      names = {"velocity", "acceleration", "rho", "p", "mass", "id", "kind"};
      for (const char* optional : {"free_surface", "body"})
        if (p.has_field(optional)) names.push_back(optional);
    } else if (names == std::vector<std::string>{"all"}) {
      names = {"velocity", "acceleration", "id", "kind"};
      auto listed = [](const std::array<std::string, 3>& components, const std::string& field) {
        return std::find(components.begin(), components.end(), field) != components.end();
      };
      for (const auto& field : p.field_names())
        if (!listed(ParticleSet::position_names(), field) && !listed(ParticleSet::velocity_names(), field) &&
            !listed(ParticleSet::acceleration_names(), field) && field != "id")
          names.push_back(field);
    }
    std::vector<VtuArray> arrays;
    for (const auto& name : names) {
      std::vector<std::string> fields;
      if (name == "velocity" || name == "acceleration") {
        const auto& components = name == "velocity" ? ParticleSet::velocity_names() : ParticleSet::acceleration_names();
        fields.assign(components.begin(), components.begin() + p.dimension());
      } else if (name != "kind") {
        fields = p.stored_fields(name);
      }
      if (name != "kind" && fields.empty())
        throw InputError("/fields", "snapshots cannot write '" + name + "': no such particle field in this run",
                         "choose from velocity, acceleration, id, kind, all, " + join(p.field_names()));
      const auto type = name == "kind" ? VtuArray::Type::kind
                        : name == "id" ? VtuArray::Type::int64
                                       : VtuArray::Type::float64;
      const bool vector = fields.size() == static_cast<std::size_t>(p.dimension()) && fields.size() > 1;
      if (type != VtuArray::Type::float64 || fields.size() == 1 || vector)
        arrays.push_back({name, type, fields});
      else  // a matrix field: one array per component
        for (const auto& component : fields) arrays.push_back({component, type, {component}});
    }
    return arrays;
  }

  /// "name [unit]" for the fields the engine defines (per metre of depth in 2D); plugins'
  /// scratch fields as they are named.
  static std::string with_unit(const std::string& field, int dimension) {
    const std::string mass = dimension == 2 ? "kg/m" : "kg", volume = dimension == 2 ? "m^2" : "m^3";
    const std::map<std::string, std::string> units = {
        {"x", "m"},    {"y", "m"},      {"z", "m"},         {"vx", "m/s"},        {"vy", "m/s"},
        {"vz", "m/s"}, {"ax", "m/s^2"}, {"ay", "m/s^2"},    {"az", "m/s^2"},      {"rho", "kg/m^3"},
        {"p", "Pa"},   {"mass", mass},  {"volume", volume}, {"drho", "kg/m^3/s"}, {"c", "m/s"},
        {"id", "-"},   {"kind", "-"},   {"body", "-"},      {"free_surface", "-"}};
    const auto unit = units.find(field);
    return unit == units.end() ? field : field + " [" + unit->second + "]";
  }

  std::string csv_text(const ParticleSet& p, std::size_t count) const {
    const auto x = p.vector_field(ParticleSet::position_names());
    std::vector<std::string> columns;
    for (int d = 0; d < p.dimension(); ++d)
      columns.push_back(with_unit(ParticleSet::position_names()[d], p.dimension()));
    std::vector<const double*> data;
    bool kind = false;
    for (const VtuArray& a : arrays_) {
      if (a.type == VtuArray::Type::kind) kind = true;
      for (const auto& f : a.fields) columns.push_back(with_unit(f, p.dimension())), data.push_back(p.field(f));
    }
    if (kind) columns.push_back(with_unit("kind", p.dimension()));
    std::string s = join(columns, ",") + "\n";
    for (std::size_t i = 0; i < count; ++i) {
      for (int d = 0; d < p.dimension(); ++d) s += fmt::format("{}{:.10g}", d ? "," : "", x[d][i]);
      for (const double* f : data) s += fmt::format(",{:.10g}", f[i]);
      if (kind) s += fmt::format(",{}", p.kind()[i]);
      s += '\n';
    }
    return s;
  }

  double interval_;
  std::vector<std::string> formats_;
  bool include_ghosts_;
  std::vector<std::string> requested_;
  std::vector<VtuArray> arrays_;
  std::filesystem::path output_dir_, folder_;
  int frame_ = 0;
  std::vector<std::pair<double, std::string>> series_;
  std::string frames_csv_;
};

const Registrar<Snapshots> registrar{
    {"observer",
     "snapshots",
     "particle snapshots: VTU frames + particles.pvd and/or CSV frames + frames.csv (output.formats)",
     "VTK file formats (Kitware); ParaView",
     {observer_interval_param(), ParamSpec::boolean("include_ghosts", false, "also write the ghost particles"),
      ParamSpec::string_list("fields", json::array(),
                             "fields written; []: velocity, acceleration, rho, p, mass, id, kind (+ free_surface, "
                             "body when present); [\"all\"]: every field, scratch included")}}};

}  // namespace
}  // namespace sphlab
