#pragma once
// Where the project's shared data (detector models, person photos) is found by default: $ILSLAM_SHARED_DIR, else
// ../shared beside the source tree the program was built in (build/bin/ilslam -> ../../../shared), else ./shared.
#include <filesystem>

namespace ilslam::cli {
std::filesystem::path defaultSharedDir();
// The shipped bag-of-words vocabulary: $ILSLAM_VOCABULARY, else vocab/ilslam_orb_vocab.bin of the source tree the
// program was built in (build/bin/ilslam -> ../../vocab), else ./vocab/ilslam_orb_vocab.bin (it may not exist).
std::filesystem::path defaultVocabularyFile();
}  // namespace ilslam::cli
