#include "io/sim_meta.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/errors.hpp"

namespace ilslam {

namespace {

// 1-based line of a byte offset (nlohmann's parse errors give the byte).
int lineAt(const std::string& text, std::size_t byte) {
  byte = std::min(byte, text.size());
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(byte), '\n'));
}

// The file's JSON; InputError naming the file (and the line of a parse error).
nlohmann::json readJson(const std::filesystem::path& meta) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(meta, ec)) throw InputError(meta, 0, "expected a regular file");
  std::ifstream in(meta);
  if (!in) throw InputError(meta, 0, "cannot open file for reading");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // e.what() is "[json.exception.parse_error.101] parse error at line 1, column 2: ..." : keep the reason only.
    std::string why = e.what();
    if (const auto at = why.find(": "); at != std::string::npos) why = why.substr(at + 2);
    throw InputError(meta, lineAt(text, e.byte == 0 ? 0 : e.byte - 1), "not valid JSON: " + why);
  } catch (const nlohmann::json::exception& e) {
    // The parser's other errors, e.g. out_of_range.406 for a number beyond double ("1e400"), found by fuzz_meta_json.
    std::string why = e.what();
    if (const auto at = why.find("] "); at != std::string::npos) why = why.substr(at + 2);
    throw InputError(meta, 0, "not valid JSON: " + why);
  }
  return j;
}

}  // namespace

std::optional<PinholeCamera> readSimMetaCamera(const std::filesystem::path& meta) {
  const nlohmann::json j = readJson(meta);
  if (!j.is_object() || !j.contains("settings") || !j["settings"].is_object() || !j["settings"].contains("camera"))
    return std::nullopt;
  const nlohmann::json& c = j["settings"]["camera"];
  if (!c.is_object()) throw InputError(meta, 0, "settings.camera must be an object");

  auto number = [&](const char* key, double fallback) {
    if (!c.contains(key)) return fallback;
    const auto& v = c[key];
    if (!v.is_number()) throw InputError(meta, 0, fmt::format("settings.camera.{} must be a number", key));
    const double d = v.get<double>();
    if (!std::isfinite(d)) throw InputError(meta, 0, fmt::format("settings.camera.{} must be finite", key));
    return d;
  };
  auto integer = [&](const char* key, int fallback) {
    const double d = number(key, fallback);
    if (d != std::floor(d) || d < 1 || d > 1 << 20)
      throw InputError(
          meta, 0,
          fmt::format("settings.camera.{} must be a whole number of pixels in 1..{}, got {}", key, 1 << 20, d));
    return static_cast<int>(d);
  };
  PinholeCamera cam = tumCameraPreset("fr3");
  if (c.contains("name")) {
    if (!c["name"].is_string()) throw InputError(meta, 0, "settings.camera.name must be a string");
    cam.name = c["name"].get<std::string>();
  } else {
    cam.name = "sim";
  }
  cam.width = integer("width", 640);
  cam.height = integer("height", 480);
  cam.fx = number("fx", 535.4);
  cam.fy = number("fy", 539.2);
  cam.cx = number("cx", 320.1);
  cam.cy = number("cy", 247.6);
  cam.distortion = {0, 0, 0, 0, 0};  // the sim renders undistorted images
  cam.depth_factor = number("depth_factor", 5000.0);
  try {
    cam.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError(meta, 0, e.what());
  }
  return cam;
}

std::vector<std::pair<double, double>> readSimMetaKidnaps(const std::filesystem::path& meta) {
  const nlohmann::json j = readJson(meta);
  std::vector<std::pair<double, double>> gaps;
  if (!j.is_object() || !j.contains("kidnaps")) return gaps;
  const nlohmann::json& k = j["kidnaps"];
  if (!k.is_array()) throw InputError(meta, 0, "kidnaps must be an array");
  for (std::size_t i = 0; i < k.size(); ++i) {
    const auto& g = k[i];
    auto number = [&](const char* key) {
      if (!g.is_object() || !g.contains(key) || !g[key].is_number() || !std::isfinite(g[key].get<double>()))
        throw InputError(meta, 0, fmt::format("kidnaps[{}].{} must be a finite number of seconds", i, key));
      return g[key].get<double>();
    };
    const double start = number("start_s"), duration = number("duration_s");
    if (start <= 0 || duration <= 0)
      throw InputError(meta, 0, fmt::format("kidnaps[{}]: start_s and duration_s must be > 0", i));
    gaps.emplace_back(start, duration);
  }
  return gaps;
}

}  // namespace ilslam
