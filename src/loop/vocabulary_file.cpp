// The binary vocabulary file (layout in docs/vocabulary.md): little-endian fields written byte by byte, so the same
// vocabulary gives the same file on every machine, and a FNV-1a checksum over everything before it.
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string>

#include "io/atomic_file.hpp"
#include "io/binary_io.hpp"
#include "io/errors.hpp"
#include "loop/vocabulary.hpp"

namespace ilslam {
namespace {

constexpr char kMagic[8] = {'I', 'L', 'S', 'L', 'A', 'M', 'V', 'B'};
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kHeaderBytes = 8 + 4 * 4 + 8 * 2 + 4 * 2;
constexpr std::size_t kNodeBytes = 4 + 32, kWeightBytes = 8, kChecksumBytes = 8;

}  // namespace

void Vocabulary::save(const std::filesystem::path& file) const {
  BinaryWriter w;
  w.bytes(kMagic, sizeof kMagic);
  w.u32(kVersion);
  w.u32(static_cast<std::uint32_t>(branching_));
  w.u32(static_cast<std::uint32_t>(levels_));
  w.u32(32);  // descriptor bytes
  w.u64(training_images_);
  w.u64(training_descriptors_);
  w.u32(static_cast<std::uint32_t>(parents_.size()));
  w.u32(static_cast<std::uint32_t>(word_weights_.size()));
  for (std::size_t i = 0; i < parents_.size(); ++i) {
    w.u32(parents_[i]);
    w.bytes(centres_[i].data(), 32);
  }
  for (double weight : word_weights_) w.f64(weight);
  w.u64(fnv1a64(w.out.data(), w.out.size()));
  writeFileAtomically(file, w.out);
}

Vocabulary Vocabulary::load(const std::filesystem::path& file) {
  const std::vector<std::uint8_t> b = readFileBytes(file, "vocabulary file");
  if (b.size() < sizeof kMagic || std::memcmp(b.data(), kMagic, sizeof kMagic) != 0)
    throw InputError(file, 0,
                     "not an ilslam vocabulary (wrong magic bytes; ORB-SLAM's ORBvoc.txt does not fit our descriptors, "
                     "see docs/vocabulary.md)");
  if (b.size() < kHeaderBytes) throw InputError(file, 0, "truncated: the header is incomplete");
  BoundedReader r(file, b, b.size());
  char magic[8];
  r.bytes(magic, 8);
  const std::uint32_t version = r.u32();
  if (version != kVersion)
    throw InputError(file, 0,
                     "vocabulary format version " + std::to_string(version) + ", this build reads version " +
                         std::to_string(kVersion));
  Vocabulary v;
  const std::uint32_t k = r.u32(), levels = r.u32(), descriptor_bytes = r.u32();
  v.training_images_ = r.u64();
  v.training_descriptors_ = r.u64();
  const std::uint32_t nodes = r.u32(), words = r.u32();
  if (k < 2 || k > 64 || levels < 1 || levels > 12 || descriptor_bytes != 32 || nodes == 0 || words >= nodes)
    throw InputError(file, 0,
                     "corrupt header (k " + std::to_string(k) + ", L " + std::to_string(levels) + ", " +
                         std::to_string(nodes) + " nodes, " + std::to_string(words) + " words)");
  const std::uint64_t expected =
      kHeaderBytes + std::uint64_t{nodes} * kNodeBytes + std::uint64_t{words} * kWeightBytes + kChecksumBytes;
  if (b.size() < expected)
    throw InputError(
        file, 0, "truncated: " + std::to_string(b.size()) + " bytes, the header promises " + std::to_string(expected));
  if (b.size() > expected)
    throw InputError(file, 0, std::to_string(b.size() - expected) + " unexpected bytes after the data");
  std::uint64_t stored = 0;
  for (int i = 0; i < 8; ++i) stored |= static_cast<std::uint64_t>(b[expected - 8 + i]) << (8 * i);
  if (stored != fnv1a64(b.data(), expected - kChecksumBytes))
    throw InputError(file, 0, "checksum mismatch: the file is corrupt");
  v.branching_ = static_cast<int>(k);
  v.levels_ = static_cast<int>(levels);
  v.parents_.resize(nodes);
  v.centres_.resize(nodes);
  for (std::uint32_t i = 0; i < nodes; ++i) {
    v.parents_[i] = r.u32();
    r.bytes(v.centres_[i].data(), 32);
  }
  v.word_weights_.resize(words);
  for (double& weight : v.word_weights_) {
    weight = r.f64();
    if (!std::isfinite(weight) || weight < 0) throw InputError(file, 0, "corrupt: a word weight is not >= 0");
  }
  try {
    v.index();
  } catch (const std::runtime_error& e) {
    throw InputError(file, 0, std::string("corrupt tree: ") + e.what());
  }
  if (v.word_nodes_.size() != words)
    throw InputError(file, 0,
                     "corrupt: the tree has " + std::to_string(v.word_nodes_.size()) + " words, the header " +
                         std::to_string(words));
  return v;
}

}  // namespace ilslam
