// libFuzzer target for the scene loader: any input must either load or raise InputError;
// any other exception, crash or sanitizer report is a bug. Build: scripts/run_fuzz.sh.
#include <cstddef>
#include <cstdint>
#include <string>

#include "sphlab/scene.hpp"
#include "sphlab/simulation.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const sphlab::json raw = sphlab::parse_json_text(text, "fuzz");
    sphlab::Scene scene = sphlab::resolve_scene(raw, "fuzz");
    sphlab::Simulation simulation(std::move(scene));  // plugin context checks, no allocation
    (void)simulation.composition();
  } catch (const sphlab::InputError&) {
  }
  return 0;
}
