#include "io/text_table.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "io/errors.hpp"

namespace ilslam {
namespace {

// std::getline, but stops storing after `limit` + 1 characters (the caller reports the line as too long), so that
// a file without line ends cannot take all memory.
bool readLine(std::istream& in, std::string& line, std::size_t limit) {
  line.clear();
  std::streambuf* buf = in.rdbuf();
  bool any = false;
  for (;;) {
    const int c = buf->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      in.setstate(std::ios::eofbit);
      return any;
    }
    any = true;
    if (c == '\n') return true;
    line.push_back(static_cast<char>(c));
    if (line.size() > limit) return true;
  }
}

}  // namespace

std::vector<TextRow> readTextTable(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw InputError(file, 0, "file not found");
  if (std::filesystem::is_directory(file, ec)) throw InputError(file, 0, "expected a file, found a folder");
  // A device or pipe (/dev/zero, /dev/urandom) may never end: only regular files are lists.
  if (!std::filesystem::is_regular_file(file, ec)) throw InputError(file, 0, "expected a regular file");
  std::ifstream in(file);
  if (!in) throw InputError(file, 0, "cannot open file for reading");

  std::vector<TextRow> rows;
  std::string text;
  int number = 0;
  // No TUM line comes near this; a longer one is a binary file given by mistake (and would otherwise be read whole).
  constexpr std::size_t kMaxLine = 64 * 1024;
  while (readLine(in, text, kMaxLine)) {
    ++number;
    if (text.size() > kMaxLine)
      throw InputError(file, number,
                       "line is longer than " + std::to_string(kMaxLine) + " characters (not a text list?)");
    if (text.find('\0') != std::string::npos)
      throw InputError(file, number, "line contains a NUL byte (not a text list?)");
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
