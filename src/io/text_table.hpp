#pragma once
// The text layout shared by every TUM file (rgb.txt, depth.txt, associations, trajectories, detections):
// one record a line, '#' starts a comment line, fields separated by any run of spaces, tabs or commas
// (exactly the splitting of the TUM tools' read_file_list), Windows line ends tolerated.
#include <filesystem>
#include <string>
#include <vector>

namespace ilslam {

struct TextRow {
  int line = 0;                     // 1-based line number in the file
  std::vector<std::string> fields;  // never empty
};

// Reads all non-comment, non-blank rows. Throws InputError when the file cannot be opened.
std::vector<TextRow> readTextTable(const std::filesystem::path& file);

// Parses a whole field as a finite or non-finite double; throws InputError naming file, line and field otherwise.
double parseNumber(const std::filesystem::path& file, int line, const std::string& field, const char* what);

}  // namespace ilslam
