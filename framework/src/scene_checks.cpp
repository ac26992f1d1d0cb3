#include "scene_checks.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace sphlab::scene_checks {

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

json resolve_selection(const CategoryInfo& category, const json& given, const std::string& pointer, IssueList& issues) {
  json object = given.is_string() ? json{{"type", given}} : given;
  // Parameters without a type select the slot's default model ("boundary": {"slip": ...}).
  if (object.is_object() && !object.contains("type") && category.default_selection.is_string())
    object["type"] = category.default_selection;
  const auto available = Registry::instance().names(category.name);
  if (!object.is_object() || !object.contains("type") || !object["type"].is_string()) {
    issues.add(pointer, "expected a model name or an object with a \"type\" string, got " + given.dump(),
               "give e.g. {\"type\": \"" + (available.empty() ? std::string("name") : available.front()) +
                   "\"}; available: " + join(available));
    return json::object();
  }
  const std::string name = object["type"];
  if (!Registry::instance().contains(category.name, name)) {
    issues.add(pointer + "/type",
               "unknown " + category.name + " '" + name + "'; available: " + join(available) +
                   Registry::instance().unknown_name_hint(category.name, name),
               "use one of " + join(available) + " (sphlab plugins " + category.name + ")");
    return object;
  }
  const PluginInfo& info = Registry::instance().find(category.name, name);
  json resolved = resolve_params(info.params, object, pointer, issues);
  json ordered = {{"type", name}};
  for (const auto& [key, value] : resolved.items())
    if (key != "type") ordered[key] = value;
  return ordered;
}

json resolve_slot(const CategoryInfo& category, const json* given, IssueList& issues) {
  if (given == nullptr) {
    if (category.default_selection.is_null()) {
      issues.add(category.slot, "missing required " + category.name + " selection",
                 "add e.g. \"time_step\": {\"type\": \"fixed\", \"dt\": 1e-4}; available: " +
                     join(Registry::instance().names(category.name)));
      return json::object();
    }
    if (!category.is_list) return resolve_selection(category, category.default_selection, category.slot, issues);
    given = &category.default_selection;  // a list slot's default list (often empty)
  }
  if (!category.is_list) return resolve_selection(category, *given, category.slot, issues);
  if (!given->is_array()) {
    issues.add(category.slot, "expected a list of " + category.name + " models, got " + given->dump(),
               "write [ {\"type\": ...}, ... ] (an empty list selects none)");
    return json::array();
  }
  json list = json::array();
  for (std::size_t k = 0; k < given->size(); ++k)
    list.push_back(resolve_selection(category, (*given)[k], category.slot + "/" + std::to_string(k), issues));
  return list;
}

void absolute_file(json& shape, const std::filesystem::path& scene_folder) {
  if (!shape.is_object() || !shape.contains("file") || !shape["file"].is_string()) return;
  std::error_code ec;
  const auto path = std::filesystem::weakly_canonical(scene_folder / shape["file"].get<std::string>(), ec);
  if (!ec) shape["file"] = path.string();
}

}  // namespace sphlab::scene_checks
