#include "helpers/temp_dir.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <stdexcept>

namespace ilslam::test {

TempDir::TempDir() {
  std::random_device rd;
  const auto base = std::filesystem::temp_directory_path();
  for (int attempt = 0; attempt < 100; ++attempt) {
    auto candidate = base / ("ilslam_test_" + std::to_string(rd()));
    if (std::filesystem::create_directory(candidate)) {
      path_ = candidate;
      return;
    }
  }
  throw std::runtime_error("cannot create a temporary folder");
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::filesystem::path TempDir::write(const std::string& relative, const std::string& text) const {
  const auto p = path_ / relative;
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

std::filesystem::path sharedDir() {
  if (const char* env = std::getenv("ILSLAM_SHARED_DIR")) return env;
  std::filesystem::path p = ILSLAM_SHARED_DIR;
  std::error_code ec;
  return std::filesystem::is_directory(p, ec) ? p : std::filesystem::path();
}

std::filesystem::path sharedModel(const std::string& name) {
  const std::filesystem::path shared = sharedDir();
  if (shared.empty()) return {};
  std::error_code ec;
  const std::filesystem::path p = shared / "models" / name;
  return std::filesystem::is_regular_file(p, ec) ? p : std::filesystem::path();
}

int runCommand(const std::string& command, std::string& output, bool merge_stderr) {
  output.clear();
  const std::string cmd = command + (merge_stderr ? " 2>&1" : " 2>/dev/null");
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return -1;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) output.append(buf.data(), n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::size_t expectSameFiles(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::size_t files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const auto rel = std::filesystem::relative(e.path(), a);
    if (!std::filesystem::exists(b / rel)) {
      ADD_FAILURE() << rel << " missing in " << b;
      continue;
    }
    EXPECT_EQ(readFile(e.path()), readFile(b / rel)) << rel;
    ++files;
  }
  return files;
}

}  // namespace ilslam::test
