#include "sphlab/scene.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>

#include "sphlab/plugin_loader.hpp"
#include "sphlab/registry.hpp"

namespace sphlab {

const std::vector<SlotInfo>& scene_slots() {
  static const std::vector<SlotInfo> slots = {
      {"/models/kernel", "kernel", false, "cubic_spline"},
      {"/models/equation_of_state", "equation_of_state", false, "tait"},
      {"/models/density_rate", "density_rate", false, "continuity"},
      {"/models/density_diffusion", "density_diffusion", true, json::array()},
      {"/models/pressure_gradient", "pressure_gradient", false, "symmetric"},
      {"/models/viscosity", "viscosity", true, json::array()},
      {"/models/boundary", "boundary", false, "ghost_mirror"},
      {"/models/trackers", "tracker", true, json::array()},
      {"/models/integrator", "integrator", false, "improved_euler"},
      {"/models/observers", "observer", true, json::array()},
      {"/solids", "shape", true, json::array()},
      {"/run/time_step", "time_step", false, nullptr},
  };
  return slots;
}

const json& Scene::slot(const SlotInfo& slot) const { return resolved.at(json::json_pointer(slot.pointer)); }

json parse_json_text(const std::string& text, const std::string& source) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    std::size_t line = 1, column = 1;
    const std::size_t end = std::min<std::size_t>(e.byte > 0 ? e.byte - 1 : 0, text.size());
    for (std::size_t k = 0; k < end; ++k) {
      if (text[k] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string what = e.what();
    if (auto pos = what.find("syntax error"); pos != std::string::npos) what = what.substr(pos);
    throw InputError(fmt::format("{}line {}, column {}", source.empty() ? "" : source + ": ", line, column),
                     "malformed JSON: " + what, "correct the JSON syntax at that position");
  } catch (const json::exception& e) {  // e.g. a number beyond double range
    throw InputError(source, std::string("invalid JSON value: ") + e.what(), "use finite numbers");
  }
}

json read_json_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw InputError(path.string(), "scene file does not exist", "give the path of a scene (see scenes/)");
  if (std::filesystem::is_directory(path, ec))
    throw InputError(path.string(), "is a directory, not a scene file", "give the path of a .json scene");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "scene file cannot be read", "check its permissions");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_json_text(buffer.str(), path.string());
}

// ---------------------------------------------------------------------------------- overrides

static bool parse_index(const std::string& token, std::size_t& index) {
  if (token.empty() || token.size() > 9 ||
      !std::all_of(token.begin(), token.end(), [](unsigned char ch) { return std::isdigit(ch) != 0; }))
    return false;
  index = std::stoul(token);
  return true;
}

void apply_override(json& scene, const std::string& assignment) {
  const auto eq = assignment.find('=');
  const std::string where = "--set " + assignment;
  if (eq == std::string::npos || eq == 0)
    throw InputError(where, "expected KEY=VALUE", "write e.g. --set run.t_end=0.5");
  const std::string path = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  json value;
  try {
    value = json::parse(text);
  } catch (const json::exception&) {
    value = text;  // bare words (and numbers beyond double range) are strings
  }
  std::vector<std::string> keys;
  std::stringstream stream(path);
  for (std::string key; std::getline(stream, key, '.');) keys.push_back(key);
  json* node = &scene;
  std::string pointer;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const std::string& key = keys[k];
    const bool last = k + 1 == keys.size();
    if (key.empty()) throw InputError(where, "empty key in path '" + path + "'", "write keys separated by single dots");
    if (node->is_array()) {
      std::size_t index = 0;
      if (!parse_index(key, index) || index >= node->size())
        throw InputError(
            where,
            fmt::format("'{}' is not an index of {} (size {})", key, pointer.empty() ? "/" : pointer, node->size()),
            fmt::format("use an index from 0 to {}", node->size() == 0 ? 0 : node->size() - 1));
      node = &(*node)[index];
    } else {
      if (node->is_null()) *node = json::object();
      if (!node->is_object())
        throw InputError(where, "'" + (pointer.empty() ? "/" : pointer) + "' is a value, not an object or list",
                         "set " + pointer + " itself");
      if (!node->contains(key) && !last) {
        // A missing object on the way is created; scene validation reports unknown keys.
        (*node)[key] = json::object();
      }
      node = &(*node)[key];
    }
    pointer += "/" + key;
  }
  *node = value;
}

// ----------------------------------------------------------------------------------- helpers

namespace {

using Vec = std::array<double, 3>;

const char* kAxisNames[3] = {"x", "y", "z"};

struct WallName {
  const char* name;
  int axis;
  int side;
};
const WallName kWallNames[6] = {{"left", 0, 0}, {"right", 0, 1}, {"bottom", 1, 0},
                                {"top", 1, 1},  {"back", 2, 0},  {"front", 2, 1}};

std::vector<std::string> axis_choices(int dimension) { return {kAxisNames, kAxisNames + dimension}; }

std::vector<std::string> wall_choices(int dimension) {
  std::vector<std::string> names;
  for (const auto& w : kWallNames)
    if (w.axis < dimension) names.push_back(w.name);
  return names;
}

void check_keys(const json& object, const std::vector<std::string>& allowed, const std::string& pointer,
                IssueList& issues) {
  for (const auto& [key, value] : object.items())
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
      issues.add(pointer + "/" + key, "unknown key '" + key + "'" + did_you_mean(key, allowed),
                 "remove it or use one of " + join(allowed, ", "));
}

/// Reads a D-vector of finite numbers; returns false (and adds an issue) when invalid.
bool read_vector(const json& object, const std::string& key, int dimension, const std::string& pointer,
                 IssueList& issues, Vec& out, const char* fix_example) {
  const std::string where = pointer + "/" + key;
  if (!object.contains(key)) {
    issues.add(where, "missing required " + std::to_string(dimension) + "-vector '" + key + "'",
               std::string("give e.g. \"") + key + "\": " + fix_example);
    return false;
  }
  const json& v = object[key];
  if (!v.is_array() || v.size() != static_cast<std::size_t>(dimension)) {
    issues.add(where, fmt::format("expected a list of {} numbers, got {}", dimension, v.dump()),
               fmt::format("give {} numbers (dimension is {})", dimension, dimension));
    return false;
  }
  out = {0, 0, 0};
  bool ok = true;
  for (int d = 0; d < dimension; ++d) {
    if (!v[d].is_number() || !std::isfinite(v[d].get<double>())) {
      issues.add(where + "/" + std::to_string(d), "expected a finite number, got " + v[d].dump(), "give a number");
      ok = false;
    } else {
      out[d] = v[d].get<double>();
    }
  }
  return ok;
}

json vector_json(const Vec& v, int dimension) {
  json a = json::array();
  for (int d = 0; d < dimension; ++d) a.push_back(v[d]);
  return a;
}

const json& section(const json& raw, const std::string& key, IssueList& issues, bool required) {
  static const json empty = json::object();
  if (!raw.contains(key)) {
    if (required)
      issues.add("/" + key, "missing required section '" + key + "'",
                 "add \"" + key + "\": {...} (docs/scene-format.md)");
    return empty;
  }
  return raw[key];
}

/// Resolves one model selection (string shorthand or object with "type").
json resolve_selection(const SlotInfo& slot, const json& given, const std::string& pointer, IssueList& issues) {
  json object = given.is_string() ? json{{"type", given}} : given;
  // Parameters without a type select the slot's default model ("boundary": {"slip": ...}).
  if (object.is_object() && !object.contains("type") && slot.default_value.is_string())
    object["type"] = slot.default_value;
  const auto available = Registry::instance().names(slot.category);
  if (!object.is_object() || !object.contains("type") || !object["type"].is_string()) {
    issues.add(pointer, "expected a model name or an object with a \"type\" string, got " + given.dump(),
               "give e.g. {\"type\": \"" + (available.empty() ? std::string("name") : available.front()) +
                   "\"}; available: " + join(available));
    return json::object();
  }
  const std::string name = object["type"];
  if (!Registry::instance().contains(slot.category, name)) {
    issues.add(
        pointer + "/type",
        "unknown " + slot.category + " '" + name + "'; available: " + join(available) + did_you_mean(name, available),
        "use one of " + join(available) + " (sphlab plugins " + slot.category + ")");
    return object;
  }
  const PluginInfo& info = Registry::instance().find(slot.category, name);
  json resolved = resolve_params(info.params, object, pointer, issues);
  json ordered = {{"type", name}};
  for (const auto& [key, value] : resolved.items())
    if (key != "type") ordered[key] = value;
  return ordered;
}

json resolve_slot(const SlotInfo& slot, const json* given, IssueList& issues) {
  if (given == nullptr) {
    if (slot.default_value.is_null()) {
      issues.add(slot.pointer, "missing required " + slot.category + " selection",
                 "add e.g. \"time_step\": {\"type\": \"fixed\", \"dt\": 1e-4}; available: " +
                     join(Registry::instance().names(slot.category)));
      return json::object();
    }
    return slot.is_list ? json::array() : resolve_selection(slot, slot.default_value, slot.pointer, issues);
  }
  if (!slot.is_list) return resolve_selection(slot, *given, slot.pointer, issues);
  if (!given->is_array()) {
    issues.add(slot.pointer, "expected a list of " + slot.category + " models, got " + given->dump(),
               "write [ {\"type\": ...}, ... ] (an empty list selects none)");
    return json::array();
  }
  json list = json::array();
  for (std::size_t k = 0; k < given->size(); ++k)
    list.push_back(resolve_selection(slot, (*given)[k], slot.pointer + "/" + std::to_string(k), issues));
  return list;
}

std::size_t physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page_size = sysconf(_SC_PAGESIZE);
  return pages > 0 && page_size > 0 ? static_cast<std::size_t>(pages) * static_cast<std::size_t>(page_size) : 0;
}

}  // namespace

std::size_t estimate_memory_bytes(const SceneContext& c) {
  // Per particle about 30 doubles (fields, integrator state, grid; docs/benchmarks.md measures
  // 226-433 bytes); ghosts and slack: x1.5. No neighbour list is stored.
  return static_cast<std::size_t>(1.5 * 30 * 8 * static_cast<double>(c.fluid_count) * (c.dimension == 3 ? 1.5 : 1.0));
}

// ---------------------------------------------------------------------------------- resolve

static const SlotInfo& slot_at(const std::string& pointer) {
  for (const auto& slot : scene_slots())
    if (slot.pointer == pointer) return slot;
  throw std::logic_error("no scene slot " + pointer);
}

/// A shape's "file" is taken from the scene's folder and recorded absolute, so that
/// scene.resolved.json runs from anywhere; a path that cannot be resolved is left for the
/// shape to report.
static void absolute_file(json& shape, const std::filesystem::path& scene_folder) {
  if (!shape.is_object() || !shape.contains("file") || !shape["file"].is_string()) return;
  std::error_code ec;
  const auto path = std::filesystem::weakly_canonical(scene_folder / shape["file"].get<std::string>(), ec);
  if (!ec) shape["file"] = path.string();
}

/// Solids: each shape validated by its registered parameters.
static json resolve_solids(const json& raw, const std::filesystem::path& scene_folder, IssueList& issues) {
  json solids = resolve_slot(slot_at("/solids"), raw.contains("solids") ? &raw["solids"] : nullptr, issues);
  for (auto& solid : solids) absolute_file(solid, scene_folder);
  return solids;
}

Scene resolve_scene(const json& raw, const std::string& source) {
  IssueList issues;
  Scene scene;
  scene.source = source;
  SceneContext& c = scene.context;
  if (!raw.is_object())
    throw InputError("/", "a scene is a JSON object, got " + std::string(raw.type_name()), "see docs/scene-format.md");
  check_keys(raw,
             {"name", "description", "plugins", "dimension", "domain", "fluid", "solids", "material", "models", "run",
              "output"},
             "", issues);

  // Plugin libraries first: the models they register are selected below. Relative paths are
  // taken from the scene's folder; the resolved scene records absolute ones.
  c.scene_folder = source.empty() ? std::filesystem::current_path() : std::filesystem::absolute(source).parent_path();
  json plugin_paths = json::array();
  if (raw.contains("plugins")) {
    const json& list = raw["plugins"];
    if (!list.is_array()) {
      issues.add("/plugins", "expected a list of shared-library paths", "write \"plugins\": [\"path/libmodels.so\"]");
    } else {
      const std::filesystem::path& base = c.scene_folder;
      for (std::size_t k = 0; k < list.size(); ++k) {
        const std::string where = "/plugins/" + std::to_string(k);
        if (!list[k].is_string()) {
          issues.add(where, "expected a path string, got " + list[k].dump(), "give the library's path");
          continue;
        }
        const std::filesystem::path path = base / list[k].get<std::string>();
        try {
          load_plugin_library(path, where);
          plugin_paths.push_back(std::filesystem::weakly_canonical(path).string());
        } catch (const InputError& e) {
          for (const auto& issue : e.issues()) issues.add(issue.pointer, issue.message, issue.fix);
        }
      }
    }
  }

  json& out = scene.resolved;
  out = json::object();
  {
    const json header =
        resolve_params({ParamSpec::string("name", "unnamed", "scene name (default output folder results/NAME)"),
                        ParamSpec::string("description", "", "free text"),
                        ParamSpec::integer("dimension", nullptr, 2, 3, "2 or 3").must_be_given()},
                       json{{"name", raw.value("name", json(nullptr))},
                            {"description", raw.value("description", json(nullptr))},
                            {"dimension", raw.value("dimension", json(nullptr))}},
                       "", issues);
    out["name"] = header["name"];
    out["description"] = header["description"];
    if (!plugin_paths.empty()) out["plugins"] = plugin_paths;
    out["dimension"] = header.value("dimension", json());  // absent when missing (required)
  }
  const bool dimension_ok = out["dimension"].is_number_integer() && (out["dimension"] == 2 || out["dimension"] == 3);
  const int D = dimension_ok ? out["dimension"].get<int>() : 2;
  c.dimension = D;
  if (!dimension_ok) {
    issues.throw_if_any();
  }
  const char* example_vector = D == 2 ? "[0, 0]" : "[0, 0, 0]";

  // domain
  bool domain_ok = false;
  {
    const json& d = section(raw, "domain", issues, true);
    if (!d.is_object()) {
      issues.add("/domain", "expected an object", "give {\"min\": [...], \"max\": [...], \"walls\": [...]}");
    } else {
      const json walls =
          resolve_params({ParamSpec::choice_list("walls", json{"left", "right", "bottom"}, wall_choices(D),
                                                 "domain faces that are solid walls; the others are open"),
                          ParamSpec::choice_list("periodic", json::array(), axis_choices(D),
                                                 "axes along which the domain repeats (no walls on them)")},
                         d, "/domain", issues, {"min", "max"});
      const bool min_ok = read_vector(d, "min", D, "/domain", issues, c.domain_lo, example_vector);
      const bool max_ok = read_vector(d, "max", D, "/domain", issues, c.domain_hi, example_vector);
      domain_ok = min_ok && max_ok;
      for (int a = 0; domain_ok && a < D; ++a)
        if (!(c.domain_hi[a] > c.domain_lo[a])) {
          issues.add(
              "/domain/max/" + std::to_string(a),
              fmt::format("domain max {} must exceed min {} along {}", c.domain_hi[a], c.domain_lo[a], kAxisNames[a]),
              "give max > min");
          domain_ok = false;
        }
      out["domain"] = {{"min", vector_json(c.domain_lo, D)},
                       {"max", vector_json(c.domain_hi, D)},
                       {"walls", walls["walls"]},
                       {"periodic", walls["periodic"]}};
      if (walls["periodic"].is_array())
        for (const auto& axis : walls["periodic"])
          for (int a = 0; a < D; ++a)
            if (axis == kAxisNames[a]) c.periodic[a] = true;
      if (walls["walls"].is_array()) {
        std::vector<std::string> seen;
        for (const auto& w : walls["walls"]) {
          if (!w.is_string()) continue;
          const std::string name = w;
          if (std::find(seen.begin(), seen.end(), name) != seen.end()) {
            issues.add("/domain/walls", "wall '" + name + "' listed twice", "list each wall once");
            continue;
          }
          seen.push_back(name);
          for (const auto& wn : kWallNames)
            if (name == wn.name && wn.axis < D) {
              if (c.periodic[wn.axis])
                issues.add("/domain/walls",
                           fmt::format("wall '{}' is on the periodic axis {}", name, kAxisNames[wn.axis]),
                           fmt::format("remove '{}' from walls or '{}' from periodic", name, kAxisNames[wn.axis]));
              c.walls.push_back({name, wn.axis, wn.side, wn.side == 0 ? c.domain_lo[wn.axis] : c.domain_hi[wn.axis]});
            }
        }
      }
    }
  }

  // material
  std::optional<double> given_c0;
  double c0_factor = 10;
  {
    const json& m = section(raw, "material", issues, false);
    const json r = resolve_params(
        {ParamSpec::positive("rho0", 1000.0, "kg/m^3", "reference density"),
         ParamSpec::positive("c0", nullptr, "m/s", "reference sound speed; null: c0_factor * sqrt(2 g H)"),
         ParamSpec::positive("c0_factor", 10.0, "-", "c0 = c0_factor * v_max, v_max = sqrt(2 g H) (paper: 10)")},
        m, "/material", issues, {"gravity"});
    Vec gravity{0, -9.81, 0};
    if (m.is_object() && m.contains("gravity"))
      read_vector(m, "gravity", D, "/material", issues, gravity, D == 2 ? "[0, -9.81]" : "[0, -9.81, 0]");
    if (D == 2) gravity[2] = 0;
    c.gravity = gravity;
    if (r.value("rho0", json()).is_number()) c.rho0 = r["rho0"];
    if (r.value("c0", json()).is_number()) given_c0 = r["c0"].get<double>();
    if (r.value("c0_factor", json()).is_number()) c0_factor = r["c0_factor"];
    out["material"] = {{"rho0", r.value("rho0", json())},
                       {"gravity", vector_json(gravity, D)},
                       {"c0", r.value("c0", json())},
                       {"c0_factor", r.value("c0_factor", json())}};
  }

  out["solids"] = resolve_solids(raw, c.scene_folder, issues);

  // fluid blocks
  struct Block {
    Vec lo, hi;
    std::array<std::size_t, 3> n{1, 1, 1};
    bool ok = false;
  };
  std::vector<Block> blocks;
  {
    const json& f = section(raw, "fluid", issues, true);
    out["fluid"] = json::array();
    if (!f.is_array() || f.empty()) {
      if (raw.contains("fluid"))
        issues.add("/fluid", "expected a non-empty list of fluid blocks",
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
            b, p, issues, {"min", "max", "velocity", "region"});
        if (!b.is_object()) {
          blocks.push_back(block);
          out["fluid"].push_back(json::object());
          continue;
        }
        Vec velocity{0, 0, 0};
        const bool min_ok = read_vector(b, "min", D, p, issues, block.lo, example_vector);
        const bool max_ok = read_vector(b, "max", D, p, issues, block.hi, example_vector);
        block.ok = min_ok && max_ok;
        if (b.contains("velocity")) block.ok &= read_vector(b, "velocity", D, p, issues, velocity, example_vector);
        const bool spacing_ok = r.value("spacing", json()).is_number() && r["spacing"].get<double>() > 0;
        if (spacing_ok) {
          const double dx = r["spacing"];
          if (c.spacing == 0)
            c.spacing = dx;
          else if (std::abs(dx - c.spacing) > 1e-12 * c.spacing) {
            issues.add(p + "/spacing", fmt::format("spacing {} differs from the first block's {}", dx, c.spacing),
                       "use one spacing for all blocks");
            block.ok = false;
          }
        } else {
          block.ok = false;
        }
        if (block.ok) {
          for (int a = 0; a < D; ++a) {
            const double extent = block.hi[a] - block.lo[a];
            const double cells = extent / c.spacing;
            if (!(extent > 0) || cells < 0.5) {
              issues.add(p + "/max/" + std::to_string(a),
                         fmt::format("block is {} m along {}, less than half a particle spacing ({} m)", extent,
                                     kAxisNames[a], c.spacing),
                         "make max > min + spacing");
              block.ok = false;
            } else {
              block.n[a] = static_cast<std::size_t>(std::llround(cells));
              if (std::abs(cells - std::round(cells)) > 1e-6)
                issues.add(p + "/spacing",
                           fmt::format("the block's {} extent {} m is not a whole number of spacings ({:.4f})",
                                       kAxisNames[a], extent, cells),
                           "choose spacing = extent / N for an integer N");
            }
          }
        }
        blocks.push_back(block);
        out["fluid"].push_back({{"min", vector_json(block.lo, D)},
                                {"max", vector_json(block.hi, D)},
                                {"velocity", vector_json(velocity, D)},
                                {"spacing", r.value("spacing", json())},
                                {"initial_density", r.value("initial_density", json())},
                                {"taylor_green_amplitude", r.value("taylor_green_amplitude", json())},
                                {"region", json(nullptr)}});
        if (b.contains("region") && !b["region"].is_null()) {
          json region = resolve_selection(slot_at("/solids"), b["region"], p + "/region", issues);
          absolute_file(region, c.scene_folder);
          out["fluid"].back()["region"] = region;
        }
        if (r.value("taylor_green_amplitude", json()).is_number() && (D != 2 || !c.periodic[0] || !c.periodic[1]))
          issues.add(p + "/taylor_green_amplitude", "a Taylor-Green start needs a 2D domain periodic along x and y",
                     "set domain.periodic to [\"x\", \"y\"] or remove taylor_green_amplitude");
      }
    }
  }

  // models
  {
    const json& m = section(raw, "models", issues, false);
    if (!m.is_object())
      issues.add("/models", "expected an object", "give {\"kernel\": ..., \"viscosity\": [...], ...}");
    std::vector<std::string> model_keys;
    for (const auto& slot : scene_slots())
      if (slot.pointer.rfind("/models/", 0) == 0) model_keys.push_back(slot.pointer.substr(8));
    if (m.is_object()) check_keys(m, model_keys, "/models", issues);
    out["models"] = json::object();
    for (const auto& slot : scene_slots()) {
      if (slot.pointer.rfind("/models/", 0) != 0) continue;
      const std::string key = slot.pointer.substr(8);
      const json* given = m.is_object() && m.contains(key) ? &m[key] : nullptr;
      out["models"][key] = resolve_slot(slot, given, issues);
    }
  }

  // run
  double t_end = 0;
  {
    const json& r = section(raw, "run", issues, true);
    const json resolved =
        resolve_params({ParamSpec::positive("t_end", nullptr, "s", "simulated end time").must_be_given()}, r, "/run",
                       issues, {"time_step", "monitor"});
    if (resolved.value("t_end", json()).is_number()) t_end = resolved["t_end"];
    out["run"] = {{"t_end", resolved.value("t_end", json())}};
    const SlotInfo& ts = slot_at("/run/time_step");
    out["run"]["time_step"] =
        resolve_slot(ts, r.is_object() && r.contains("time_step") ? &r["time_step"] : nullptr, issues);
    const json monitor_given = r.is_object() && r.contains("monitor") ? r["monitor"] : json::object();
    out["run"]["monitor"] = resolve_params(
        {ParamSpec::number("density_band", 0.2, 0, 10, "-", "breach when |rho/rho0 - 1| exceeds this"),
         ParamSpec::positive("speed_factor", 3.0, "-", "breach when a speed exceeds speed_factor * v_max"),
         ParamSpec::number(
             "energy_rise", 0.01, 0, 1e9, "-",
             "breach when total energy exceeds its start by this fraction of the start's potential energy"),
         ParamSpec::choice(
             "action", "stop", {"stop", "record"},
             "stop: end the run at the first breach; record: log each criterion's first breach and go on"),
         ParamSpec::choice_list("stop_on", json{"density", "speed", "left_domain", "energy_rise"},
                                {"density", "speed", "left_domain", "energy_rise"},
                                "with action stop, the criteria that stop the run (the others are recorded; "
                                "NaN/Inf always stops)")},
        monitor_given, "/run/monitor", issues, {});
  }

  // output
  {
    const json& o = section(raw, "output", issues, false);
    const json r = resolve_params(
        {ParamSpec::string("folder", nullptr, "output folder; null: results/NAME; --out overrides"),
         ParamSpec::positive("interval", 0.02, "s", "default interval of the observers (simulated time)"),
         ParamSpec::choice_list("formats", json{"vtu"}, {"vtu", "csv"}, "particle snapshot formats"),
         ParamSpec::number("checkpoint_every", 0.0, 0.0, 1e9, "s",
                           "checkpoint interval in simulated time; 0: only at the end and on SIGINT/SIGTERM")},
        o, "/output", issues, {});
    out["output"] = r;
    if (r.value("interval", json()).is_number()) c.output_interval = r["interval"];
    if (r.value("formats", json()).is_array())
      for (const auto& f : r["formats"])
        if (f.is_string()) c.output_formats.push_back(f);
  }

  // consistency of geometry
  if (domain_ok) {
    for (std::size_t k = 0; k < blocks.size(); ++k) {
      const Block& b = blocks[k];
      if (!b.ok) continue;
      for (int a = 0; a < D; ++a) {
        const double tolerance = 1e-9 * (c.domain_hi[a] - c.domain_lo[a]);
        if (b.lo[a] < c.domain_lo[a] - tolerance || b.hi[a] > c.domain_hi[a] + tolerance)
          issues.add(
              "/fluid/" + std::to_string(k),
              fmt::format(
                  "fluid block spans [{}, {}] along {}, outside the domain [{}, {}] (it would overlap or cross a wall)",
                  b.lo[a], b.hi[a], kAxisNames[a], c.domain_lo[a], c.domain_hi[a]),
              "move the block inside the domain");
      }
      for (std::size_t l = 0; l < k; ++l) {
        if (!blocks[l].ok) continue;
        bool overlap = true;
        for (int a = 0; a < D; ++a)
          overlap &= std::min(b.hi[a], blocks[l].hi[a]) - std::max(b.lo[a], blocks[l].lo[a]) > 0.5 * c.spacing;
        if (overlap)
          issues.add("/fluid/" + std::to_string(k), fmt::format("fluid block overlaps block {}", l),
                     "make blocks disjoint");
      }
    }
  }
  issues.throw_if_any();

  // derived values
  for (const auto& b : blocks) {
    std::size_t n = 1;
    for (int a = 0; a < D; ++a) n *= b.n[a];
    c.fluid_count += n;
    c.fluid_height = std::max(c.fluid_height, b.hi[1] - b.lo[1]);
  }
  c.fluid_width = blocks.front().hi[0] - blocks.front().lo[0];
  c.fluid_base = blocks.front().lo[1];
  for (const auto& b : blocks) c.fluid_base = std::min(c.fluid_base, b.lo[1]);
  c.particle_mass = c.rho0 * std::pow(c.spacing, D);
  // v_max: the free-fall speed sqrt(2 g H), or the fastest initial velocity if larger.
  c.v_max = std::sqrt(2 * c.gravity_magnitude() * c.fluid_height);
  for (const auto& block : out["fluid"]) {
    double speed2 = 0;
    for (const auto& component : block["velocity"]) speed2 += component.get<double>() * component.get<double>();
    c.v_max = std::max(c.v_max, std::sqrt(speed2));
    if (block["taylor_green_amplitude"].is_number())
      c.v_max = std::max(c.v_max, block["taylor_green_amplitude"].get<double>());
  }
  c.c0 = given_c0 ? *given_c0 : c0_factor * c.v_max;
  if (!(c.c0 > 0))
    issues.add("/material/c0", "cannot derive c0 from v_max = sqrt(2 g H) = 0 (no gravity)", "give material.c0 in m/s");
  const json& kernel = out["models"]["kernel"];
  c.h = kernel.value("h_factor", 1.3) * c.spacing;
  c.support_radius =
      Registry::instance().create<Kernel>("kernel", kernel["type"], Params(kernel), c)->support_factor() * c.h;
  for (int a = 0; a < D; ++a)
    if (c.periodic[a] && c.domain_hi[a] - c.domain_lo[a] < 2 * c.support_radius)
      issues.add("/domain/periodic",
                 fmt::format("the period along {} ({} m) is shorter than two kernel supports ({} m)", kAxisNames[a],
                             c.domain_hi[a] - c.domain_lo[a], 2 * c.support_radius),
                 "make the domain longer along the periodic axis or the spacing finer");
  // Particle indices are 32-bit (fluid and ghosts).
  if (c.fluid_count > (std::size_t{1} << 30))
    issues.add("/fluid", fmt::format("{} particles is beyond the supported 2^30", c.fluid_count),
               "use a coarser spacing");
  const std::size_t memory = estimate_memory_bytes(c);
  const std::size_t available = physical_memory_bytes();
  if (available > 0 && memory > available)
    issues.add("/fluid",
               fmt::format("the run needs about {:.1f} GiB, more than this machine's {:.1f} GiB", memory / 1073741824.0,
                           available / 1073741824.0),
               "use a coarser spacing or a smaller fluid volume");
  if (t_end > 0 && c.output_interval > t_end)
    issues.add("/output/interval", fmt::format("interval {} s exceeds run.t_end {} s", c.output_interval, t_end),
               "give an interval <= t_end");
  issues.throw_if_any();
  return scene;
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
