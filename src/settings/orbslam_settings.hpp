#pragma once
// Inside settings/: the flat keys of ORB-SLAM2/3 settings files (Camera.fx, ORBextractor.nFeatures, ThDepth, ...),
// mapped onto our settings with ORB-SLAM's own formulas; the rest are reported as ignored.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <vector>

#include "ilslam/system.hpp"
#include "io/errors.hpp"

namespace ilslam::settings {

// A top-level key of the ORB-SLAM layout rather than ours: dotted (Camera.fx, Viewer.KeyFrameSize) or one of
// ORB-SLAM's undotted keys (ThDepth, DepthMapFactor).
bool isOrbSlamStyleKey(const std::string& key);

// Applies the ORB-SLAM keys of `root` (a map) among `keys` to `s`, and warns once, listing the keys it ignored.
// Throws InputError naming the file, line and key for a malformed value. Returns whether the file gave the camera
// intrinsics (Camera.fx, fy, cx, cy or Camera1.*).
bool applyOrbSlamKeys(const YAML::Node& root, const std::vector<std::string>& keys, const std::filesystem::path& file,
                      SystemSettings& s, Warnings& warnings);

}  // namespace ilslam::settings
