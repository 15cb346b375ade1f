#pragma once
// Inside settings/: one declared setting with its YAML reading and writing, and the builders the table uses for
// each kind of value (integer, real, bool, text, one of a few words, list of class names). Reading checks the type,
// finiteness, integer overflow and the range, and throws ValueError ("expected ..., got ..."); the caller adds the
// file, line and key.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "settings/settings_schema.hpp"

namespace ilslam::settings {

// A value that does not fit its setting; what() is "expected ..., got ...".
class ValueError : public std::invalid_argument {
 public:
  // mark: where the offending part is, when it is not the setting's value node itself (an item of a list).
  explicit ValueError(const std::string& what, const YAML::Mark& mark = YAML::Mark::null_mark())
      : std::invalid_argument(what), mark_(mark) {}
  const YAML::Mark& mark() const { return mark_; }

 private:
  YAML::Mark mark_;
};

struct Setting {
  SettingInfo info;
  std::function<void(const YAML::Node& value, SystemSettings& s)> read;  // throws ValueError
  std::function<void(YAML::Emitter& out, const SystemSettings& s)> write;
};

// The declared settings (settings_table.cpp).
const std::vector<Setting>& table();
const Setting* findSetting(const std::string& section, const std::string& key);

// How a node looks in an error message: 'text', a map, a list, nothing.
std::string describe(const YAML::Node& n);
// Strict scalar parsing: the whole scalar must be the value. Integers may be written as integral reals (640.0).
long long parseInteger(const YAML::Node& n, long long lo, long long hi);  // throws ValueError naming [lo, hi]
// A finite number; the error says "expected <expected>, got ...".
double parseReal(const YAML::Node& n, const std::string& expected);
bool parseBool(const YAML::Node& n);                        // true/false/yes/no/on/off
std::string parseText(const YAML::Node& n);                 // a scalar (null: empty)
std::set<std::string> parseClassList(const YAML::Node& n);  // a list of COCO class names
// Shortest text that reads back to the same double ("0.1", "1e-05").
std::string realText(double v);
std::string realText(float v);  // shortest as a float: 0.45f is "0.45", not 0.449999988

// Bounds of a real setting; open ends exclude the bound.
struct RealRange {
  double lo, hi;
  bool lo_open = false, hi_open = false;
  bool contains(double v) const { return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi); }
  std::string text() const;
};
inline RealRange closed(double lo, double hi) { return {lo, hi, false, false}; }
inline RealRange aboveZero(double hi) { return {0, hi, true, false}; }  // (0, hi]

// Field access: ILSLAM_FIELD(orb.features) gives the member's name and an accessor usable on const and non-const
// SystemSettings, so the name in the table cannot drift from the field it sets.
#define ILSLAM_FIELD(path) \
#path, [](auto& s) -> auto& { return s.path; }

template <class Access>
using FieldType = std::remove_cvref_t<decltype(std::declval<Access>()(std::declval<SystemSettings&>()))>;

inline SettingInfo makeInfo(std::string section, std::string key, std::string member, std::string type,
                            std::string range, std::string unit, std::string description) {
  SettingInfo i;
  i.section = std::move(section), i.key = std::move(key), i.member = std::move(member), i.type = std::move(type);
  i.range = std::move(range), i.unit = std::move(unit), i.description = std::move(description);
  return i;
}

// An integer in [lo, hi]; `valid` (optional) narrows it further, described by range_text.
template <class Access>
Setting integer(std::string section, std::string key, std::string member, Access access, long long lo, long long hi,
                std::string unit, std::string description, std::function<bool(long long)> valid = {},
                std::string range_text = {}) {
  using T = FieldType<Access>;
  static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>);
  if (range_text.empty()) range_text = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  Setting s;
  s.info = makeInfo(std::move(section), std::move(key), std::move(member), "integer", range_text, std::move(unit),
                    std::move(description));
  s.read = [=](const YAML::Node& n, SystemSettings& st) {
    const long long v = parseInteger(n, lo, hi);
    if (valid && !valid(v)) throw ValueError("expected " + range_text + ", got " + describe(n));
    access(st) = static_cast<T>(v);
  };
  s.write = [=](YAML::Emitter& out, const SystemSettings& st) { out << std::to_string(access(st)); };
  s.info.show = [=](const SystemSettings& st) { return std::to_string(access(st)); };
  s.info.setExample = [=](SystemSettings& st) {
    const long long d = static_cast<long long>(access(st));
    for (long long v : {d + 1, d - 1, d * 2, lo, hi, d + 32, d - 32})
      if (v != d && v >= lo && v <= hi && (!valid || valid(v))) return void(access(st) = static_cast<T>(v));
  };
  return s;
}

// A finite real within the range (float fields are checked as doubles, then stored).
template <class Access>
Setting real(std::string section, std::string key, std::string member, Access access, RealRange range, std::string unit,
             std::string description) {
  using T = FieldType<Access>;
  static_assert(std::is_floating_point_v<T>);
  Setting s;
  s.info = makeInfo(std::move(section), std::move(key), std::move(member), "real", range.text(), std::move(unit),
                    std::move(description));
  s.read = [=](const YAML::Node& n, SystemSettings& st) {
    const double v = parseReal(n, "a finite number in " + range.text());
    if (!range.contains(v)) throw ValueError("expected a number in " + range.text() + ", got " + describe(n));
    access(st) = static_cast<T>(v);
  };
  s.write = [=](YAML::Emitter& out, const SystemSettings& st) { out << realText(access(st)); };
  s.info.show = [=](const SystemSettings& st) { return realText(access(st)); };
  s.info.setExample = [=](SystemSettings& st) {
    const double d = access(st);
    for (double v : {d * 1.5 + 0.125, (range.lo + d) / 2, (range.lo + range.hi) / 2, range.hi})
      if (static_cast<T>(v) != static_cast<T>(d) && range.contains(static_cast<T>(v)))
        return void(access(st) = static_cast<T>(v));
  };
  return s;
}

template <class Access>
Setting boolean(std::string section, std::string key, std::string member, Access access, std::string description) {
  Setting s;
  s.info = makeInfo(std::move(section), std::move(key), std::move(member), "bool", "true, false", "",
                    std::move(description));
  s.read = [=](const YAML::Node& n, SystemSettings& st) { access(st) = parseBool(n); };
  s.write = [=](YAML::Emitter& out, const SystemSettings& st) { out << (access(st) ? "true" : "false"); };
  s.info.show = [=](const SystemSettings& st) { return std::string(access(st) ? "true" : "false"); };
  s.info.setExample = [=](SystemSettings& st) { access(st) = !access(st); };
  return s;
}

// Any text (std::string or std::filesystem::path), written double-quoted so that quotes, colons and newlines
// round-trip.
template <class Access>
Setting text(std::string section, std::string key, std::string member, Access access, std::string type,
             std::string description) {
  using T = FieldType<Access>;
  auto str = [](const T& v) {
    if constexpr (std::is_same_v<T, std::string>) return v;
    else return v.string();
  };
  Setting s;
  s.info = makeInfo(std::move(section), std::move(key), std::move(member), std::move(type), "any", "",
                    std::move(description));
  s.read = [=](const YAML::Node& n, SystemSettings& st) { access(st) = T(parseText(n)); };
  s.write = [=](YAML::Emitter& out, const SystemSettings& st) { out << YAML::DoubleQuoted << str(access(st)); };
  s.info.show = [=](const SystemSettings& st) { return str(access(st)); };
  s.info.setExample = [=](SystemSettings& st) { access(st) = T(str(access(st)) + "_\"quoted\": a\nb"); };
  return s;
}

// One of a few words; `parse` maps a word to the value, `print` back (both total over `words`).
template <class Access, class Parse, class Print>
Setting choice(std::string section, std::string key, std::string member, Access access, std::vector<std::string> words,
               Parse parse, Print print, std::string description) {
  std::string list;
  for (const auto& w : words) list += (list.empty() ? "" : ", ") + w;
  Setting s;
  s.info = makeInfo(std::move(section), std::move(key), std::move(member), "one of", list, "", std::move(description));
  s.read = [=](const YAML::Node& n, SystemSettings& st) {
    const std::string w = n.IsScalar() ? n.Scalar() : std::string();
    for (const auto& allowed : words)
      if (w == allowed) return void(access(st) = parse(w));
    throw ValueError("expected one of " + list + ", got " + describe(n));
  };
  s.write = [=](YAML::Emitter& out, const SystemSettings& st) { out << std::string(print(access(st))); };
  s.info.show = [=](const SystemSettings& st) { return std::string(print(access(st))); };
  s.info.setExample = [=](SystemSettings& st) {
    const std::string now = print(access(st));
    for (std::size_t i = 0; i < words.size(); ++i)
      if (words[i] == now) return void(access(st) = parse(words[(i + 1) % words.size()]));
  };
  return s;
}

// A set of COCO class names (dynamic.classes), written as a flow list.
template <class Access>
Setting classList(std::string section, std::string key, std::string member, Access access, std::string description) {
  Setting s;
  s.info = makeInfo(std::move(section), std::move(key), std::move(member), "list of COCO class names",
                    "COCO names (person, car, ...)", "", std::move(description));
  s.read = [=](const YAML::Node& n, SystemSettings& st) { access(st) = parseClassList(n); };
  s.write = [=](YAML::Emitter& out, const SystemSettings& st) {
    out << YAML::Flow << YAML::BeginSeq;
    for (const auto& c : access(st)) out << c;
    out << YAML::EndSeq;
  };
  s.info.show = [=](const SystemSettings& st) {
    std::string t;
    for (const auto& c : access(st)) t += (t.empty() ? "" : ", ") + c;
    return "[" + t + "]";
  };
  s.info.setExample = [=](SystemSettings& st) { access(st) = {"person", "dog", "bicycle"}; };
  return s;
}

}  // namespace ilslam::settings
