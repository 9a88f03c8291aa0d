#include "footfall/sim/mesh.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "footfall/core/error.hpp"
#include "footfall/core/json.hpp"

namespace footfall::sim {

void TriangleMesh::append(const TriangleMesh& other) {
  const int offset = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const auto& t : other.triangles) triangles.push_back(t + Eigen::Vector3i::Constant(offset));
}

TriangleMesh TriangleMesh::transformed(const Eigen::Isometry3d& T) const {
  TriangleMesh out = *this;
  for (auto& v : out.vertices) v = (T * v.cast<double>()).cast<float>();
  return out;
}

void TriangleMesh::validate(const std::string& what) const {
  const int n = static_cast<int>(vertices.size());
  for (std::size_t i = 0; i < vertices.size(); ++i)
    if (!vertices[i].allFinite()) fail(ErrorCategory::Input, "{}: vertex {} is not finite", what, i);
  for (std::size_t i = 0; i < triangles.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (triangles[i][k] < 0 || triangles[i][k] >= n)
        fail(ErrorCategory::Input, "{}: face {} refers to vertex {} but there are {} vertices", what, i, triangles[i][k], n);
}

TriangleMesh boxMesh(const Eigen::Vector3d& size, const Eigen::Isometry3d& T_world_box) {
  TriangleMesh m;
  const Eigen::Vector3d h = size / 2;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d local((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
    m.vertices.push_back((T_world_box * local).cast<float>());
  }
  // Two counter-clockwise (outward) triangles per face.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.emplace_back(q[0], q[1], q[2]);
    m.triangles.emplace_back(q[0], q[2], q[3]);
  }
  return m;
}

namespace {

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

PlyType plyType(const std::string& name, const std::string& file) {
  if (name == "char" || name == "int8") return PlyType::Int8;
  if (name == "uchar" || name == "uint8") return PlyType::UInt8;
  if (name == "short" || name == "int16") return PlyType::Int16;
  if (name == "ushort" || name == "uint16") return PlyType::UInt16;
  if (name == "int" || name == "int32") return PlyType::Int32;
  if (name == "uint" || name == "uint32") return PlyType::UInt32;
  if (name == "float" || name == "float32") return PlyType::Float32;
  if (name == "double" || name == "float64") return PlyType::Float64;
  fail(ErrorCategory::Input, "{}: unknown PLY property type '{}'", file, name);
}

int plySize(PlyType t) {
  switch (t) {
    case PlyType::Int8: case PlyType::UInt8: return 1;
    case PlyType::Int16: case PlyType::UInt16: return 2;
    case PlyType::Int32: case PlyType::UInt32: case PlyType::Float32: return 4;
    case PlyType::Float64: return 8;
  }
  return 0;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;
  bool is_list = false;
  PlyType count_type = PlyType::UInt8;
};

struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> properties;
};

class PlyReader {
 public:
  PlyReader(std::istream& in, const std::string& file, int format) : in_(in), file_(file), format_(format) {}

  double read(PlyType t) {
    if (format_ == 0) {
      std::string token;
      if (!(in_ >> token)) fail(ErrorCategory::Input, "{}: unexpected end of PLY data", file_);
      char* end = nullptr;
      const double v = std::strtod(token.c_str(), &end);
      if (end == token.c_str() || *end != '\0') fail(ErrorCategory::Input, "{}: bad PLY value '{}'", file_, token);
      return v;
    }
    unsigned char buf[8];
    const int n = plySize(t);
    if (!in_.read(reinterpret_cast<char*>(buf), n)) fail(ErrorCategory::Input, "{}: unexpected end of PLY data (truncated file)", file_);
    const bool file_big = format_ == 2;
    if (file_big != (std::endian::native == std::endian::big))
      for (int i = 0; i < n / 2; ++i) std::swap(buf[i], buf[n - 1 - i]);
    switch (t) {
      case PlyType::Int8: { std::int8_t v; std::memcpy(&v, buf, 1); return v; }
      case PlyType::UInt8: { std::uint8_t v; std::memcpy(&v, buf, 1); return v; }
      case PlyType::Int16: { std::int16_t v; std::memcpy(&v, buf, 2); return v; }
      case PlyType::UInt16: { std::uint16_t v; std::memcpy(&v, buf, 2); return v; }
      case PlyType::Int32: { std::int32_t v; std::memcpy(&v, buf, 4); return v; }
      case PlyType::UInt32: { std::uint32_t v; std::memcpy(&v, buf, 4); return v; }
      case PlyType::Float32: { float v; std::memcpy(&v, buf, 4); return v; }
      case PlyType::Float64: { double v; std::memcpy(&v, buf, 8); return v; }
    }
    return 0;
  }

 private:
  std::istream& in_;
  const std::string& file_;
  int format_;  // 0 ascii, 1 binary little endian, 2 binary big endian
};

TriangleMesh readPly(std::istream& in, const std::string& file) {
  std::string line;
  std::getline(in, line);
  if (line.rfind("ply", 0) != 0) fail(ErrorCategory::Input, "{}: not a PLY file (first line is not 'ply')", file);
  int format = -1;
  std::vector<PlyElement> elements;
  bool header_done = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream s(line);
    std::string word;
    s >> word;
    if (word == "format") {
      std::string f;
      s >> f;
      if (f == "ascii") format = 0;
      else if (f == "binary_little_endian") format = 1;
      else if (f == "binary_big_endian") format = 2;
      else fail(ErrorCategory::Input, "{}: unknown PLY format '{}'", file, f);
    } else if (word == "element") {
      PlyElement e;
      if (!(s >> e.name >> e.count) || e.count < 0) fail(ErrorCategory::Input, "{}: malformed PLY element line '{}'", file, line);
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) fail(ErrorCategory::Input, "{}: PLY property before any element", file);
      PlyProperty p;
      std::string type;
      s >> type;
      if (type == "list") {
        std::string ct, it;
        s >> ct >> it >> p.name;
        p.is_list = true;
        p.count_type = plyType(ct, file);
        p.type = plyType(it, file);
      } else {
        p.type = plyType(type, file);
        s >> p.name;
      }
      if (p.name.empty()) fail(ErrorCategory::Input, "{}: malformed PLY property line '{}'", file, line);
      elements.back().properties.push_back(p);
    } else if (word == "end_header") {
      header_done = true;
      break;
    } else if (word == "comment" || word == "obj_info" || word.empty()) {
      continue;
    } else {
      fail(ErrorCategory::Input, "{}: unexpected PLY header line '{}'", file, line);
    }
  }
  if (!header_done) fail(ErrorCategory::Input, "{}: PLY header has no end_header", file);
  if (format < 0) fail(ErrorCategory::Input, "{}: PLY header has no format line", file);

  TriangleMesh mesh;
  PlyReader reader(in, file, format);
  bool have_faces = false;
  for (const auto& e : elements) {
    if (e.count > 50'000'000) fail(ErrorCategory::Input, "{}: PLY element '{}' has too many entries ({})", file, e.name, e.count);
    int ix = -1, iy = -1, iz = -1;
    if (e.name == "vertex") {
      for (std::size_t i = 0; i < e.properties.size(); ++i) {
        if (e.properties[i].name == "x") ix = static_cast<int>(i);
        if (e.properties[i].name == "y") iy = static_cast<int>(i);
        if (e.properties[i].name == "z") iz = static_cast<int>(i);
      }
      if (ix < 0 || iy < 0 || iz < 0) fail(ErrorCategory::Input, "{}: PLY vertex element lacks x, y or z", file);
      mesh.vertices.reserve(static_cast<std::size_t>(e.count));
    }
    if (e.name == "face") have_faces = true;
    for (long long k = 0; k < e.count; ++k) {
      Eigen::Vector3f v = Eigen::Vector3f::Zero();
      for (std::size_t i = 0; i < e.properties.size(); ++i) {
        const auto& p = e.properties[i];
        if (p.is_list) {
          const double n = reader.read(p.count_type);
          if (!(n >= 0 && n <= 1000)) fail(ErrorCategory::Input, "{}: PLY list of bad length {}", file, n);
          std::vector<int> idx(static_cast<std::size_t>(n));
          for (auto& id : idx) id = static_cast<int>(reader.read(p.type));
          if (e.name == "face" && (p.name == "vertex_indices" || p.name == "vertex_index")) {
            if (idx.size() < 3) fail(ErrorCategory::Input, "{}: face {} has fewer than 3 vertices", file, k);
            for (std::size_t j = 1; j + 1 < idx.size(); ++j) mesh.triangles.emplace_back(idx[0], idx[j], idx[j + 1]);
          }
        } else {
          const double value = reader.read(p.type);
          if (e.name == "vertex") {
            if (static_cast<int>(i) == ix) v.x() = static_cast<float>(value);
            if (static_cast<int>(i) == iy) v.y() = static_cast<float>(value);
            if (static_cast<int>(i) == iz) v.z() = static_cast<float>(value);
          }
        }
      }
      if (e.name == "vertex") mesh.vertices.push_back(v);
    }
  }
  if (!have_faces || mesh.triangles.empty()) fail(ErrorCategory::Input, "{}: PLY file has no faces (a terrain mesh needs triangles)", file);
  mesh.validate(file);
  return mesh;
}

TriangleMesh readObj(std::istream& in, const std::string& file) {
  TriangleMesh mesh;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream s(line);
    std::string word;
    s >> word;
    if (word == "v") {
      double x, y, z;
      if (!(s >> x >> y >> z)) fail(ErrorCategory::Input, "{}:{}: malformed vertex line", file, line_no);
      mesh.vertices.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    } else if (word == "f") {
      std::vector<int> idx;
      std::string token;
      while (s >> token) {
        const auto slash = token.find('/');
        const std::string head = token.substr(0, slash);
        char* end = nullptr;
        const long v = std::strtol(head.c_str(), &end, 10);
        if (head.empty() || *end != '\0' || v == 0) fail(ErrorCategory::Input, "{}:{}: malformed face index '{}'", file, line_no, token);
        idx.push_back(v > 0 ? static_cast<int>(v - 1) : static_cast<int>(mesh.vertices.size()) + static_cast<int>(v));
      }
      if (idx.size() < 3) fail(ErrorCategory::Input, "{}:{}: face has fewer than 3 vertices", file, line_no);
      for (std::size_t j = 1; j + 1 < idx.size(); ++j) mesh.triangles.emplace_back(idx[0], idx[j], idx[j + 1]);
    }
  }
  if (mesh.triangles.empty()) fail(ErrorCategory::Input, "{}: OBJ file has no faces", file);
  mesh.validate(file);
  return mesh;
}

}  // namespace

TriangleMesh readMesh(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(ErrorCategory::Input, "cannot open mesh file '{}'", file.string());
  std::string ext = file.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".ply") return readPly(in, file.string());
  if (ext == ".obj") return readObj(in, file.string());
  fail(ErrorCategory::Input, "mesh file '{}' must be .ply or .obj", file.string());
}

void writePly(const std::filesystem::path& file, const TriangleMesh& mesh) {
  std::string out = fmt::format(
      "ply\nformat binary_little_endian 1.0\ncomment footfall ground-truth mesh\nelement vertex {}\n"
      "property float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
      mesh.vertices.size(), mesh.triangles.size());
  static_assert(std::endian::native == std::endian::little, "PLY writer assumes a little-endian host");
  for (const auto& v : mesh.vertices) out.append(reinterpret_cast<const char*>(v.data()), 3 * sizeof(float));
  for (const auto& t : mesh.triangles) {
    out.push_back(static_cast<char>(3));
    const std::int32_t idx[3] = {t.x(), t.y(), t.z()};
    out.append(reinterpret_cast<const char*>(idx), sizeof(idx));
  }
  writeTextFileAtomic(file, out);
}

void writePointCloudPly(const std::filesystem::path& file, const std::vector<Eigen::Vector3f>& points) {
  std::string out = fmt::format(
      "ply\nformat binary_little_endian 1.0\ncomment footfall point cloud\nelement vertex {}\n"
      "property float x\nproperty float y\nproperty float z\nend_header\n",
      points.size());
  for (const auto& p : points) out.append(reinterpret_cast<const char*>(p.data()), 3 * sizeof(float));
  writeTextFileAtomic(file, out);
}

}  // namespace footfall::sim
