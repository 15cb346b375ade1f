#include "report/ply.hpp"

#include <bit>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "io/errors.hpp"

namespace ilslam::cli {
namespace fs = std::filesystem;

static_assert(std::endian::native == std::endian::little, "the PLY writer assumes a little-endian machine");

void writePly(const fs::path& file, const PlyCloud& cloud, bool with_edges) {
  std::ostringstream header;
  header << "ply\nformat binary_little_endian 1.0\n";
  for (const auto& c : cloud.comments) header << "comment " << c << "\n";
  header << "element vertex " << cloud.vertices.size()
         << "\nproperty float x\nproperty float y\nproperty float z\n"
            "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (with_edges || !cloud.edges.empty())
    header << "element edge " << cloud.edges.size() << "\nproperty int vertex1\nproperty int vertex2\n";
  header << "end_header\n";
  const fs::path tmp = fs::path(file.string() + ".tmp");
  {
    std::ofstream out(tmp, std::ios::binary);
    out << header.str();
    std::vector<char> body(cloud.vertices.size() * 15 + cloud.edges.size() * 8);
    char* p = body.data();
    for (const auto& v : cloud.vertices) {
      std::memcpy(p, &v.x, 4), std::memcpy(p + 4, &v.y, 4), std::memcpy(p + 8, &v.z, 4);
      p[12] = static_cast<char>(v.red), p[13] = static_cast<char>(v.green), p[14] = static_cast<char>(v.blue);
      p += 15;
    }
    for (const auto& e : cloud.edges) {
      std::memcpy(p, &e.vertex1, 4), std::memcpy(p + 4, &e.vertex2, 4);
      p += 8;
    }
    out.write(body.data(), static_cast<std::streamsize>(body.size()));
    if (!out) throw std::runtime_error(file.string() + ": cannot write");
  }
  fs::rename(tmp, file);
}

namespace {

// The header as lines, and where the body starts.
struct Header {
  std::vector<std::string> lines;
  std::size_t body_offset = 0;
};

Header readHeader(const fs::path& file, const std::string& bytes) {
  Header h;
  std::size_t pos = 0;
  while (true) {
    const std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string::npos)
      throw InputError(file, static_cast<int>(h.lines.size()) + 1, "header without end_header");
    std::string line = bytes.substr(pos, eol - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    h.lines.push_back(line);
    pos = eol + 1;
    if (line == "end_header") break;
  }
  h.body_offset = pos;
  return h;
}

}  // namespace

PlyCloud readPly(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, 0, "cannot open the PLY file");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const Header h = readHeader(file, bytes);
  PlyCloud cloud;
  if (h.lines.empty() || h.lines[0] != "ply") throw InputError(file, 1, "expected 'ply'");
  bool binary = false;
  if (h.lines.size() < 2) throw InputError(file, 2, "expected a format line");
  if (h.lines[1] == "format binary_little_endian 1.0") binary = true;
  else if (h.lines[1] != "format ascii 1.0")
    throw InputError(file, 2, "expected 'format binary_little_endian 1.0' or 'format ascii 1.0'");
  // The exact element and property sequence we accept.
  const std::vector<std::string> vertex_props{"property float x",   "property float y",     "property float z",
                                              "property uchar red", "property uchar green", "property uchar blue"};
  const std::vector<std::string> edge_props{"property int vertex1", "property int vertex2"};
  long long n_vertices = -1, n_edges = -1;
  std::size_t i = 2;
  auto elementCount = [&](const std::string& line, const std::string& name) {
    const std::string prefix = "element " + name + " ";
    if (line.rfind(prefix, 0) != 0) return -1LL;
    const std::string count = line.substr(prefix.size());
    if (count.empty() || count.find_first_not_of("0123456789") != std::string::npos)
      throw InputError(file, static_cast<int>(i) + 1, "expected a count after '" + prefix + "'");
    return std::stoll(count);
  };
  auto expectProperties = [&](const std::vector<std::string>& props) {
    for (const auto& p : props) {
      if (i >= h.lines.size() || h.lines[i] != p)
        throw InputError(file, static_cast<int>(i) + 1, "expected '" + p + "'");
      ++i;
    }
  };
  for (; i < h.lines.size();) {
    const std::string& line = h.lines[i];
    if (line.rfind("comment ", 0) == 0) {
      cloud.comments.push_back(line.substr(8));
      ++i;
    } else if (n_vertices < 0 && (n_vertices = elementCount(line, "vertex")) >= 0) {
      ++i;
      expectProperties(vertex_props);
    } else if (n_vertices >= 0 && n_edges < 0 && (n_edges = elementCount(line, "edge")) >= 0) {
      ++i;
      expectProperties(edge_props);
      cloud.has_edge_element = true;
    } else if (line == "end_header") {
      ++i;
    } else {
      throw InputError(file, static_cast<int>(i) + 1,
                       "unexpected header line '" + line + "' (expected comments, element vertex, element edge)");
    }
  }
  if (n_vertices < 0) throw InputError(file, 0, "no 'element vertex' in the header");
  if (n_edges < 0) n_edges = 0;
  cloud.vertices.resize(static_cast<std::size_t>(n_vertices));
  cloud.edges.resize(static_cast<std::size_t>(n_edges));
  const int body_line = static_cast<int>(h.lines.size()) + 1;
  if (binary) {
    const std::size_t expected = static_cast<std::size_t>(n_vertices) * 15 + static_cast<std::size_t>(n_edges) * 8;
    if (bytes.size() - h.body_offset != expected)
      throw InputError(file, 0,
                       "body has " + std::to_string(bytes.size() - h.body_offset) + " bytes, expected " +
                           std::to_string(expected) + " for the declared elements");
    const char* p = bytes.data() + h.body_offset;
    for (auto& v : cloud.vertices) {
      std::memcpy(&v.x, p, 4), std::memcpy(&v.y, p + 4, 4), std::memcpy(&v.z, p + 8, 4);
      v.red = static_cast<std::uint8_t>(p[12]), v.green = static_cast<std::uint8_t>(p[13]),
      v.blue = static_cast<std::uint8_t>(p[14]);
      p += 15;
    }
    for (auto& e : cloud.edges) {
      std::memcpy(&e.vertex1, p, 4), std::memcpy(&e.vertex2, p + 4, 4);
      p += 8;
    }
  } else {
    std::istringstream body(bytes.substr(h.body_offset));
    int line_no = body_line;
    std::string line;
    auto next = [&]() -> std::istringstream {
      if (!std::getline(body, line)) throw InputError(file, line_no, "body ends before the declared elements");
      return std::istringstream(line);
    };
    for (auto& v : cloud.vertices) {
      auto s = next();
      int r = -1, g = -1, b = -1;
      if (!(s >> v.x >> v.y >> v.z >> r >> g >> b) || r < 0 || r > 255 || g < 0 || g > 255 || b < 0 || b > 255)
        throw InputError(file, line_no, "expected 'x y z red green blue' (colours 0-255)");
      v.red = static_cast<std::uint8_t>(r), v.green = static_cast<std::uint8_t>(g),
      v.blue = static_cast<std::uint8_t>(b);
      ++line_no;
    }
    for (auto& e : cloud.edges) {
      auto s = next();
      if (!(s >> e.vertex1 >> e.vertex2)) throw InputError(file, line_no, "expected 'vertex1 vertex2'");
      ++line_no;
    }
    while (std::getline(body, line))
      if (line.find_first_not_of(" \t\r") != std::string::npos)
        throw InputError(file, line_no, "data after the declared elements");
  }
  for (std::size_t k = 0; k < cloud.edges.size(); ++k) {
    const auto& e = cloud.edges[k];
    if (e.vertex1 < 0 || e.vertex2 < 0 || e.vertex1 >= n_vertices || e.vertex2 >= n_vertices)
      throw InputError(file, 0, "edge " + std::to_string(k) + " names a vertex that does not exist");
  }
  return cloud;
}

long long plyCommentValue(const PlyCloud& cloud, const std::string& key) {
  for (const auto& c : cloud.comments) {
    std::istringstream s(c);
    std::string k;
    long long v;
    if (s >> k && k == key && s >> v) return v;
  }
  return -1;
}

}  // namespace ilslam::cli
