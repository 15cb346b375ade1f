#pragma once
// Public API of the ilslam library. The SLAM system (ilslam::System) and its settings are added here as they land;
// until then the library's modules are used through their own headers (src/io, src/eval).
namespace ilslam {
inline constexpr const char* kVersion = ILSLAM_VERSION;
}  // namespace ilslam
