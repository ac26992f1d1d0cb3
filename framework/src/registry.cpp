#include "sphlab/registry.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace sphlab {

json PluginInfo::to_json() const {
  json p = json::array();
  for (const auto& spec : params) p.push_back(spec.to_json());
  return {{"category", category},   {"name", name}, {"description", description},
          {"reference", reference}, {"params", p},  {"former_names", former_names}};
}

Registry& Registry::instance() {
  static Registry registry;
  return registry;
}

const std::vector<CategoryInfo>& Registry::categories() {
  using R = CategoryRole;
  const json none = json::array();
  static const std::vector<CategoryInfo> list = {
      {"kernel", "smoothing kernel W(r, h) and its gradient", "/models/kernel", false, "cubic_spline", R::kernel},
      {"equation_of_state", "pressure from density", "/models/equation_of_state", false, "tait", R::equation_of_state},
      {"correction", "pair terms that correct the scheme: kernel gradient correction, particle shifting (a list)",
       "/models/corrections", true, none, R::rate_term},
      {"density_rate", "pair term giving d rho / dt", "/models/density_rate", false, "continuity", R::rate_term},
      {"density_diffusion", "pair terms added to d rho / dt against pressure noise (a list)",
       "/models/density_diffusion", true, none, R::rate_term},
      {"pressure_gradient", "pair term giving the pressure acceleration", "/models/pressure_gradient", false,
       "symmetric", R::rate_term},
      {"viscosity", "dissipative pair terms: artificial or physical viscosity, position corrections (a list)",
       "/models/viscosity", true, none, R::rate_term},
      {"boundary", "wall treatment", "/models/boundary", false, "ghost_mirror", R::boundary},
      {"shape", "solid shapes of the scene (/solids), filled with wall particles (a list)", "/solids", true, none,
       R::shape},
      {"tracker", "per-particle diagnostic fields computed from neighbours (a list)", "/models/trackers", true, none,
       R::tracker},
      {"integrator", "time integration scheme", "/models/integrator", false, "improved_euler", R::integrator},
      {"time_step", "time-step control", "/run/time_step", false, nullptr, R::time_step},
      // A scene that names no observers still records the basics, at output.interval.
      {"observer", "diagnostics and output written while the run goes (a list)", "/models/observers", true,
       json::array({"energy", "mean_density", "snapshots"}), R::observer},
  };
  return list;
}

const CategoryInfo& Registry::category(const std::string& name) {
  for (const auto& c : categories())
    if (c.name == name) return c;
  throw std::logic_error("no plugin category '" + name + "'");
}

bool Registry::accepts_version(const char* built_against, const char* model_name) {
  if (std::string(built_against) == kVersion) return true;
  refusals_.push_back(std::string("model '") + model_name + "' was built against sphlab " + built_against +
                      ", this is sphlab " + kVersion);
  return false;
}

std::vector<std::string> Registry::take_refusals() { return std::exchange(refusals_, {}); }

std::size_t Registry::size() const {
  std::size_t n = 0;
  for (const auto& table : tables_) n += table.second.size();
  return n;
}

void Registry::add(PluginInfo info) {
  const auto& cats = categories();
  if (std::none_of(cats.begin(), cats.end(), [&](const CategoryInfo& c) { return c.name == info.category; }))
    throw std::logic_error("plugin '" + info.name + "' registers in unknown category '" + info.category + "'");
  auto& table = tables_[info.category];
  if (table.count(info.name) != 0)
    throw std::logic_error("duplicate " + info.category + " plugin name '" + info.name + "'");
  std::string name = info.name;
  table.emplace(std::move(name), std::move(info));
}

bool Registry::contains(const std::string& category, const std::string& name) const {
  auto it = tables_.find(category);
  return it != tables_.end() && it->second.count(name) != 0;
}

std::vector<std::string> Registry::names(const std::string& category) const {
  std::vector<std::string> list;
  if (auto it = tables_.find(category); it != tables_.end())
    for (const auto& entry : it->second) list.push_back(entry.first);
  return list;
}

std::string Registry::unknown_name_hint(const std::string& category, const std::string& name) const {
  if (auto it = tables_.find(category); it != tables_.end())
    for (const auto& [current, info] : it->second)
      for (const auto& former : info.former_names)
        if (former == name) return " ('" + name + "' was renamed '" + current + "': select \"" + current + "\")";
  return did_you_mean(name, names(category));
}

const PluginInfo& Registry::find(const std::string& category, const std::string& name,
                                 const std::string& pointer) const {
  if (auto it = tables_.find(category); it != tables_.end())
    if (auto model = it->second.find(name); model != it->second.end()) return model->second;
  const auto available = names(category);
  throw InputError(
      pointer,
      "unknown " + category + " '" + name + "'; available: " + join(available) + unknown_name_hint(category, name),
      "use one of the names listed (sphlab plugins " + category + ")");
}

std::vector<const PluginInfo*> Registry::all(const std::string& category) const {
  std::vector<const PluginInfo*> list;
  for (const auto& cat : categories()) {
    if (!category.empty() && cat.name != category) continue;
    if (auto it = tables_.find(cat.name); it != tables_.end())
      for (const auto& entry : it->second) list.push_back(&entry.second);
  }
  return list;
}

}  // namespace sphlab
