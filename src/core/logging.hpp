#pragma once
// Logging goes through spdlog; this sets the level once from a name, so every program parses it the same way.
#include <string>

namespace ilslam {

// "trace", "debug", "info", "warn", "error", "off"; throws std::invalid_argument on any other name.
void setLogLevel(const std::string& level);

}  // namespace ilslam
