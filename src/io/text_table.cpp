#include "io/text_table.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "io/errors.hpp"

namespace ilslam {

std::vector<TextRow> readTextTable(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw InputError(file, 0, "file not found");
  if (std::filesystem::is_directory(file, ec)) throw InputError(file, 0, "expected a file, found a folder");
  std::ifstream in(file);
  if (!in) throw InputError(file, 0, "cannot open file for reading");

  std::vector<TextRow> rows;
  std::string text;
  int number = 0;
  while (std::getline(in, text)) {
    ++number;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (text.empty() || text[0] == '#') continue;
    TextRow row;
    row.line = number;
    std::string field;
    for (char c : text) {
      if (c == ' ' || c == '\t' || c == ',') {
        if (!field.empty()) row.fields.push_back(std::move(field));
        field.clear();
      } else {
        field.push_back(c);
      }
    }
    if (!field.empty()) row.fields.push_back(std::move(field));
    if (!row.fields.empty()) rows.push_back(std::move(row));
  }
  return rows;
}

double parseNumber(const std::filesystem::path& file, int line, const std::string& field, const char* what) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(field.c_str(), &end);
  if (end == field.c_str() || *end != '\0')
    throw InputError(file, line, std::string("expected a number for ") + what + ", found '" + field + "'");
  if (errno == ERANGE && std::abs(v) > 1.0)
    throw InputError(file, line, std::string("number out of range for ") + what + ": '" + field + "'");
  return v;
}

}  // namespace ilslam
