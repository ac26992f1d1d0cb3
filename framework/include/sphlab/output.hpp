#pragma once
// Output files are written under a temporary name and renamed, so a crash never leaves a
// torn file: each file is complete or absent. In a run over several ranks the run's files are
// written by rank 0 alone (the others compute the same content and write nothing); files of
// one rank (its checkpoint) go through write_own_file_atomic().
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sphlab/particles.hpp"

namespace sphlab {

/// Writes `content` to `path` atomically (temporary file in the same folder, then rename), on
/// rank 0 only.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);
/// The same on every rank (a file per rank).
void write_own_file_atomic(const std::filesystem::path& path, const std::string& content);

/// A CSV time series: a header row, then one row per observation. The header (and a restore)
/// is written atomically; each row is appended and flushed, so a killed run leaves every row
/// written so far (at worst a torn last row) at a cost per row, not per file size.
class CsvSeries {
 public:
  CsvSeries() = default;
  CsvSeries(std::filesystem::path path, const std::vector<std::string>& columns);
  void append(const std::vector<double>& values);
  const std::filesystem::path& path() const { return path_; }
  /// Everything written so far (for checkpoints); restore() rewrites the file with it.
  const std::string& content() const { return content_; }
  void restore(const std::string& content);

 private:
  std::filesystem::path path_;
  std::size_t columns_ = 0;
  std::string content_;
  std::ofstream stream_;  ///< the file, opened for appending
};

/// One point-data array of a VTU frame: a scalar field, a vector field (its components as
/// one 3-component array, unused components 0, so ParaView draws it as a vector), the ids as
/// integers, or the particles' roles (kinds).
struct VtuArray {
  enum class Type { float64, int64, kind };
  std::string name;
  Type type = Type::float64;
  std::vector<std::string> fields;  ///< the scalar field or the D components; empty for kind
};

/// VTK XML UnstructuredGrid of particles [0, count) as vertices with the given point data,
/// binary: raw appended data with UInt64 block headers (8 bytes per double; ParaView, VTK).
std::string vtu_text(const ParticleSet& particles, std::size_t count, const std::vector<VtuArray>& arrays);
/// A ParaView .pvd collection listing (time, file) pairs.
std::string pvd_text(const std::vector<std::pair<double, std::string>>& frames);

/// Parsed VTU content written by vtu_text (used by tests and tools).
struct VtuData {
  struct Array {
    std::string name, type;  ///< VTK type name: Float64, Int64, UInt8
    int components = 1;
    std::vector<double> values;  ///< components per point, point by point
  };
  std::vector<double> points;  ///< 3 per point
  std::vector<Array> arrays;
  const Array& at(const std::string& name) const;
  const std::vector<double>& array(const std::string& name) const { return at(name).values; }
};
VtuData parse_vtu(const std::string& text);

}  // namespace sphlab
