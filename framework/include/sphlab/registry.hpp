#pragma once
// Plugin registry: one table per interface category, keyed by readable names. A model registers
// itself from its own source file with a static `Registrar`; nothing central is edited.
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "sphlab/params.hpp"
#include "sphlab/version.hpp"

namespace sphlab {

struct SceneContext;

/// Common base of every plugin interface (kernel, viscosity, boundary, ...).
class Plugin {
 public:
  virtual ~Plugin() = default;
};

struct PluginInfo {
  std::string category;     ///< "viscosity", "kernel", ...
  std::string name;         ///< selected by this name in scenes
  std::string description;  ///< one line
  std::string reference;    ///< literature reference (equation numbers where they apply)
  std::vector<ParamSpec> params;
  /// Names the model was selected by before a rename: a scene that gives one is refused with
  /// the current name.
  std::vector<std::string> former_names = {};
  std::function<std::unique_ptr<Plugin>(const Params&, const SceneContext&)> factory = nullptr;
  json to_json() const;  ///< everything but the factory
};

/// Which interface a category's models implement, and so where the engine runs them.
enum class CategoryRole {
  kernel,
  equation_of_state,
  rate_term,  ///< pair terms of every rate evaluation, in the order of the category table
  tracker,    ///< pair terms of the observation sweep (diagnostic fields)
  boundary,
  shape,
  integrator,
  time_step,
  observer,
};

/// One interface category and the scene slot that selects its models: the one table both
/// the registry and the scene loader read.
struct CategoryInfo {
  std::string name;
  std::string description;
  std::string slot;        ///< JSON pointer of the scene slot: "/models/kernel"
  bool is_list = false;    ///< the slot takes a list of models
  json default_selection;  ///< when the scene omits the slot (a list for list slots); null: required
  CategoryRole role = CategoryRole::rate_term;
};

class Registry {
 public:
  static Registry& instance();

  /// The interface categories a scene can fill (fixed by the framework), in the order the
  /// engine composes them (the rate terms' order is their order here).
  static const std::vector<CategoryInfo>& categories();
  /// The category of that name; throws std::logic_error for an unknown one.
  static const CategoryInfo& category(const std::string& name);

  /// Whether a model compiled against framework version `built_against` may register; a
  /// refusal is remembered (take_refusals) so the plugin loader can report it.
  bool accepts_version(const char* built_against, const char* model_name);
  std::vector<std::string> take_refusals();
  void refuse(std::string reason) { refusals_.push_back(std::move(reason)); }
  std::size_t size() const;

  /// Adds a model; throws std::logic_error for an unknown category or a duplicate name.
  void add(PluginInfo info);
  /// Throws InputError naming the available models (and the closest match) if `name` is unknown.
  const PluginInfo& find(const std::string& category, const std::string& name, const std::string& pointer = {}) const;
  bool contains(const std::string& category, const std::string& name) const;
  std::vector<std::string> names(const std::string& category) const;
  /// Why `name` is not a model of `category`: the model's new name if it was renamed, else a
  /// "did you mean" for the nearest names (empty when none is near).
  std::string unknown_name_hint(const std::string& category, const std::string& name) const;
  std::vector<const PluginInfo*> all(const std::string& category = {}) const;

  /// Creates a model; `params` must already be resolved against its spec.
  template <class Interface>
  std::unique_ptr<Interface> create(const std::string& category, const std::string& name, const Params& params,
                                    const SceneContext& context) const {
    std::unique_ptr<Plugin> plugin = find(category, name).factory(params, context);
    auto* typed = dynamic_cast<Interface*>(plugin.get());
    if (typed == nullptr) throw std::logic_error(category + " '" + name + "' does not implement its interface");
    plugin.release();
    return std::unique_ptr<Interface>(typed);
  }

 private:
  std::map<std::string, std::map<std::string, PluginInfo>> tables_;
  std::vector<std::string> refusals_;
};

/// `static const Registrar<MyModel> registrar{{"viscosity", "my_model", "...", "...", {params}}};`
/// MyModel must be constructible from (const Params&, const SceneContext&). `built_against` is
/// the framework version of the headers the model was compiled with (inline, so a plugin
/// library carries its own); another version is refused instead of registered.
template <class Model>
struct Registrar {
  explicit Registrar(PluginInfo info, const char* built_against = kVersion) {
    if (!Registry::instance().accepts_version(built_against, info.name.c_str())) return;
    info.factory = [](const Params& params, const SceneContext& context) -> std::unique_ptr<Plugin> {
      return std::make_unique<Model>(params, context);
    };
    try {
      Registry::instance().add(std::move(info));
    } catch (const std::logic_error& e) {  // duplicate name: reported, never thrown from a static
      Registry::instance().refuse(e.what());
    }
  }
};

}  // namespace sphlab
