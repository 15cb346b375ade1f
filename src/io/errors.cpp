#include "io/errors.hpp"

#include <spdlog/spdlog.h>

namespace ilslam {

std::string locate(const std::filesystem::path& file, int line, const std::string& message) {
  if (line > 0) return file.string() + ":" + std::to_string(line) + ": " + message;
  return file.string() + ": " + message;
}

InputError::InputError(const std::filesystem::path& file, int line, const std::string& what)
    : std::runtime_error(locate(file, line, what)), file_(file), line_(line) {}

void Warnings::add(const std::filesystem::path& file, int line, const std::string& message) {
  messages_.push_back(locate(file, line, message));
  spdlog::warn("{}", messages_.back());
}

bool Warnings::contains(const std::string& text) const {
  for (const auto& m : messages_)
    if (m.find(text) != std::string::npos) return true;
  return false;
}

}  // namespace ilslam
