#pragma once
// Listings of the registry: `sphlab plugins` text, --json and --markdown (docs/plugins.md).
#include <string>

#include "sphlab/params.hpp"

namespace sphlab {
json plugins_json(const std::string& category = {});
std::string plugins_text(const std::string& category = {});
std::string plugins_markdown(const std::string& category = {});
}  // namespace sphlab
