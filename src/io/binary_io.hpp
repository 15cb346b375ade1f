#pragma once
// Little-endian binary fields, written byte by byte (the same data gives the same bytes on every machine) and read
// back through a bounds-checked reader: every read is checked against the bytes left, every count against what they
// can hold (so no count in a file can make a reader allocate more than the file's size), and every failure is an
// InputError naming the file and the byte offset. Used by the map file (src/map/map_file) and the vocabulary.
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/errors.hpp"

namespace ilslam {

// FNV-1a (64 bit): the checksum of the map and vocabulary files; also fingerprints vocabularies.
inline std::uint64_t fnv1a64(const void* data, std::size_t n, std::uint64_t h = 0xcbf29ce484222325ull) {
  const auto* b = static_cast<const std::uint8_t*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 0x100000001b3ull;
  return h;
}

// The whole file; `noun` names what it should be in the errors ("map file": "cannot open the map file").
inline std::vector<std::uint8_t> readFileBytes(const std::filesystem::path& file, const std::string& noun) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) throw InputError(file, 0, "is a folder, expected a " + noun);
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(file, 0, "cannot open the " + noun);
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(file, 0, "cannot read the " + noun);
  std::vector<std::uint8_t> b(static_cast<std::size_t>(size));
  in.seekg(0);
  if (size > 0 && !in.read(reinterpret_cast<char*>(b.data()), size))
    throw InputError(file, 0, "cannot read the " + noun);
  return b;
}

class BinaryWriter {
 public:
  void bytes(const void* p, std::size_t n) { out.append(static_cast<const char*>(p), n); }
  void u8(std::uint8_t v) { out.push_back(static_cast<char>(v)); }
  void u32(std::uint32_t v) {
    for (int k = 0; k < 4; ++k) out.push_back(static_cast<char>(v >> (8 * k)));
  }
  void u64(std::uint64_t v) {
    for (int k = 0; k < 8; ++k) out.push_back(static_cast<char>(v >> (8 * k)));
  }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void count(std::size_t n) {
    if (n > std::numeric_limits<std::uint32_t>::max()) throw std::runtime_error("binary file: a count exceeds 2^32");
    u32(static_cast<std::uint32_t>(n));
  }
  void pose(const Eigen::Isometry3d& T) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) f64(T.linear()(r, c));
    for (int r = 0; r < 3; ++r) f64(T.translation()[r]);
  }
  void vec3(const Eigen::Vector3d& v) {
    for (int r = 0; r < 3; ++r) f64(v[r]);
  }
  std::string out;
};

// Reads fields from [0, end) of a buffer; running past `end` or any failed check throws an InputError that names the
// file, the byte offset and the record being read (setContext).
class BoundedReader {
 public:
  BoundedReader(const std::filesystem::path& file, const std::vector<std::uint8_t>& b, std::size_t end)
      : file_(file), b_(b), end_(end) {}
  std::size_t pos() const { return pos_; }
  std::size_t left() const { return end_ - pos_; }
  void skip(std::size_t n) {
    need(n);
    pos_ += n;
  }
  std::uint8_t u8() {
    need(1);
    return b_[pos_++];
  }
  std::uint32_t u32() {
    need(4);
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= static_cast<std::uint32_t>(b_[pos_++]) << (8 * k);
    return v;
  }
  std::uint64_t u64() {
    need(8);
    std::uint64_t v = 0;
    for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(b_[pos_++]) << (8 * k);
    return v;
  }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  float f32() { return finite(std::bit_cast<float>(u32())); }
  // An image coordinate: finite and within a generous margin of any image (grids turn it into a cell index).
  float pixel() {
    const float v = f32();
    if (std::abs(v) > 1e5f) fail(fmt::format("image coordinate {} is far outside any image", v));
    return v;
  }
  double f64() { return finite(std::bit_cast<double>(u64())); }
  bool flag() {
    const std::uint8_t v = u8();
    if (v > 1) fail(fmt::format("a flag is {}, expected 0 or 1", v));
    return v == 1;
  }
  void bytes(void* p, std::size_t n) {
    need(n);
    std::memcpy(p, b_.data() + pos_, n);
    pos_ += n;
  }
  // A count of items of at least `min_bytes` each: never more than the bytes left can hold.
  std::size_t count(const char* what, std::size_t min_bytes) {
    const std::uint32_t n = u32();
    if (std::uint64_t{n} * min_bytes > left())
      fail(fmt::format("{} {} would need at least {} bytes, {} are left", n, what, std::uint64_t{n} * min_bytes,
                       left()));
    return n;
  }
  Eigen::Isometry3d pose() {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) T.linear()(r, c) = f64();
    for (int r = 0; r < 3; ++r) T.translation()[r] = f64();
    const Eigen::Matrix3d R = T.linear();
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0)
      fail("a pose's rotation is not a rotation matrix");
    return T;
  }
  Eigen::Vector3d vec3() {
    Eigen::Vector3d v;
    for (int r = 0; r < 3; ++r) v[r] = f64();
    return v;
  }
  void setKind(std::string k) { kind_ = std::move(k); }  // "map file": the messages say what was read
  void setContext(std::string c) { context_ = std::move(c); }
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(file_, 0, fmt::format("corrupt {} at byte {}{}: {}", kind_, pos_, context_, what));
  }

 private:
  void need(std::size_t n) const {
    if (left() < n) fail(fmt::format("the record needs {} more bytes, {} are left", n, left()));
  }
  template <typename T>
  T finite(T v) const {
    if (!std::isfinite(v)) fail("a number is not finite");
    return v;
  }
  const std::filesystem::path& file_;
  const std::vector<std::uint8_t>& b_;
  std::size_t end_, pos_ = 0;
  std::string kind_ = "file", context_;
};

}  // namespace ilslam
