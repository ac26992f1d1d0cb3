#include "sphlab/plugin_loader.hpp"

#include <dlfcn.h>

#include <set>

#include "sphlab/diagnostics.hpp"
#include "sphlab/registry.hpp"

namespace sphlab {

void load_plugin_library(const std::filesystem::path& path, const std::string& where) {
  static std::set<std::string> loaded;
  std::error_code ec;
  const std::filesystem::path canonical = std::filesystem::weakly_canonical(path, ec);
  if (!std::filesystem::exists(canonical))
    throw InputError(where, "plugin library '" + path.string() + "' does not exist",
                     "give the path of a shared library built against sphlab (relative paths: to the scene's folder)");
  if (loaded.count(canonical.string()) != 0) return;
  Registry& registry = Registry::instance();
  const std::size_t before = registry.size();
  void* handle = dlopen(canonical.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr)
    throw InputError(where, std::string("cannot load plugin library: ") + dlerror(), "rebuild it against this sphlab");
  const auto refusals = registry.take_refusals();
  if (!refusals.empty()) {
    // Models it did register keep pointing into the library: unload it only if there are none.
    if (registry.size() == before) dlclose(handle);
    throw InputError(where, "plugin library '" + path.string() + "' refused: " + join(refusals, "; "),
                     "rebuild it against this sphlab (" + std::string(kVersion) + ")");
  }
  if (registry.size() == before) {
    dlclose(handle);
    throw InputError(where, "'" + path.string() + "' registers no sphlab model",
                     "give a library that defines sphlab::Registrar objects");
  }
  loaded.insert(canonical.string());  // kept loaded for the life of the process
}

}  // namespace sphlab
