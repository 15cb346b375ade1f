#include "core/logging.hpp"

#include <spdlog/spdlog.h>

#include <stdexcept>

namespace ilslam {

void setLogLevel(const std::string& level) {
  const auto parsed = spdlog::level::from_str(level);
  if (parsed == spdlog::level::off && level != "off")
    throw std::invalid_argument("unknown log level '" + level + "' (expected trace, debug, info, warn, error or off)");
  spdlog::set_level(parsed);
}

}  // namespace ilslam
