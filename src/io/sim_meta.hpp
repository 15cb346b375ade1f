#pragma once
// The camera (and the kidnap gaps) that `ilslam sim` recorded in a sequence's meta.json (`settings.camera`: name,
// width, height, fx, fy, cx, cy, depth_factor), so that `ilslam run --camera auto` uses the intrinsics the sequence was
// rendered with.
#include <filesystem>
#include <optional>
#include <utility>
#include <vector>

#include "ilslam/camera.hpp"

namespace ilslam {

// nullopt when the file has no `settings.camera` map (e.g. another tool's meta.json). Throws InputError naming
// the file (and the line, for a parse error) when it is not JSON, a value has the wrong type or the camera is
// invalid (not positive, not finite, width beyond int).
std::optional<PinholeCamera> readSimMetaCamera(const std::filesystem::path& meta);

// The gaps `ilslam sim --kidnap` cut (`kidnaps[].start_s`, `duration_s`: seconds since the first frame); empty when
// the file lists none. Same errors as readSimMetaCamera.
std::vector<std::pair<double, double>> readSimMetaKidnaps(const std::filesystem::path& meta);

}  // namespace ilslam
