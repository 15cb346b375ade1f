#pragma once
// Self-contained SVG figures of an evaluation, the pictures a user would otherwise make with evo:
// ATE: top view (x-y) of ground truth and aligned estimate with the error of each pair drawn, and error over time;
// RPE: translational and rotational error over time.
#include <filesystem>
#include <string>

#include "eval/ate.hpp"
#include "eval/rpe.hpp"

namespace ilslam {

// Throws std::runtime_error when the file cannot be written.
void writeAtePlotSvg(const std::filesystem::path& file, const AteResult& ate, const std::string& title);
void writeRpePlotSvg(const std::filesystem::path& file, const RpeResult& rpe, const std::string& title);

}  // namespace ilslam
