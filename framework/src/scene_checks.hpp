#pragma once
// Checks shared by the sections of scene validation: unknown keys, D-vectors, sections and
// model selections, each problem added to an IssueList with its JSON pointer and a fix.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "sphlab/params.hpp"
#include "sphlab/registry.hpp"

namespace sphlab::scene_checks {

using Vec = std::array<double, 3>;

inline constexpr const char* kAxisNames[3] = {"x", "y", "z"};

/// A face of the domain box by name: left/right (x), bottom/top (y), back/front (z).
struct WallName {
  const char* name;
  int axis;
  int side;
};
inline constexpr WallName kWallNames[6] = {{"left", 0, 0}, {"right", 0, 1}, {"bottom", 1, 0},
                                           {"top", 1, 1},  {"back", 2, 0},  {"front", 2, 1}};

std::vector<std::string> axis_choices(int dimension);
std::vector<std::string> wall_choices(int dimension);

/// Adds an issue for every key of `object` not in `allowed`.
void check_keys(const json& object, const std::vector<std::string>& allowed, const std::string& pointer,
                IssueList& issues);
/// Reads a D-vector of finite numbers; returns false (and adds an issue) when invalid.
bool read_vector(const json& object, const std::string& key, int dimension, const std::string& pointer,
                 IssueList& issues, Vec& out, const char* fix_example);
json vector_json(const Vec& v, int dimension);
/// raw[key], or an empty object when absent (an issue when required).
const json& section(const json& raw, const std::string& key, IssueList& issues, bool required);

/// Resolves one model selection of a category (string shorthand, or an object with "type";
/// an object without "type" selects the category's default model).
json resolve_selection(const CategoryInfo& category, const json& given, const std::string& pointer, IssueList& issues);
/// Resolves a category's slot: its default when absent, one selection or a list.
json resolve_slot(const CategoryInfo& category, const json* given, IssueList& issues);
/// Makes a shape's "file" absolute (taken from the scene's folder), so that the resolved
/// scene runs from anywhere; a path that cannot be resolved is left for the shape to report.
void absolute_file(json& shape, const std::filesystem::path& scene_folder);

}  // namespace sphlab::scene_checks
