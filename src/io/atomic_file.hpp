#pragma once
// Output files that are never seen half-written: the text goes to a temporary file next to the target, which is
// flushed and then renamed over it (rename is atomic within a file system). An interrupted or failed write leaves
// the previous file, or none, never a truncated one.
#include <filesystem>
#include <string>

namespace ilslam {

// Writes `text` to `file` through `file.tmp` + rename; creates the parent folder. Throws std::runtime_error
// naming the file when it cannot be written (the temporary file is removed then).
void writeFileAtomically(const std::filesystem::path& file, const std::string& text);

}  // namespace ilslam
