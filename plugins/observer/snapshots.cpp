// Particle snapshots in the scene's output.formats: VTK XML (particles/frame_NNNNNN.vtu and
// the series particles.pvd for ParaView) and/or CSV (particles/frame_NNNNNN.csv with
// particles/frames.csv listing frame,t,file). Every particle field is written.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "sphlab/output.hpp"
#include "sphlab/simulation.hpp"

namespace sphlab {
namespace {

class Snapshots : public Observer {
 public:
  Snapshots(const Params& params, const SceneContext& context)
      : interval_(observer_interval(params, context)),
        formats_(context.output_formats),
        include_ghosts_(params.boolean("include_ghosts")) {
    if (formats_.empty())
      throw InputError("", "snapshots selected but /output/formats is empty",
                       "add \"vtu\" or \"csv\" to /output/formats");
  }
  double interval() const override { return interval_; }
  bool writes(const std::string& format) const {
    return std::find(formats_.begin(), formats_.end(), format) != formats_.end();
  }

  void start(const Simulation& simulation) override {
    output_dir_ = simulation.context().output_dir;
    folder_ = output_dir_ / "particles";
    std::filesystem::create_directories(folder_);
  }

  void observe(const Simulation& simulation) override {
    const ParticleSet& p = simulation.particles();
    const std::size_t count = include_ghosts_ ? p.total_count() : p.fluid_count();
    std::vector<std::string> fields;
    for (const auto& name : p.field_names()) {
      const auto& pos = ParticleSet::position_names();
      if (std::find(pos.begin(), pos.end(), name) == pos.end()) fields.push_back(name);
    }
    const std::string stem = fmt::format("frame_{:06d}", frame_);
    if (writes("vtu")) {
      write_file_atomic(folder_ / (stem + ".vtu"), vtu_text(p, count, fields));
      series_.emplace_back(simulation.time(), "particles/" + stem + ".vtu");
      write_file_atomic(output_dir_ / "particles.pvd", pvd_text(series_));
    }
    if (writes("csv")) {
      write_file_atomic(folder_ / (stem + ".csv"), csv_text(p, count, fields));
      frames_csv_ += fmt::format("{},{:.10g},{}.csv\n", frame_, simulation.time(), stem);
      write_file_atomic(folder_ / "frames.csv", "frame,t,file\n" + frames_csv_);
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
    if (writes("csv")) write_file_atomic(folder_ / "frames.csv", "frame,t,file\n" + frames_csv_);
  }

 private:
  static std::string csv_text(const ParticleSet& p, std::size_t count, const std::vector<std::string>& fields) {
    const auto x = p.vector_field(ParticleSet::position_names());
    std::vector<std::string> columns;
    for (int d = 0; d < p.dimension(); ++d) columns.push_back(ParticleSet::position_names()[d]);
    columns.insert(columns.end(), fields.begin(), fields.end());
    std::string s = join(columns, ",") + "\n";
    std::vector<const double*> data;
    for (const auto& f : fields) data.push_back(p.field(f));
    for (std::size_t i = 0; i < count; ++i) {
      for (int d = 0; d < p.dimension(); ++d) s += fmt::format("{}{:.10g}", d ? "," : "", x[d][i]);
      for (const double* f : data) s += fmt::format(",{:.10g}", f[i]);
      s += '\n';
    }
    return s;
  }

  double interval_;
  std::vector<std::string> formats_;
  bool include_ghosts_;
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
     {observer_interval_param(), ParamSpec::boolean("include_ghosts", false, "also write the ghost particles")}}};

}  // namespace
}  // namespace sphlab
