#include "shared_paths.hpp"

#include <cstdlib>

namespace ilslam::cli {

std::filesystem::path defaultSharedDir() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("ILSLAM_SHARED_DIR")) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path candidate = exe.parent_path().parent_path().parent_path().parent_path() / "shared";
    if (fs::is_directory(candidate, ec)) return candidate;
  }
  return fs::path("shared");
}

std::filesystem::path defaultVocabularyFile() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("ILSLAM_VOCABULARY")) return env;
  const fs::path shipped = fs::path("vocab") / "ilslam_orb_vocab.bin";
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path candidate = exe.parent_path().parent_path().parent_path() / shipped;
    if (fs::is_regular_file(candidate, ec)) return candidate;
  }
  return shipped;
}

}  // namespace ilslam::cli
