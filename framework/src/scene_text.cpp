// Scene text: JSON parsing with line and column on errors, and the command line's --set overrides.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

#include "sphlab/scene.hpp"

namespace sphlab {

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

namespace {

bool parse_index(const std::string& token, std::size_t& index) {
  if (token.empty() || token.size() > 9 ||
      !std::all_of(token.begin(), token.end(), [](unsigned char ch) { return std::isdigit(ch) != 0; }))
    return false;
  index = std::stoul(token);
  return true;
}

}  // namespace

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

}  // namespace sphlab
