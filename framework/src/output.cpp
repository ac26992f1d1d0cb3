#include "sphlab/output.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "sphlab/communicator.hpp"

namespace sphlab {

void write_file_atomic(const std::filesystem::path& path, const std::string& content) {
  if (world().is_root()) write_own_file_atomic(path, content);
}

void write_own_file_atomic(const std::filesystem::path& path, const std::string& content) {
  const std::filesystem::path temporary = path.string() + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + temporary.string());
    out << content;
    out.flush();
    if (!out) throw std::runtime_error("write failed: " + temporary.string());
  }
  std::filesystem::rename(temporary, path);
}

CsvSeries::CsvSeries(std::filesystem::path path, const std::vector<std::string>& columns)
    : path_(std::move(path)), columns_(columns.size()) {
  for (std::size_t k = 0; k < columns.size(); ++k) content_ += (k ? "," : "") + columns[k];
  content_ += '\n';
  restore(content_);
}

void CsvSeries::append(const std::vector<double>& values) {
  if (values.size() != columns_) throw std::logic_error("CsvSeries: wrong number of values for " + path_.string());
  std::string line;
  for (std::size_t k = 0; k < values.size(); ++k) line += (k ? "," : "") + fmt::format("{:.10g}", values[k]);
  line += '\n';
  content_ += line;
  if (!world().is_root()) return;
  stream_ << line;
  stream_.flush();
  if (!stream_) throw std::runtime_error("write failed: " + path_.string());
}

void CsvSeries::restore(const std::string& content) {
  content_ = content;
  stream_.close();
  if (!world().is_root()) return;
  write_file_atomic(path_, content_);
  stream_.open(path_, std::ios::binary | std::ios::app);
  if (!stream_) throw std::runtime_error("cannot append to " + path_.string());
}

namespace {

/// Appends a raw appended-data block: UInt64 byte count, then the values.
template <class T>
void append_block(std::string& data, const std::vector<T>& values) {
  const std::uint64_t bytes = values.size() * sizeof(T);
  data.append(reinterpret_cast<const char*>(&bytes), sizeof bytes);
  data.append(reinterpret_cast<const char*>(values.data()), bytes);
}

}  // namespace

std::string vtu_text(const ParticleSet& particles, std::size_t count, const std::vector<VtuArray>& arrays) {
  std::string header, data;
  auto data_array = [&](const std::string& attributes) {
    header += fmt::format("<DataArray {} format=\"appended\" offset=\"{}\"/>\n", attributes, data.size());
  };
  const auto x = particles.vector_field(ParticleSet::position_names());
  std::vector<double> points(3 * count, 0.0);
  for (std::size_t i = 0; i < count; ++i)
    for (int d = 0; d < particles.dimension(); ++d) points[3 * i + d] = x[d][i];
  header += fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n<Points>\n", count, count);
  data_array("type=\"Float64\" NumberOfComponents=\"3\"");
  append_block(data, points);
  header += "</Points>\n<Cells>\n";
  std::vector<std::int64_t> index(count);
  for (std::size_t i = 0; i < count; ++i) index[i] = static_cast<std::int64_t>(i);
  data_array("type=\"Int64\" Name=\"connectivity\"");
  append_block(data, index);
  for (auto& k : index) ++k;
  data_array("type=\"Int64\" Name=\"offsets\"");
  append_block(data, index);
  data_array("type=\"UInt8\" Name=\"types\"");
  append_block(data, std::vector<std::uint8_t>(count, 1));  // VTK_VERTEX
  header += "</Cells>\n<PointData>\n";
  for (const VtuArray& a : arrays) {
    if (a.type == VtuArray::Type::kind) {
      data_array(fmt::format("type=\"UInt8\" Name=\"{}\"", a.name));
      append_block(data, std::vector<std::uint8_t>(particles.kind(), particles.kind() + count));
    } else if (a.type == VtuArray::Type::int64) {
      const double* f = particles.field(a.fields.at(0));
      std::vector<std::int64_t> values(count);
      for (std::size_t i = 0; i < count; ++i) values[i] = static_cast<std::int64_t>(f[i]);
      data_array(fmt::format("type=\"Int64\" Name=\"{}\"", a.name));
      append_block(data, values);
    } else {
      const std::size_t components = a.fields.size() == 1 ? 1 : 3;
      std::vector<double> values(components * count, 0.0);
      for (std::size_t c = 0; c < a.fields.size(); ++c) {
        const double* f = particles.field(a.fields[c]);
        for (std::size_t i = 0; i < count; ++i) values[components * i + c] = f[i];
      }
      data_array(fmt::format("type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{}\"", a.name, components));
      append_block(data, values);
    }
  }
  return "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt64\">\n<UnstructuredGrid>\n" +
         header + "</PointData>\n</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_" + data +
         "\n</AppendedData>\n</VTKFile>\n";
}

std::string pvd_text(const std::vector<std::pair<double, std::string>>& frames) {
  std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const auto& [t, file] : frames)
    s += fmt::format("<DataSet timestep=\"{:.10g}\" part=\"0\" file=\"{}\"/>\n", t, file);
  s += "</Collection>\n</VTKFile>\n";
  return s;
}

const VtuData::Array& VtuData::at(const std::string& name) const {
  for (const auto& entry : arrays)
    if (entry.name == name) return entry;
  throw std::runtime_error("VTU has no array '" + name + "'");
}

namespace {

std::string attribute(const std::string& tag, const std::string& name) {
  const auto at = tag.find(" " + name + "=\"");
  if (at == std::string::npos) return "";
  const auto begin = at + name.size() + 3;
  return tag.substr(begin, tag.find('"', begin) - begin);
}

/// Values of the appended block at `offset` (after the '_' of the AppendedData section).
std::vector<double> read_block(const std::string& text, std::size_t base, std::size_t offset, const std::string& type) {
  std::uint64_t bytes = 0;
  if (base + offset + sizeof bytes > text.size()) throw std::runtime_error("VTU: block offset past the end");
  std::memcpy(&bytes, text.data() + base + offset, sizeof bytes);
  const char* begin = text.data() + base + offset + sizeof bytes;
  if (base + offset + sizeof bytes + bytes > text.size()) throw std::runtime_error("VTU: block past the end");
  std::vector<double> values;
  auto convert = [&](auto sample) {
    using T = decltype(sample);
    values.resize(bytes / sizeof(T));
    for (std::size_t k = 0; k < values.size(); ++k) {
      T v;
      std::memcpy(&v, begin + k * sizeof(T), sizeof(T));
      values[k] = static_cast<double>(v);
    }
  };
  if (type == "Float64")
    convert(double{});
  else if (type == "Int64")
    convert(std::int64_t{});
  else if (type == "UInt8")
    convert(std::uint8_t{});
  else
    throw std::runtime_error("VTU: unsupported type " + type);
  return values;
}

}  // namespace

VtuData parse_vtu(const std::string& text) {
  const std::size_t appended = text.find("<AppendedData encoding=\"raw\">");
  if (appended == std::string::npos) throw std::runtime_error("VTU: no raw appended data");
  const std::size_t base = text.find('_', appended) + 1;
  const std::size_t point_data = text.find("<PointData>");
  VtuData data;
  for (std::size_t pos = text.find("<DataArray"); pos != std::string::npos && pos < appended;
       pos = text.find("<DataArray", pos + 1)) {
    const std::string tag = text.substr(pos, text.find('>', pos) - pos);
    std::vector<double> values = read_block(text, base, std::stoull(attribute(tag, "offset")), attribute(tag, "type"));
    if (pos < point_data && attribute(tag, "Name").empty()) {
      data.points = std::move(values);
    } else if (pos > point_data) {
      const std::string components = attribute(tag, "NumberOfComponents");
      data.arrays.push_back({attribute(tag, "Name"), attribute(tag, "type"),
                             components.empty() ? 1 : std::stoi(components), std::move(values)});
    }
  }
  return data;
}

}  // namespace sphlab
