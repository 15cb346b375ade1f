#pragma once
// Errors about bad input name the file, the line (when there is one) and what was expected.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace ilslam {

class InputError : public std::runtime_error {
 public:
  // line 0 means "the file as a whole".
  InputError(const std::filesystem::path& file, int line, const std::string& what);
  const std::filesystem::path& file() const { return file_; }
  int line() const { return line_; }

 private:
  std::filesystem::path file_;
  int line_;
};

// "file:line: message" (or "file: message" for line 0): the one format of every error and warning about input.
std::string locate(const std::filesystem::path& file, int line, const std::string& message);

// Warnings collected while reading, also sent to the log as they happen, so a caller can show or test them.
class Warnings {
 public:
  void add(const std::filesystem::path& file, int line, const std::string& message);
  const std::vector<std::string>& all() const { return messages_; }
  bool empty() const { return messages_.empty(); }
  // True when some warning contains the text (for tests and callers that react to a kind of problem).
  bool contains(const std::string& text) const;

 private:
  std::vector<std::string> messages_;
};

}  // namespace ilslam
