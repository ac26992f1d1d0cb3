#include "sphlab/build_identity.hpp"

#include <elf.h>
#include <fmt/format.h>
#include <link.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace sphlab {
namespace {

/// The descriptor of the NT_GNU_BUILD_ID note in a PT_NOTE segment of a loaded object, in hex
/// ("" if it has none). A note's descriptor and the next note start at the segment's alignment
/// (4, or 8 for some) from the segment's start, as glibc reads them (ELF_NOTE_DESC_OFFSET).
std::string build_id_in(const char* notes, std::size_t size, std::size_t alignment) {
  const auto aligned = [alignment](std::size_t n) { return (n + alignment - 1) / alignment * alignment; };
  std::size_t offset = 0;
  while (offset + sizeof(ElfW(Nhdr)) <= size) {
    ElfW(Nhdr) note;
    std::memcpy(&note, notes + offset, sizeof note);
    const std::size_t name_at = offset + sizeof note, desc_at = aligned(name_at + note.n_namesz);
    if (desc_at + note.n_descsz > size) break;
    if (note.n_type == NT_GNU_BUILD_ID && note.n_namesz == 4 && std::memcmp(notes + name_at, "GNU", 4) == 0) {
      std::string hex;
      for (std::size_t k = 0; k < note.n_descsz; ++k)
        hex += fmt::format("{:02x}", static_cast<unsigned char>(notes[desc_at + k]));
      return hex;
    }
    offset = aligned(desc_at + note.n_descsz);
  }
  return "";
}

/// For an object without a build ID: its file's size and modification time.
std::string file_stamp(const std::string& path) {
  std::error_code error;
  const auto size = std::filesystem::file_size(path, error);
  if (error) return "unreadable";
  const auto time = std::filesystem::last_write_time(path, error);
  return fmt::format("{}:{}", size, error ? 0 : time.time_since_epoch().count());
}

int add_object(dl_phdr_info* info, std::size_t, void* data) {
  auto& objects = *static_cast<std::vector<LoadedObject>*>(data);
  std::string path = info->dlpi_name != nullptr ? info->dlpi_name : "";
  if (path.rfind("linux-vdso", 0) == 0 || path.rfind("linux-gate", 0) == 0) return 0;  // the kernel's
  if (path.empty()) {                                                                  // the executable
    std::error_code error;
    path = std::filesystem::read_symlink("/proc/self/exe", error).string();
  }
  std::string id;
  for (int k = 0; k < info->dlpi_phnum && id.empty(); ++k) {
    const ElfW(Phdr)& segment = info->dlpi_phdr[k];
    if (segment.p_type != PT_NOTE) continue;
    id = build_id_in(reinterpret_cast<const char*>(info->dlpi_addr + segment.p_vaddr), segment.p_memsz,
                     segment.p_align >= 8 ? 8 : 4);
  }
  objects.push_back({path, id.empty() ? file_stamp(path) : id});
  return 0;
}

}  // namespace

std::vector<LoadedObject> loaded_objects() {
  std::vector<LoadedObject> objects;
  dl_iterate_phdr(add_object, &objects);
  return objects;
}

std::string build_identity() {
  std::vector<std::string> ids;
  for (const auto& object : loaded_objects()) ids.push_back(object.build_id);
  std::sort(ids.begin(), ids.end());
  std::uint64_t hash = 14695981039346656037ull;  // FNV-1a, 64 bits
  for (const auto& id : ids)
    for (const char ch : id + ";") hash = (hash ^ static_cast<unsigned char>(ch)) * 1099511628211ull;
  return fmt::format("{:016x}", hash);
}

}  // namespace sphlab
