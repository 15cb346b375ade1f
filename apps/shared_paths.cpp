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
    const fs::path candidate = exe.parent_path().parent_path().parent_path() / shipped;  // build/bin/ilslam
    if (fs::is_regular_file(candidate, ec)) return candidate;
    const fs::path installed = exe.parent_path().parent_path() / "share" / "ilslam" / shipped.filename();  // P/bin
    if (fs::is_regular_file(installed, ec)) return installed;
  }
  return shipped;
}

}  // namespace ilslam::cli
