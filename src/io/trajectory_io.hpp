#pragma once
// TUM trajectory files: "timestamp tx ty tz qx qy qz qw" a line, '#' comments.
#include <filesystem>
#include <string>

#include "ilslam/pose.hpp"
#include "io/errors.hpp"

namespace ilslam {

// Reads a trajectory as the TUM tools do (a dictionary keyed by stamp: a repeated stamp keeps its last line) and
// returns it sorted by time. Checked: every line has a stamp and 7 numbers (else InputError with the line);
// lines with NaN or an all-zero quaternion are skipped, a quaternion far from unit norm is normalised, repeated
// and non-increasing stamps are reported; all of these are warnings.
Trajectory readTrajectory(const std::filesystem::path& file, Warnings* warnings = nullptr);

// Writes the trajectory (stamps with 6 decimals, values with 9), through a temporary file renamed at the end, so
// an existing file is never left half-written. Each line of `comment` is written as a '#' line first.
// Throws std::runtime_error when the file cannot be written.
void writeTrajectory(const std::filesystem::path& file, const Trajectory& trajectory, const std::string& comment = "");

}  // namespace ilslam
