#pragma once
// A sim sequence rendered once per test program (first use) into a temporary folder, for tests that need images.
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "helpers/temp_dir.hpp"
#include "sim/sequence.hpp"

namespace ilslam::test {

inline const std::filesystem::path& renderedSequence(const std::string& preset, double seconds) {
  static std::map<std::pair<std::string, double>, std::unique_ptr<TempDir>> rendered;
  auto& dir = rendered[{preset, seconds}];
  if (!dir) {
    dir = std::make_unique<TempDir>();
    sim::SimOptions o;
    sim::applyPreset(preset, o);
    o.seconds = seconds;
    sim::renderSequence(o, dir->path());
  }
  return dir->path();
}

}  // namespace ilslam::test
