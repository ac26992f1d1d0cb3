// Scene validation: resolve_scene() checks a raw scene section by section, collecting every
// problem with its JSON pointer; fills in defaults (the resolved JSON, written beside every
// run); derives the SceneContext; and gives the engine the same content in typed form.
#include "sphlab/scene.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <thread>

#include "scene_checks.hpp"
#include "sphlab/neighbours.hpp"
#include "sphlab/plugin_loader.hpp"
#include "sphlab/registry.hpp"

namespace sphlab {

using namespace scene_checks;

namespace {

std::size_t physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page_size = sysconf(_SC_PAGESIZE);
  return pages > 0 && page_size > 0 ? static_cast<std::size_t>(pages) * static_cast<std::size_t>(page_size) : 0;
}

/// One pass over a raw scene; each section reads raw_, writes its part of the resolved JSON
/// and the context, and adds what is wrong to issues_.
class SceneResolver {
 public:
  SceneResolver(const json& raw, Scene& scene) : raw_(raw), scene_(scene), c_(scene.context), out_(scene.resolved) {}

  void resolve() {
    if (!raw_.is_object())
      throw InputError("/", "a scene is a JSON object, got " + std::string(raw_.type_name()),
                       "see docs/scene-format.md");
    check_keys(raw_,
               {"name", "description", "plugins", "dimension", "domain", "fluid", "solids", "material", "models", "run",
                "output"},
               "", issues_);
    out_ = json::object();
    const json plugin_paths = load_plugins();
    header(plugin_paths);
    domain();
    material();
    solids();
    fluid();
    models();
    run();
    output();
    check_geometry();
    issues_.throw_if_any();
    derive_context();
    issues_.throw_if_any();
  }

 private:
  struct Block {
    Vec lo, hi;
    std::array<std::size_t, 3> n{1, 1, 1};
    bool ok = false;
  };

  json load_plugins();
  void header(const json& plugin_paths);
  void domain();
  void material();
  void solids();
  void fluid();
  void models();
  void run();
  void output();
  void check_geometry();
  void derive_context();

  const json& raw_;
  Scene& scene_;
  SceneContext& c_;
  json& out_;
  IssueList issues_;
  int D_ = 2;
  const char* example_vector_ = "[0, 0]";
  bool domain_ok_ = false;
  std::optional<double> given_c0_;
  double c0_factor_ = 10;
  std::vector<Block> blocks_;
  double t_end_ = 0;
};

// Plugin libraries first: the models they register are selected below. Relative paths are
// taken from the scene's folder; the resolved scene records absolute ones.
json SceneResolver::load_plugins() {
  c_.scene_folder =
      scene_.source.empty() ? std::filesystem::current_path() : std::filesystem::absolute(scene_.source).parent_path();
  json plugin_paths = json::array();
  if (!raw_.contains("plugins")) return plugin_paths;
  const json& list = raw_["plugins"];
  if (!list.is_array()) {
    issues_.add("/plugins", "expected a list of shared-library paths", "write \"plugins\": [\"path/libmodels.so\"]");
    return plugin_paths;
  }
  for (std::size_t k = 0; k < list.size(); ++k) {
    const std::string where = "/plugins/" + std::to_string(k);
    if (!list[k].is_string()) {
      issues_.add(where, "expected a path string, got " + list[k].dump(), "give the library's path");
      continue;
    }
    const std::filesystem::path path = c_.scene_folder / list[k].get<std::string>();
    try {
      load_plugin_library(path, where);
      plugin_paths.push_back(std::filesystem::weakly_canonical(path).string());
    } catch (const InputError& e) {
      for (const auto& issue : e.issues()) issues_.add(issue.pointer, issue.message, issue.fix);
    }
  }
  return plugin_paths;
}

void SceneResolver::header(const json& plugin_paths) {
  const json header =
      resolve_params({ParamSpec::string("name", "unnamed", "scene name (default output folder results/NAME)"),
                      ParamSpec::string("description", "", "free text"),
                      ParamSpec::integer("dimension", nullptr, 2, 3, "2 or 3").must_be_given()},
                     json{{"name", raw_.value("name", json(nullptr))},
                          {"description", raw_.value("description", json(nullptr))},
                          {"dimension", raw_.value("dimension", json(nullptr))}},
                     "", issues_);
  out_["name"] = header["name"];
  out_["description"] = header["description"];
  if (!plugin_paths.empty()) out_["plugins"] = plugin_paths;
  out_["dimension"] = header.value("dimension", json());  // absent when missing (required)
  const bool dimension_ok = out_["dimension"].is_number_integer() && (out_["dimension"] == 2 || out_["dimension"] == 3);
  if (!dimension_ok) issues_.throw_if_any();  // nothing below can be checked without it
  D_ = dimension_ok ? out_["dimension"].get<int>() : 2;
  c_.dimension = D_;
  example_vector_ = D_ == 2 ? "[0, 0]" : "[0, 0, 0]";
}

void SceneResolver::domain() {
  const json& d = section(raw_, "domain", issues_, true);
  if (!d.is_object()) {
    issues_.add("/domain", "expected an object", "give {\"min\": [...], \"max\": [...], \"walls\": [...]}");
  } else {
    const json walls =
        resolve_params({ParamSpec::choice_list("walls", json{"left", "right", "bottom"}, wall_choices(D_),
                                               "domain faces that are solid walls; the others are open"),
                        ParamSpec::choice_list("periodic", json::array(), axis_choices(D_),
                                               "axes along which the domain repeats (no walls on them)")},
                       d, "/domain", issues_, {"min", "max"});
    const bool min_ok = read_vector(d, "min", D_, "/domain", issues_, c_.domain_lo, example_vector_);
    const bool max_ok = read_vector(d, "max", D_, "/domain", issues_, c_.domain_hi, example_vector_);
    domain_ok_ = min_ok && max_ok;
    for (int a = 0; domain_ok_ && a < D_; ++a)
      if (!(c_.domain_hi[a] > c_.domain_lo[a])) {
        issues_.add(
            "/domain/max/" + std::to_string(a),
            fmt::format("domain max {} must exceed min {} along {}", c_.domain_hi[a], c_.domain_lo[a], kAxisNames[a]),
            "give max > min");
        domain_ok_ = false;
      }
    out_["domain"] = {{"min", vector_json(c_.domain_lo, D_)},
                      {"max", vector_json(c_.domain_hi, D_)},
                      {"walls", walls["walls"]},
                      {"periodic", walls["periodic"]}};
    if (walls["periodic"].is_array())
      for (const auto& axis : walls["periodic"])
        for (int a = 0; a < D_; ++a)
          if (axis == kAxisNames[a]) c_.periodic[a] = true;
    if (walls["walls"].is_array()) {
      std::vector<std::string> seen;
      for (const auto& w : walls["walls"]) {
        if (!w.is_string()) continue;
        const std::string name = w;
        if (std::find(seen.begin(), seen.end(), name) != seen.end()) {
          issues_.add("/domain/walls", "wall '" + name + "' listed twice", "list each wall once");
          continue;
        }
        seen.push_back(name);
        for (const auto& wn : kWallNames)
          if (name == wn.name && wn.axis < D_) {
            if (c_.periodic[wn.axis])
              issues_.add("/domain/walls",
                          fmt::format("wall '{}' is on the periodic axis {}", name, kAxisNames[wn.axis]),
                          fmt::format("remove '{}' from walls or '{}' from periodic", name, kAxisNames[wn.axis]));
            c_.walls.push_back({name, wn.axis, wn.side, wn.side == 0 ? c_.domain_lo[wn.axis] : c_.domain_hi[wn.axis]});
          }
      }
    }
  }
}

void SceneResolver::material() {
  const json& m = section(raw_, "material", issues_, false);
  const json r = resolve_params(
      {ParamSpec::positive("rho0", 1000.0, "kg/m^3", "reference density"),
       ParamSpec::positive("c0", nullptr, "m/s", "reference sound speed; null: c0_factor * sqrt(2 g H)"),
       ParamSpec::positive("c0_factor", 10.0, "-", "c0 = c0_factor * v_max, v_max = sqrt(2 g H) (paper: 10)")},
      m, "/material", issues_, {"gravity"});
  Vec gravity{0, -9.81, 0};
  if (m.is_object() && m.contains("gravity"))
    read_vector(m, "gravity", D_, "/material", issues_, gravity, D_ == 2 ? "[0, -9.81]" : "[0, -9.81, 0]");
  if (D_ == 2) gravity[2] = 0;
  c_.gravity = gravity;
  if (r.value("rho0", json()).is_number()) c_.rho0 = r["rho0"];
  if (r.value("c0", json()).is_number()) given_c0_ = r["c0"].get<double>();
  if (r.value("c0_factor", json()).is_number()) c0_factor_ = r["c0_factor"];
  out_["material"] = {{"rho0", r.value("rho0", json())},
                      {"gravity", vector_json(gravity, D_)},
                      {"c0", r.value("c0", json())},
                      {"c0_factor", r.value("c0_factor", json())}};
}

void SceneResolver::solids() {
  json solids = resolve_slot(Registry::category("shape"), raw_.contains("solids") ? &raw_["solids"] : nullptr, issues_);
  for (auto& solid : solids) absolute_file(solid, c_.scene_folder);
  c_.solid_count = solids.size();
  out_["solids"] = solids;
}

void SceneResolver::fluid() {
  const json& f = section(raw_, "fluid", issues_, true);
  out_["fluid"] = json::array();
  if (!f.is_array() || f.empty()) {
    if (raw_.contains("fluid"))
      issues_.add("/fluid", "expected a non-empty list of fluid blocks",
                  "give [{\"min\": [...], \"max\": [...], \"spacing\": dx}]");
  } else {
    for (std::size_t k = 0; k < f.size(); ++k) {
      const std::string p = "/fluid/" + std::to_string(k);
      const json& b = f[k];
      Block block;
      const json r = resolve_params(
          {ParamSpec::positive("spacing", nullptr, "m", "particle spacing dx (the same for every block)")
               .must_be_given(),
           ParamSpec::choice("initial_density", "uniform", {"uniform", "hydrostatic"},
                             "uniform: rho0 everywhere; hydrostatic: rho from the EOS at p = rho0 g depth"),
           ParamSpec::positive("taylor_green_amplitude", nullptr, "m/s",
                               "U of a Taylor-Green vortex start (2D, periodic x and y, k = 2 pi / L_x): "
                               "u = U sin kx cos ky, v = -U cos kx sin ky, p = rho0 U^2 (cos 2kx + cos 2ky) / 4")},
          b, p, issues_, {"min", "max", "velocity", "region"});
      if (!b.is_object()) {
        blocks_.push_back(block);
        out_["fluid"].push_back(json::object());
        continue;
      }
      Vec velocity{0, 0, 0};
      const bool min_ok = read_vector(b, "min", D_, p, issues_, block.lo, example_vector_);
      const bool max_ok = read_vector(b, "max", D_, p, issues_, block.hi, example_vector_);
      block.ok = min_ok && max_ok;
      if (b.contains("velocity")) block.ok &= read_vector(b, "velocity", D_, p, issues_, velocity, example_vector_);
      const bool spacing_ok = r.value("spacing", json()).is_number() && r["spacing"].get<double>() > 0;
      if (spacing_ok) {
        const double dx = r["spacing"];
        if (c_.spacing == 0)
          c_.spacing = dx;
        else if (std::abs(dx - c_.spacing) > 1e-12 * c_.spacing) {
          issues_.add(p + "/spacing", fmt::format("spacing {} differs from the first block's {}", dx, c_.spacing),
                      "use one spacing for all blocks");
          block.ok = false;
        }
      } else {
        block.ok = false;
      }
      if (block.ok) {
        for (int a = 0; a < D_; ++a) {
          const double extent = block.hi[a] - block.lo[a];
          const double cells = extent / c_.spacing;
          if (!(extent > 0) || cells < 0.5) {
            issues_.add(p + "/max/" + std::to_string(a),
                        fmt::format("block is {} m along {}, less than half a particle spacing ({} m)", extent,
                                    kAxisNames[a], c_.spacing),
                        "make max > min + spacing");
            block.ok = false;
          } else {
            block.n[a] = static_cast<std::size_t>(std::llround(cells));
            if (std::abs(cells - std::round(cells)) > 1e-6)
              issues_.add(p + "/spacing",
                          fmt::format("the block's {} extent {} m is not a whole number of spacings ({:.4f})",
                                      kAxisNames[a], extent, cells),
                          "choose spacing = extent / N for an integer N");
          }
        }
      }
      blocks_.push_back(block);
      out_["fluid"].push_back({{"min", vector_json(block.lo, D_)},
                               {"max", vector_json(block.hi, D_)},
                               {"velocity", vector_json(velocity, D_)},
                               {"spacing", r.value("spacing", json())},
                               {"initial_density", r.value("initial_density", json())},
                               {"taylor_green_amplitude", r.value("taylor_green_amplitude", json())},
                               {"region", json(nullptr)}});
      if (b.contains("region") && !b["region"].is_null()) {
        json region = resolve_selection(Registry::category("shape"), b["region"], p + "/region", issues_);
        absolute_file(region, c_.scene_folder);
        out_["fluid"].back()["region"] = region;
      }
      if (r.value("taylor_green_amplitude", json()).is_number() && (D_ != 2 || !c_.periodic[0] || !c_.periodic[1]))
        issues_.add(p + "/taylor_green_amplitude", "a Taylor-Green start needs a 2D domain periodic along x and y",
                    "set domain.periodic to [\"x\", \"y\"] or remove taylor_green_amplitude");
    }
  }
}

void SceneResolver::models() {
  const json& m = section(raw_, "models", issues_, false);
  if (!m.is_object()) issues_.add("/models", "expected an object", "give {\"kernel\": ..., \"viscosity\": [...], ...}");
  const std::string prefix = "/models/";
  std::vector<std::string> model_keys;
  for (const auto& category : Registry::categories())
    if (category.slot.starts_with(prefix)) model_keys.push_back(category.slot.substr(prefix.size()));
  if (m.is_object()) check_keys(m, model_keys, "/models", issues_);
  out_["models"] = json::object();
  for (const auto& category : Registry::categories()) {
    if (!category.slot.starts_with(prefix)) continue;
    const std::string key = category.slot.substr(prefix.size());
    const json* given = m.is_object() && m.contains(key) ? &m[key] : nullptr;
    out_["models"][key] = resolve_slot(category, given, issues_);
  }
}

void SceneResolver::run() {
  const json& r = section(raw_, "run", issues_, true);
  const json resolved =
      resolve_params({ParamSpec::positive("t_end", nullptr, "s", "simulated end time").must_be_given(),
                      ParamSpec::boolean("flush_subnormals", true,
                                         "flush floating-point values below 2.2e-308 to zero (CPU FTZ/DAZ modes): "
                                         "free speed where a flow at rest breeds such values; false: IEEE gradual "
                                         "underflow"),
                      ParamSpec::choice("pair_sweep", "auto", {"auto", "each_pair_once", "per_particle"},
                                        "each_pair_once: every pair evaluated once, its share added to both particles "
                                        "(one process, the stage's terms with a once form); "
                                        "per_particle: every particle sums all its pairs (the same on any rank count); "
                                        "auto: each pair once where the scene allows it"),
                      ParamSpec::choice("cell_size", "auto", {"auto", "support", "support/2", "support/3", "support/4"},
                                        "edge of the neighbour search's cells: the support radius or a fraction of "
                                        "it (smaller cells: fewer candidates, more rows of cells per particle); "
                                        "auto: the support in 2D, support/2 in 3D (the faster in docs/benchmarks.md)")},
                     r, "/run", issues_, {"time_step", "monitor"});
  if (resolved.value("t_end", json()).is_number()) t_end_ = resolved["t_end"];
  out_["run"] = {{"t_end", resolved.value("t_end", json())},
                 {"flush_subnormals", resolved.value("flush_subnormals", json())},
                 {"pair_sweep", resolved.value("pair_sweep", json())},
                 {"cell_size", resolved.value("cell_size", json())}};
  out_["run"]["time_step"] = resolve_slot(
      Registry::category("time_step"), r.is_object() && r.contains("time_step") ? &r["time_step"] : nullptr, issues_);
  const json monitor_given = r.is_object() && r.contains("monitor") ? r["monitor"] : json::object();
  out_["run"]["monitor"] = resolve_params(
      {ParamSpec::number("density_band", 0.2, 0, 10, "-", "breach when |rho/rho0 - 1| exceeds this"),
       ParamSpec::positive("speed_factor", 3.0, "-", "breach when a speed exceeds speed_factor * v_max"),
       ParamSpec::number("energy_rise", 0.01, 0, 1e9, "-",
                         "breach when total energy exceeds its start by this fraction of the start's potential energy"),
       ParamSpec::choice("action", "stop", {"stop", "record"},
                         "stop: end the run at the first breach; record: log each criterion's first breach and go on"),
       ParamSpec::choice_list("stop_on", json{"density", "speed", "left_domain", "energy_rise"},
                              {"density", "speed", "left_domain", "energy_rise"},
                              "with action stop, the criteria that stop the run (the others are recorded; "
                              "NaN/Inf always stops)")},
      monitor_given, "/run/monitor", issues_, {});
}

void SceneResolver::output() {
  const json& o = section(raw_, "output", issues_, false);
  const json r = resolve_params(
      {ParamSpec::string("folder", nullptr, "output folder; null: results/NAME; --out overrides"),
       ParamSpec::positive("interval", 0.02, "s", "default interval of the observers (simulated time)"),
       ParamSpec::choice_list("formats", json{"vtu"}, {"vtu", "csv"}, "particle snapshot formats"),
       ParamSpec::number("checkpoint_every", 0.0, 0.0, 1e9, "s",
                         "checkpoint interval in simulated time; 0: only at the end and on SIGINT/SIGTERM")},
      o, "/output", issues_, {});
  out_["output"] = r;
  if (r.value("interval", json()).is_number()) c_.output_interval = r["interval"];
  if (r.value("formats", json()).is_array())
    for (const auto& f : r["formats"])
      if (f.is_string()) c_.output_formats.push_back(f);
}

void SceneResolver::check_geometry() {
  if (domain_ok_) {
    for (std::size_t k = 0; k < blocks_.size(); ++k) {
      const Block& b = blocks_[k];
      if (!b.ok) continue;
      for (int a = 0; a < D_; ++a) {
        const double tolerance = 1e-9 * (c_.domain_hi[a] - c_.domain_lo[a]);
        if (b.lo[a] < c_.domain_lo[a] - tolerance || b.hi[a] > c_.domain_hi[a] + tolerance)
          issues_.add(
              "/fluid/" + std::to_string(k),
              fmt::format(
                  "fluid block spans [{}, {}] along {}, outside the domain [{}, {}] (it would overlap or cross a wall)",
                  b.lo[a], b.hi[a], kAxisNames[a], c_.domain_lo[a], c_.domain_hi[a]),
              "move the block inside the domain");
      }
      for (std::size_t l = 0; l < k; ++l) {
        if (!blocks_[l].ok) continue;
        bool overlap = true;
        for (int a = 0; a < D_; ++a)
          overlap &= std::min(b.hi[a], blocks_[l].hi[a]) - std::max(b.lo[a], blocks_[l].lo[a]) > 0.5 * c_.spacing;
        if (overlap)
          issues_.add("/fluid/" + std::to_string(k), fmt::format("fluid block overlaps block {}", l),
                      "make blocks disjoint");
      }
    }
  }
}

void SceneResolver::derive_context() {
  for (const auto& b : blocks_) {
    std::size_t n = 1;
    for (int a = 0; a < D_; ++a) n *= b.n[a];
    c_.fluid_count += n;
    c_.fluid_height = std::max(c_.fluid_height, b.hi[1] - b.lo[1]);
  }
  c_.fluid_width = blocks_.front().hi[0] - blocks_.front().lo[0];
  c_.fluid_base = blocks_.front().lo[1];
  for (const auto& b : blocks_) c_.fluid_base = std::min(c_.fluid_base, b.lo[1]);
  c_.particle_mass = c_.rho0 * std::pow(c_.spacing, D_);
  // v_max: the free-fall speed sqrt(2 g H), or the fastest initial velocity if larger.
  c_.v_max = std::sqrt(2 * c_.gravity_magnitude() * c_.fluid_height);
  for (const auto& block : out_["fluid"]) {
    double speed2 = 0;
    for (const auto& component : block["velocity"]) speed2 += component.get<double>() * component.get<double>();
    c_.v_max = std::max(c_.v_max, std::sqrt(speed2));
    if (block["taylor_green_amplitude"].is_number())
      c_.v_max = std::max(c_.v_max, block["taylor_green_amplitude"].get<double>());
  }
  c_.c0 = given_c0_ ? *given_c0_ : c0_factor_ * c_.v_max;
  if (!(c_.c0 > 0))
    issues_.add("/material/c0", "cannot derive c0 from v_max = sqrt(2 g H) = 0 (no gravity)",
                "give material.c0 in m/s");
  const json& kernel = out_["models"]["kernel"];
  c_.h = kernel.value("h_factor", 1.3) * c_.spacing;
  c_.support_radius =
      Registry::instance().create<Kernel>("kernel", kernel["type"], Params(kernel), c_)->support_factor() * c_.h;
  for (int a = 0; a < D_; ++a)
    if (c_.periodic[a] && c_.domain_hi[a] - c_.domain_lo[a] < 2 * c_.support_radius)
      issues_.add("/domain/periodic",
                  fmt::format("the period along {} ({} m) is shorter than two kernel supports ({} m)", kAxisNames[a],
                              c_.domain_hi[a] - c_.domain_lo[a], 2 * c_.support_radius),
                  "make the domain longer along the periodic axis or the spacing finer");
  // Particle indices are 32-bit (fluid and ghosts).
  if (c_.fluid_count > (std::size_t{1} << 30))
    issues_.add("/fluid", fmt::format("{} particles is beyond the supported 2^30", c_.fluid_count),
                "use a coarser spacing");
  // The grid: at most CellGrid::kMostCells cells, and all of it in memory.
  const int subdivisions = cell_subdivisions(out_["run"]["cell_size"], D_);
  const double cells = estimate_grid_cells(c_, subdivisions);
  const std::string smaller_grid =
      std::string(subdivisions > 1 ? "choose larger cells (run.cell_size: support), " : "") +
      "use a coarser spacing or a domain closer around the fluid";
  const double memory = estimate_memory_bytes(c_, subdivisions), grid = estimate_grid_bytes(c_, subdivisions);
  const auto available = static_cast<double>(physical_memory_bytes());
  if (cells > static_cast<double>(CellGrid::kMostCells))
    issues_.add("/run/cell_size",
                fmt::format("the neighbour grid would have {:.3g} cells over the domain, more than 2^31", cells),
                smaller_grid);
  else if (available > 0 && memory > available && memory - grid <= available)  // the particles alone would fit
    issues_.add("/run/cell_size",
                fmt::format("the neighbour grid's {:.3g} cells over the domain need about {:.1f} GiB, the run {:.1f} "
                            "GiB in all, more than this machine's {:.1f} GiB",
                            cells, grid / 0x1p30, memory / 0x1p30, available / 0x1p30),
                smaller_grid);
  else if (available > 0 && memory > available)
    issues_.add("/fluid",
                fmt::format("the run needs about {:.1f} GiB, more than this machine's {:.1f} GiB", memory / 0x1p30,
                            available / 0x1p30),
                "use a coarser spacing or a smaller fluid volume");
  if (t_end_ > 0 && c_.output_interval > t_end_)
    issues_.add("/output/interval", fmt::format("interval {} s exceeds run.t_end {} s", c_.output_interval, t_end_),
                "give an interval <= t_end");
}

/// The typed form of the resolved scene, read once (the resolved JSON stays the record).
void read_typed(Scene& scene) {
  const json& r = scene.resolved;
  scene.name = r["name"];
  for (const auto& category : Registry::categories()) {
    const json& slot = r.at(json::json_pointer(category.slot));
    auto& list = scene.selections[category.name];
    auto add = [&](const json& selection, const std::string& pointer) {
      list.push_back({category.name, selection["type"], Params(selection), pointer});
    };
    if (category.is_list)
      for (std::size_t k = 0; k < slot.size(); ++k) add(slot[k], category.slot + "/" + std::to_string(k));
    else
      add(slot, category.slot);
  }
  const auto vector = [](const json& v) {
    std::array<double, 3> out{0, 0, 0};
    for (std::size_t d = 0; d < v.size(); ++d) out[d] = v[d];
    return out;
  };
  for (std::size_t k = 0; k < r["fluid"].size(); ++k) {
    const json& b = r["fluid"][k];
    FluidBlock block;
    block.lo = vector(b["min"]);
    block.hi = vector(b["max"]);
    block.velocity = vector(b["velocity"]);
    block.hydrostatic = b["initial_density"] == "hydrostatic";
    if (b["taylor_green_amplitude"].is_number()) block.taylor_green_amplitude = b["taylor_green_amplitude"];
    if (b["region"].is_object())
      block.region =
          ModelSelection{"shape", b["region"]["type"], Params(b["region"]), "/fluid/" + std::to_string(k) + "/region"};
    scene.fluid.push_back(std::move(block));
  }
  scene.t_end = r["run"]["t_end"];
  scene.flush_subnormals = r["run"]["flush_subnormals"];
  scene.pair_sweep = r["run"]["pair_sweep"];
  scene.cell_size = r["run"]["cell_size"];
  const json& m = r["run"]["monitor"];
  scene.monitor = {m["density_band"], m["speed_factor"], m["energy_rise"], m["action"] == "stop",
                   m["stop_on"].get<std::vector<std::string>>()};
  if (r["output"]["folder"].is_string()) scene.output_folder = r["output"]["folder"];
  scene.checkpoint_every = r["output"]["checkpoint_every"];
}

}  // namespace

namespace {

/// estimate_grid_cells along each axis (1 past the dimension).
std::array<double, 3> grid_cells_per_axis(const SceneContext& c, int cell_subdivisions) {
  std::array<double, 3> cells{1, 1, 1};  // as CellGrid::configure counts them, with the margin R
  for (int a = 0; a < c.dimension; ++a)
    cells[a] =
        std::ceil((c.domain_hi[a] - c.domain_lo[a] + 2 * c.support_radius) / c.support_radius * cell_subdivisions);
  return cells;
}

}  // namespace

double estimate_grid_cells(const SceneContext& c, int cell_subdivisions) {
  const auto cells = grid_cells_per_axis(c, cell_subdivisions);
  return cells[0] * cells[1] * cells[2];
}

double estimate_grid_bytes(const SceneContext& c, int cell_subdivisions) {
  const auto cells = grid_cells_per_axis(c, cell_subdivisions);
  const double lines = cells[1] * cells[2], cores = std::max(1u, std::thread::hardware_concurrency());
  return 4 * cells[0] * lines + 2 * 4 * (2 * cores) * lines;  // starts; line_counts_ and line_fill_
}

double estimate_memory_bytes(const SceneContext& c, int cell_subdivisions) {
  // Per particle about 30 doubles (fields, integrator state, grid; docs/benchmarks.md measures
  // 226-433 bytes); ghosts and slack: x1.5. No neighbour list is stored.
  const double particles = 1.5 * 30 * 8 * static_cast<double>(c.fluid_count) * (c.dimension == 3 ? 1.5 : 1.0);
  return particles + estimate_grid_bytes(c, cell_subdivisions);
}

Scene resolve_scene(const json& raw, const std::string& source) {
  Scene scene;
  scene.source = source;
  SceneResolver(raw, scene).resolve();
  read_typed(scene);
  return scene;
}

const std::vector<ModelSelection>& Scene::models(const std::string& category) const {
  const auto it = selections.find(category);
  if (it == selections.end()) throw std::logic_error("no plugin category '" + category + "'");
  return it->second;
}

const ModelSelection& Scene::model(const std::string& category) const {
  const auto& list = models(category);
  if (list.size() != 1) throw std::logic_error("category '" + category + "' is a list");
  return list.front();
}

Scene load_scene(const std::filesystem::path& path, const std::vector<std::string>& overrides) {
  json raw = read_json_file(path);
  std::vector<InputIssue> problems;
  for (const auto& assignment : overrides) {
    try {
      apply_override(raw, assignment);
    } catch (const InputError& e) {
      problems.insert(problems.end(), e.issues().begin(), e.issues().end());
    }
  }
  if (!problems.empty()) throw InputError(problems);
  return resolve_scene(raw, path.string());
}

int cell_subdivisions(const std::string& cell_size, int dimension) {
  if (cell_size == "auto") return dimension == 2 ? 1 : 2;
  if (cell_size == "support") return 1;
  const std::string_view prefix = "support/";
  if (!cell_size.starts_with(prefix)) throw std::logic_error("Scene: run.cell_size " + cell_size + " is not resolved");
  return std::stoi(cell_size.substr(prefix.size()));
}

int Scene::cell_subdivisions() const { return sphlab::cell_subdivisions(cell_size, context.dimension); }

// ---------------------------------------------------------------------------- SceneContext

double SceneContext::gravity_magnitude() const {
  return std::sqrt(gravity[0] * gravity[0] + gravity[1] * gravity[1] + gravity[2] * gravity[2]);
}

const Wall* SceneContext::wall(const std::string& name) const {
  for (const auto& w : walls)
    if (w.name == name) return &w;
  return nullptr;
}

ParamSpec observer_interval_param() {
  return ParamSpec::number("every", 0.0, 0, 1e9, "s", "interval in simulated time; 0: the scene's output.interval");
}

double observer_interval(const Params& params, const SceneContext& context) {
  const double every = params.number("every");
  return every > 0 ? every : context.output_interval;
}

}  // namespace sphlab
