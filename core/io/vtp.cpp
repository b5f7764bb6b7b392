#include "core/io/vtp.h"

#include "core/io/atomic_file.h"
#include "core/io/fields.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace sphdrop::io {

namespace {

/// Writes value(i) for i < count, `per_line` to a line, as printf's "%lld" or "%.17g" would (with
/// std::to_chars, which is specified to give the same characters, through a local buffer: the
/// two snapshots of a 10^6-particle 2-D run, 407 MB, took 3.2 s less than with snprintf).
template <class Value>
void write_values(std::ostream& os, std::size_t count, bool integer, Value&& value,
                  std::size_t per_line = 6) {
  constexpr std::size_t room = 1 << 16, longest = 32;  // "%.17g" needs at most 24 characters
  std::vector<char> buffer(room);
  char* const begin = buffer.data();
  char* const full = begin + room - longest;
  char* at = begin;
  for (size_t i = 0; i < count; ++i) {
    const double v = value(i);
    const std::to_chars_result written =
        integer ? std::to_chars(at, at + longest, static_cast<long long>(v))
                : std::to_chars(at, at + longest, v, std::chars_format::general, 17);
    at = written.ptr;
    *at++ = (i + 1) % per_line == 0 ? '\n' : ' ';
    if (at >= full) {
      os.write(begin, at - begin);
      at = begin;
    }
  }
  *at++ = '\n';
  os.write(begin, at - begin);
}

/// A point-data array as the writer sees it: value(i) for i < n * components, interleaved.
struct ArraySource {
  const std::string& name;
  int components;
  bool integer;
  std::function<double(std::size_t)> value;
};

/// The document: n points, `arrays`, and point(i) for the 3 n coordinates (z = 0 in 2-D).
void write_document(std::ostream& os, long step, double time, int dimension, std::size_t n,
                    const std::vector<ArraySource>& arrays,
                    const std::function<double(std::size_t)>& point) {
  os << "<?xml version=\"1.0\"?>\n"
     << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
        "header_type=\"UInt64\">\n<PolyData>\n<FieldData>\n"
     << "<DataArray type=\"Float64\" Name=\"TIME\" NumberOfTuples=\"1\" format=\"ascii\">";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", time);
  os << buf << "</DataArray>\n"
     << "<DataArray type=\"Int64\" Name=\"step\" NumberOfTuples=\"1\" format=\"ascii\">" << step
     << "</DataArray>\n"
     << "<DataArray type=\"Int64\" Name=\"dimension\" NumberOfTuples=\"1\" format=\"ascii\">"
     << dimension << "</DataArray>\n</FieldData>\n"
     << "<Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"" << n << "\">\n<PointData>\n";
  for (const auto& a : arrays) {
    os << "<DataArray type=\"" << (a.integer ? "Int64" : "Float64") << "\" Name=\"" << a.name
       << "\" NumberOfComponents=\"" << a.components << "\" format=\"ascii\">\n";
    write_values(os, n * static_cast<std::size_t>(a.components), a.integer, a.value);
    os << "</DataArray>\n";
  }
  os << "</PointData>\n<Points>\n"
     << "<DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  write_values(os, 3 * n, false, point);
  os << "</DataArray>\n</Points>\n<Verts>\n"
     << "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  write_values(os, n, true, [](std::size_t i) { return static_cast<double>(i); }, 12);
  os << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  write_values(os, n, true, [](std::size_t i) { return static_cast<double>(i + 1); }, 12);
  os << "</DataArray>\n</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n";
}

std::string attribute(const std::string& tag, const std::string& name) {
  std::smatch m;
  std::regex re(name + "=\"([^\"]*)\"");
  if (std::regex_search(tag, m, re)) return m[1];
  return "";
}

}  // namespace

void write_vtp(const std::filesystem::path& path, const Snapshot& s) {
  write_file_atomically(path, [&](std::ostream& os) { write_vtp_text(os, s); });
}

void write_vtp_text(std::ostream& os, const Snapshot& s) {
  std::vector<ArraySource> arrays;
  for (const auto& a : s.arrays)
    arrays.push_back({a.name, a.components, a.integer, [&a](std::size_t i) { return a.values[i]; }});
  write_document(os, s.step, s.time, s.dimension, s.points.size() / 3, arrays,
                 [&s](std::size_t i) { return s.points[i]; });
}

template <int D>
void write_vtp(const std::filesystem::path& path, long step, double time, const Particles<D>& p) {
  std::vector<ArraySource> arrays;
  for (const ParticleField& field : particle_fields()) {
    if (!field.in_snapshots) continue;
    const FieldGetter<D> get = field.getter<D>();
    const std::size_t k = static_cast<std::size_t>(field.components);
    arrays.push_back({field.name, field.components, field.integer, [&p, get, k](std::size_t i) {
                        double value[3] = {0.0, 0.0, 0.0};
                        get(p, i / k, value);
                        return value[i % k];
                      }});
  }
  write_file_atomically(path, [&](std::ostream& os) {
    write_document(os, step, time, D, p.size(), arrays, [&p](std::size_t i) {
      const int d = static_cast<int>(i % 3);
      return d < D ? p.x[i / 3][d] : 0.0;
    });
  });
}
template void write_vtp<2>(const std::filesystem::path&, long, double, const Particles<2>&);
template void write_vtp<3>(const std::filesystem::path&, long, double, const Particles<3>&);

Snapshot read_vtp(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open snapshot");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  Snapshot s;
  bool in_points = false, in_verts = false;
  size_t pos = 0;
  while ((pos = text.find('<', pos)) != std::string::npos) {
    const size_t close = text.find('>', pos);
    if (close == std::string::npos) break;
    const std::string tag = text.substr(pos, close - pos + 1);
    pos = close + 1;
    if (tag.rfind("<Points", 0) == 0) in_points = true;
    if (tag.rfind("</Points", 0) == 0) in_points = false;
    if (tag.rfind("<Verts", 0) == 0) in_verts = true;
    if (tag.rfind("</Verts", 0) == 0) in_verts = false;
    if (tag.rfind("<DataArray", 0) != 0) continue;
    const size_t end = text.find("</DataArray>", pos);
    if (end == std::string::npos) throw std::runtime_error(path.string() + ": truncated file");
    std::istringstream body(text.substr(pos, end - pos));
    std::vector<double> values;
    for (double v; body >> v;) values.push_back(v);
    pos = end;
    const std::string name = attribute(tag, "Name");
    if (in_verts) continue;
    if (name == "TIME" && !values.empty()) s.time = values[0];
    else if (name == "step" && !values.empty()) s.step = static_cast<long>(values[0]);
    else if (name == "dimension" && !values.empty()) s.dimension = static_cast<int>(values[0]);
    else if (in_points) s.points = std::move(values);
    else {
      PointArray a;
      a.name = name;
      const std::string comps = attribute(tag, "NumberOfComponents");
      a.components = comps.empty() ? 1 : std::stoi(comps);
      a.integer = attribute(tag, "type") == "Int64";
      a.values = std::move(values);
      s.arrays.push_back(std::move(a));
    }
  }
  const size_t n = s.points.size() / 3;
  if (s.points.size() % 3 != 0) throw std::runtime_error(path.string() + ": bad Points array");
  for (const auto& a : s.arrays)
    if (a.values.size() != n * static_cast<size_t>(a.components))
      throw std::runtime_error(path.string() + ": array " + a.name + " has the wrong length");
  return s;
}

FrameData to_frame(const Snapshot& s) {
  FrameData f;
  f.step = s.step;
  f.time = s.time;
  f.dimension = s.dimension;
  const size_t n = s.points.size() / 3;
  f.x.resize(n);
  f.y.resize(n);
  if (s.dimension == 3) f.z.resize(n);
  for (size_t i = 0; i < n; ++i) {
    f.x[i] = s.points[3 * i];
    f.y[i] = s.points[3 * i + 1];
    if (s.dimension == 3) f.z[i] = s.points[3 * i + 2];
  }
  for (const auto& a : s.arrays) {
    if (a.components == 1) f.fields[a.name] = a.values;
    if (a.components == 3) f.vectors[a.name] = a.values;
  }
  // fields that snapshots do not store: the lengths of vector fields (speed = |velocity|)
  for (const ParticleField& field : particle_fields()) {
    if (field.in_snapshots || field.length_of.empty()) continue;
    for (const auto& a : s.arrays) {
      if (a.name != field.length_of) continue;
      const std::size_t k = static_cast<std::size_t>(a.components);
      std::vector<double> length(n);
      for (size_t i = 0; i < n; ++i) {
        double sum = 0.0;
        for (std::size_t c = 0; c < k; ++c) sum += a.values[k * i + c] * a.values[k * i + c];
        length[i] = std::sqrt(sum);
      }
      f.fields[field.name] = std::move(length);
    }
  }
  return f;
}

void write_pvd(const std::filesystem::path& path, const std::vector<PvdEntry>& entries) {
  std::ostringstream os;
  os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  char buf[40];
  for (const auto& e : entries) {
    std::snprintf(buf, sizeof buf, "%.10g", e.time);
    os << "<DataSet timestep=\"" << buf << "\" part=\"0\" file=\"" << e.file << "\"/>\n";
  }
  os << "</Collection>\n</VTKFile>\n";
  write_file_atomically(path, os.str());
}

std::vector<PvdEntry> read_pvd(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open collection");
  std::vector<PvdEntry> entries;
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("<DataSet") == std::string::npos) continue;
    entries.push_back({std::stod(attribute(line, "timestep")), attribute(line, "file")});
  }
  return entries;
}

}  // namespace sphdrop::io
