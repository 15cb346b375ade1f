#pragma once
// Test helpers: a temporary folder removed at the end of a test, file writing, and the shared data folder.
#include <filesystem>
#include <string>

namespace ilslam::test {

class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  // Writes text to a file below the folder (creating sub-folders) and returns its path.
  std::filesystem::path write(const std::string& relative, const std::string& text) const;

 private:
  std::filesystem::path path_;
};

// ../shared (or $ILSLAM_SHARED_DIR); empty when it is not there.
std::filesystem::path sharedDir();
// A detector model of ../shared/models by file name; empty when it is not there.
std::filesystem::path sharedModel(const std::string& name);

// The whole content of a file (empty when it cannot be read).
std::string readFile(const std::filesystem::path& p);
// Expects every file below `a` to exist below `b` with the same bytes; returns how many files were compared.
std::size_t expectSameFiles(const std::filesystem::path& a, const std::filesystem::path& b);

// Runs a shell command, returns its exit status and fills `output` with stdout (stderr when merge_stderr).
int runCommand(const std::string& command, std::string& output, bool merge_stderr = false);

}  // namespace ilslam::test
