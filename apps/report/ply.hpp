#pragma once
// PLY files of coloured points with optional edges, as MeshLab, Open3D and CloudCompare read them:
// `element vertex N` with `float x, y, z, uchar red, green, blue`, then optionally `element edge M` with
// `int vertex1, vertex2`. Written in binary little-endian; the reader also takes ASCII, and is strict: any other
// header, property or type, a short or long body, or an edge to a vertex that does not exist is an error.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace ilslam::cli {

struct PlyVertex {
  float x = 0, y = 0, z = 0;
  std::uint8_t red = 0, green = 0, blue = 0;
};
struct PlyEdge {
  std::int32_t vertex1 = 0, vertex2 = 0;
};
struct PlyCloud {
  std::vector<std::string> comments;  // one header `comment` line each (no line breaks)
  std::vector<PlyVertex> vertices;
  std::vector<PlyEdge> edges;
  bool has_edge_element = false;  // read: the header declared `element edge` (possibly with 0 edges)
};

// Throws std::runtime_error when the file cannot be written (through a temporary file renamed at the end).
// with_edges: declare the edge element even when there are no edges (a map without lines still has the element).
void writePly(const std::filesystem::path& file, const PlyCloud& cloud, bool with_edges);
// Throws InputError ("FILE:LINE: what was expected").
PlyCloud readPly(const std::filesystem::path& file);

// The value of a `comment KEY VALUE` line, or -1 when there is none (how our files record their counts).
long long plyCommentValue(const PlyCloud& cloud, const std::string& key);

}  // namespace ilslam::cli
