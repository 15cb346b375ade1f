#include "settings/setting_kinds.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>

#include "ilslam/detection.hpp"

namespace ilslam::settings {
namespace {

// The scalar without a leading '+', which YAML allows and from_chars does not.
std::string_view numberText(const std::string& s) {
  std::string_view v(s);
  if (!v.empty() && v.front() == '+') v.remove_prefix(1);
  return v;
}

std::string boundText(double v) { return fmt::format("{}", v); }

}  // namespace

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  return "'" + n.Scalar() + "'";
}

long long parseInteger(const YAML::Node& n, long long lo, long long hi) {
  const std::string expected = "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got ";
  if (!n.IsScalar()) throw ValueError(expected + describe(n));
  const std::string_view t = numberText(n.Scalar());
  long long v = 0;
  auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || end != t.data() + t.size()) {
    // 640.0 or 1e3 are integers too; 1e12 or 0.5 are not, and must not be truncated into range.
    double d = 0;
    auto [dend, dec] = std::from_chars(t.data(), t.data() + t.size(), d);
    if (dec != std::errc() || dend != t.data() + t.size() || !std::isfinite(d) || d != std::floor(d) ||
        d < double(lo) || d > double(hi))
      throw ValueError(expected + describe(n));
    v = static_cast<long long>(d);
  }
  if (v < lo || v > hi) throw ValueError(expected + describe(n));
  return v;
}

double parseReal(const YAML::Node& n, const std::string& expected) {
  if (!n.IsScalar()) throw ValueError("expected " + expected + ", got " + describe(n));
  const std::string_view t = numberText(n.Scalar());
  double v = 0;
  auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  // from_chars reads "inf" and "nan"; YAML's .inf / .nan it does not: both are refused here.
  if (ec != std::errc() || end != t.data() + t.size() || !std::isfinite(v))
    throw ValueError("expected " + expected + ", got " + describe(n));
  return v;
}

bool parseBool(const YAML::Node& n) {
  if (n.IsScalar()) {
    std::string w = n.Scalar();
    std::transform(w.begin(), w.end(), w.begin(), [](unsigned char c) { return std::tolower(c); });
    if (w == "true" || w == "yes" || w == "on") return true;
    if (w == "false" || w == "no" || w == "off") return false;
  }
  throw ValueError("expected true or false, got " + describe(n));
}

std::string parseText(const YAML::Node& n) {
  if (n.IsNull()) return {};
  if (!n.IsScalar()) throw ValueError("expected text, got " + describe(n));
  return n.Scalar();
}

std::set<std::string> parseClassList(const YAML::Node& n) {
  if (!n.IsSequence()) throw ValueError("expected a list of COCO class names ([person, ...]), got " + describe(n));
  std::set<std::string> out;
  for (const auto& item : n) {
    if (!item.IsScalar() || cocoClassIndex(item.Scalar()) < 0)
      throw ValueError("expected COCO class names (person, car, dog, ...), got " + describe(item), item.Mark());
    out.insert(item.Scalar());
  }
  return out;
}

std::string realText(double v) { return fmt::format("{}", v); }
std::string realText(float v) { return fmt::format("{}", v); }

std::string RealRange::text() const {
  // fmt rather than operator+ on a char* : GCC 12 warns falsely (-Wrestrict) on the latter.
  return fmt::format("{}{}, {}{}", lo_open ? '(' : '[', boundText(lo), boundText(hi), hi_open ? ')' : ']');
}

}  // namespace ilslam::settings
