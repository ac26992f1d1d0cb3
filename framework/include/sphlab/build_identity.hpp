#pragma once
// Which build of sphlab this process runs: the GNU build IDs (a hash the linker writes over
// each binary's contents) of the executable and of every shared library loaded into it (the
// core with its models, plugin libraries, the C++, OpenMP and maths libraries). Two processes
// of one build have the same identity; a rebuild that changes any of them, or a loaded plugin
// library, another. `sphlab study` reruns the runs another build made (docs/studies.md).
#include <string>
#include <vector>

namespace sphlab {

struct LoadedObject {
  std::string path;      ///< the file it was loaded from
  std::string build_id;  ///< hex digits; without a build ID note, "size:mtime" of the file
};

/// The objects loaded into this process now, in load order (the kernel's vDSO left out).
std::vector<LoadedObject> loaded_objects();

/// 16 hex digits over the build IDs of loaded_objects(), in an order of their own (the load
/// order does not enter), not their paths: moving a build elsewhere keeps its identity, unless
/// an object has no build ID (its size and mtime then count, and a copy changes them). The
/// system's libraries count too: an update of the C or maths library is another build (it can
/// change results).
std::string build_identity();

}  // namespace sphlab
