// Which build a process runs: the GNU build IDs of its loaded objects, as readelf reads them
// from the files, and an identity that moves with what is loaded.
#include "sphlab/build_identity.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <regex>

#include "helpers.hpp"

using namespace sphlab;

namespace {

/// The build ID readelf reads from a file's notes ("" if none).
std::string readelf_build_id(const std::string& path) {
  const auto notes = test::run_command("readelf -n '" + path + "'");
  std::smatch match;
  return std::regex_search(notes.output, match, std::regex("Build ID: ([0-9a-f]+)")) ? match[1].str() : "";
}

}  // namespace

TEST_CASE("the loaded objects' build IDs are the ones their files carry") {
  const auto objects = loaded_objects();
  const auto core = std::find_if(objects.begin(), objects.end(), [](const LoadedObject& object) {
    return object.path.find("libsphlab_core") != std::string::npos;
  });
  REQUIRE(core != objects.end());
  CHECK(core->build_id.size() == 40);  // 160 bits, the linker's default
  CHECK(core->build_id == readelf_build_id(core->path));
  // The executable is listed by its file, not by the empty name the loader gives it.
  const auto self = std::filesystem::read_symlink("/proc/self/exe").string();
  const auto executable =
      std::find_if(objects.begin(), objects.end(), [&](const LoadedObject& object) { return object.path == self; });
  REQUIRE(executable != objects.end());
  CHECK(executable->build_id == readelf_build_id(self));
  for (const auto& object : objects) CHECK(object.path.find("vdso") == std::string::npos);
}

TEST_CASE("the build identity is stable in a process and changes with a library loaded into it") {
  const std::string before = build_identity();
  CHECK(std::regex_match(before, std::regex("[0-9a-f]{16}")));
  CHECK(build_identity() == before);
  // As a plugin library would: a library of the C library's package that no test links.
  void* library = dlopen("libanl.so.1", RTLD_NOW | RTLD_LOCAL);
  REQUIRE(library != nullptr);
  CHECK(build_identity() != before);
  dlclose(library);
}
