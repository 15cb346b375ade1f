#pragma once
// Named methods: sets of settings that make one method of the literature or of ours (`ilslam run --preset`,
// `ilslam bench`). The camera is left alone, so that a preset works with any dataset.
#include <string>
#include <vector>

#include "ilslam/system.hpp"

namespace ilslam {

// "default" (ilslam's own choices: the settings as given, unchanged) and "paper" (IL-SLAM exactly as the paper writes
// it; docs/paper-method.md lists each difference and why the default differs).
const std::vector<std::string>& methodPresetNames();
// Sets the preset's settings on `s` (camera, vocabulary and output switches untouched). Throws
// std::invalid_argument naming the known presets for any other name.
void applyMethodPreset(SystemSettings& s, const std::string& name);

}  // namespace ilslam
