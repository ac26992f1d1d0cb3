#pragma once
// Scene files: parsing (with line and column on malformed JSON), command-line overrides and
// validation of everything except plugin context checks (see Simulation). docs/scene-format.md.
#include <filesystem>
#include <string>
#include <vector>

#include "sphlab/interfaces.hpp"
#include "sphlab/params.hpp"

namespace sphlab {

/// A plugin slot of the scene: where it lives, which registry category fills it.
struct SlotInfo {
  std::string pointer;   ///< "/models/kernel"
  std::string category;  ///< registry category
  bool is_list = false;  ///< a list of models (viscosity, trackers, observers)
  json default_value;    ///< default selection when the scene omits the slot
};
const std::vector<SlotInfo>& scene_slots();

struct Scene {
  json resolved;         ///< the scene with every default filled in
  SceneContext context;  ///< derived values (h, c0, counts, ...)
  std::string source;    ///< file it came from
  /// Resolved selection(s) of a slot: an object, or an array for list slots.
  const json& slot(const SlotInfo& slot) const;
};

/// Parses JSON text; malformed input raises InputError naming line and column.
json parse_json_text(const std::string& text, const std::string& source);
/// Reads and parses a file; a missing or unreadable file raises InputError.
json read_json_file(const std::filesystem::path& path);

/// Applies "a.b.0.c=VALUE" to a raw scene. VALUE is parsed as JSON, else taken as a string.
/// Missing objects on the way are created (validation then reports unknown keys); list
/// indices must be in range.
void apply_override(json& scene, const std::string& assignment);

/// Validates a raw scene (after overrides), collecting every problem; fills defaults and
/// derives the SceneContext. Throws InputError (exit code 2) listing all issues.
Scene resolve_scene(const json& raw, const std::string& source = {});

/// Convenience: read, override, resolve.
Scene load_scene(const std::filesystem::path& path, const std::vector<std::string>& overrides = {});

/// Bytes a run of this scene needs, estimated before anything is allocated.
std::size_t estimate_memory_bytes(const SceneContext& context);

}  // namespace sphlab
