#pragma once
// Plugin registry: one table per interface category, keyed by readable names. A model registers
// itself from its own source file with a static `Registrar`; nothing central is edited.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sphlab/params.hpp"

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
  std::function<std::unique_ptr<Plugin>(const Params&, const SceneContext&)> factory = nullptr;
  json to_json() const;  ///< everything but the factory
};

struct CategoryInfo {
  std::string name;
  std::string description;
};

class Registry {
 public:
  static Registry& instance();

  /// The interface categories a scene can fill (fixed by the framework).
  static const std::vector<CategoryInfo>& categories();

  /// Adds a model; throws std::logic_error for an unknown category or a duplicate name.
  void add(PluginInfo info);
  /// Throws InputError naming the available models (and the closest match) if `name` is unknown.
  const PluginInfo& find(const std::string& category, const std::string& name,
                         const std::string& pointer = {}) const;
  bool contains(const std::string& category, const std::string& name) const;
  std::vector<std::string> names(const std::string& category) const;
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
};

/// `static const Registrar<MyModel> registrar{{"viscosity", "my_model", "...", "...", {params}}};`
/// MyModel must be constructible from (const Params&, const SceneContext&).
template <class Model>
struct Registrar {
  explicit Registrar(PluginInfo info) {
    info.factory = [](const Params& params, const SceneContext& context) -> std::unique_ptr<Plugin> {
      return std::make_unique<Model>(params, context);
    };
    Registry::instance().add(std::move(info));
  }
};

}  // namespace sphlab
