#pragma once
// Shared libraries of models loaded at run time (scene key "plugins", or --plugin PATH): their
// static registrars add the models to the registry, to be selected by name like built-in ones.
#include <filesystem>
#include <string>

namespace sphlab {

/// Loads a plugin library once. Raises InputError (naming `where`) when it cannot be loaded,
/// registers nothing, or was built against another framework version.
void load_plugin_library(const std::filesystem::path& path, const std::string& where);

}  // namespace sphlab
