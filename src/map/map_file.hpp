#pragma once
// Map files: the whole map (every keyframe, culled ones too, map points, map lines, covisibility weights, the
// spanning tree, the id counters) in a versioned little-endian binary format, so that a later run can localise in
// it or go on mapping into it. Layout and rules in docs/slam.md "Map files".
//
// The header names what the map only fits: the camera (size, intrinsics, distortion), the virtual baseline bf, the
// ORB pyramid (levels, scale factor) and the vocabulary (word count and a fingerprint of its weights). A map made
// with another of them is refused with an InputError, as is a truncated, corrupt (FNV-1a checksum over the file)
// or wrong-version file: the loader reads through a bounds-checked reader, so no count in the file can make it
// allocate more than the file's own size, and every id a record names must be in the file.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "ilslam/types.hpp"
#include "loop/bow_vector.hpp"
#include "map/map.hpp"

namespace ilslam {

constexpr std::uint32_t kMapFileVersion = 1;

// Writes `map` (its state now: call it while nothing changes the map, e.g. after the system's shutdown) to `file`
// through FILE.tmp and a rename. Throws std::runtime_error naming the file when it cannot be written.
MapFileInfo saveMapFile(const std::filesystem::path& file, const Map& map, const MapFileHeader& header);

// Computes a keyframe's bag of words and direct index from its descriptors (a map made without a vocabulary
// loaded by a system with one).
using BowTransform = std::function<void(const cv::Mat& descriptors, BowVector& bow, FeatureVector& features)>;

// Reads `file` into `map`, which must be empty (std::logic_error otherwise): keyframes (culled ones stay in
// allKeyFrames() only), points, lines, their links, covisibility, spanning tree and id counters; every point's
// descriptor, normal and distance range are recomputed. Keyframes take `sensor` (it must outlive them). The header
// must match `expected` (camera, bf, pyramid, vocabulary); a map made without a vocabulary gets its bags of words
// from `transform` when given. Throws InputError ("FILE: what was expected") for anything wrong; `map` is left
// empty then.
MapFileInfo loadMapFile(const std::filesystem::path& file, Map& map, const SensorModel* sensor,
                        const MapFileHeader& expected, const BowTransform& transform = {});

// For tests and the fuzzer: rewrites the size field and the checksum of a map file's bytes, so that a modified file
// passes the integrity check and its content reaches the parser's own checks. Bytes shorter than the header are
// left as they are.
void resealMapFileBytes(std::vector<std::uint8_t>& bytes);

}  // namespace ilslam
