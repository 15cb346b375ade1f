#include "settings/orbslam_settings.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>

#include "settings/setting_kinds.hpp"

namespace ilslam::settings {
namespace {

// What the special keys found, applied once every key is read (bf needs fx, ThDepth needs the baseline).
struct Derived {
  std::optional<double> bf, stereo_b, th_depth;
  YAML::Mark bf_mark, th_depth_mark, rgb_mark;
};

// One ORB-SLAM key: the ilslam setting it becomes (for the docs) and how.
struct OrbSlamKey {
  std::string key;
  std::string target;  // ilslam setting
  std::string how;     // docs: the formula, when not a plain copy
  // Applies the value; throws ValueError. Empty: a plain copy through the target's declaration.
  std::function<void(const YAML::Node&, SystemSettings&, Derived&)> apply;
};

const std::vector<OrbSlamKey>& orbSlamKeys() {
  static const std::vector<OrbSlamKey> keys = [] {
    std::vector<OrbSlamKey> k;
    // ORB-SLAM3 >= 1.0 writes Camera1.*; ORB-SLAM2 and older ORB-SLAM3 files Camera.*.
    for (const char* p : {"Camera.", "Camera1."})
      for (const char* c : {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"})
        k.push_back({std::string(p) + c, std::string("camera.") + c, "", {}});
    k.push_back({"Camera.width", "camera.width", "", {}});
    k.push_back({"Camera.height", "camera.height", "", {}});
    k.push_back({"DepthMapFactor", "camera.depth_factor", "", {}});
    k.push_back({"RGBD.DepthMapFactor", "camera.depth_factor", "", {}});
    k.push_back({"ORBextractor.nFeatures", "orb.features", "", {}});
    k.push_back({"ORBextractor.scaleFactor", "orb.scale_factor", "", {}});
    k.push_back({"ORBextractor.nLevels", "orb.levels", "", {}});
    k.push_back({"ORBextractor.iniThFAST", "orb.fast_threshold", "", {}});
    k.push_back({"ORBextractor.minThFAST", "orb.fast_min_threshold", "", {}});
    k.push_back({"Camera.RGB", "camera.rgb_order", "1: true (RGB), 0: false (BGR)",
                 [](const YAML::Node& n, SystemSettings& s, Derived& d) {
                   s.camera.rgb_order = parseInteger(n, 0, 1);
                   d.rgb_mark = n.Mark();
                 }});
    k.push_back({"Camera.fps", "tracking.max_frames_between_keyframes", "fps (0: 30), as ORB-SLAM's mMaxFrames",
                 [](const YAML::Node& n, SystemSettings& s, Derived&) {
                   const double fps = parseReal(n, "a finite number in [0, 1000]");
                   if (fps < 0 || fps > 1000) throw ValueError("expected a number in [0, 1000], got " + describe(n));
                   s.tracking.max_frames_between_keyframes = fps > 0 ? std::max(1, int(std::lround(fps))) : 30;
                 }});
    k.push_back(
        {"Camera.bf", "rgbd.virtual_baseline_m", "bf / fx", [](const YAML::Node& n, SystemSettings&, Derived& d) {
           d.bf = parseReal(n, "a finite number in (0, 1e6]");
           if (!(*d.bf > 0 && *d.bf <= 1e6)) throw ValueError("expected a number in (0, 1e6], got " + describe(n));
           d.bf_mark = n.Mark();
         }});
    k.push_back({"Stereo.b", "rgbd.virtual_baseline_m", "b (ORB-SLAM3 >= 1.0)",
                 [](const YAML::Node& n, SystemSettings&, Derived& d) {
                   d.stereo_b = parseReal(n, "a finite number in (0, 10]");
                   if (!(*d.stereo_b > 0 && *d.stereo_b <= 10))
                     throw ValueError("expected a number in (0, 10], got " + describe(n));
                   d.bf_mark = n.Mark();
                 }});
    for (const char* th : {"ThDepth", "Stereo.ThDepth"})
      k.push_back({th, "rgbd.depth_threshold_m", "ThDepth x bf / fx (ORB-SLAM's mThDepth)",
                   [](const YAML::Node& n, SystemSettings&, Derived& d) {
                     d.th_depth = parseReal(n, "a finite number in (0, 10000]");
                     if (!(*d.th_depth > 0 && *d.th_depth <= 1e4))
                       throw ValueError("expected a number in (0, 10000], got " + describe(n));
                     d.th_depth_mark = n.Mark();
                   }});
    k.push_back({"Camera.type", "-", "must be PinHole (the only model ilslam has)",
                 [](const YAML::Node& n, SystemSettings&, Derived&) {
                   if (!n.IsScalar() || n.Scalar() != "PinHole")
                     throw ValueError(
                         "expected 'PinHole' (ilslam models pinhole cameras with radial-tangential "
                         "distortion), got " +
                         describe(n));
                 }});
    k.push_back({"File.version", "-", "accepted, no effect", [](const YAML::Node&, SystemSettings&, Derived&) {}});
    return k;
  }();
  return keys;
}

const OrbSlamKey* findKey(const std::string& key) {
  for (const auto& k : orbSlamKeys())
    if (k.key == key) return &k;
  return nullptr;
}

int lineOf(const YAML::Mark& m) { return m.is_null() || m.line < 0 ? 0 : m.line + 1; }

}  // namespace

bool isOrbSlamStyleKey(const std::string& key) {
  return key.find('.') != std::string::npos || key == "ThDepth" || key == "DepthMapFactor";
}

bool applyOrbSlamKeys(const YAML::Node& root, const std::vector<std::string>& keys, const std::filesystem::path& file,
                      SystemSettings& s, Warnings& warnings) {
  Derived derived;
  std::vector<std::string> ignored;
  // Keys in the order of orbSlamKeys(), so that Camera1.* wins over Camera.* whatever the file's order.
  for (const auto& k : orbSlamKeys()) {
    if (std::find(keys.begin(), keys.end(), k.key) == keys.end()) continue;
    const YAML::Node n = root[k.key];
    try {
      if (k.apply) {
        k.apply(n, s, derived);
      } else {
        const auto dot = k.target.find('.');
        findSetting(k.target.substr(0, dot), k.target.substr(dot + 1))->read(n, s);
      }
    } catch (const ValueError& e) {
      throw InputError(file, lineOf(e.mark().is_null() ? n.Mark() : e.mark()), k.key + ": " + e.what());
    }
  }
  for (const auto& key : keys)
    if (!findKey(key)) ignored.push_back(key);
  if (derived.bf || derived.stereo_b) {
    if (derived.bf && !(s.camera.fx > 0))
      throw InputError(file, lineOf(derived.bf_mark), "Camera.bf: needs Camera.fx (bf / fx is the baseline)");
    const double b = derived.stereo_b ? *derived.stereo_b : *derived.bf / s.camera.fx;
    if (!(b > 0 && b <= 10))
      throw InputError(file, lineOf(derived.bf_mark),
                       fmt::format("Camera.bf: gives rgbd.virtual_baseline_m = bf / fx = {} m, expected (0, 10]", b));
    s.virtual_baseline_m = b;
  }
  if (derived.th_depth) {
    const double d = *derived.th_depth * s.virtual_baseline_m;
    if (!(d > 0 && d <= 1000))
      throw InputError(
          file, lineOf(derived.th_depth_mark),
          fmt::format("ThDepth: gives rgbd.depth_threshold_m = ThDepth x bf / fx = {} m, expected (0, 1000]", d));
    s.depth_threshold_m = d;
  }
  if (s.camera.rgb_order)  // ORB-SLAM's TUM files say 1 for PNGs that OpenCV decodes to BGR: worth a word
    warnings.add(file, lineOf(derived.rgb_mark),
                 "Camera.RGB: 1: colour frames are taken as RGB and swapped to BGR, as ORB-SLAM does; image files "
                 "decode to BGR already, so give Camera.RGB: 0 for true colours (docs/configuration.md)");
  if (!ignored.empty()) {
    std::string list;
    for (const auto& k : ignored) list += (list.empty() ? "" : ", ") + k;
    warnings.add(file, 0,
                 fmt::format("ignored {} ORB-SLAM setting(s) that ilslam has no use for: {}", ignored.size(), list));
  }
  auto given = [&](const char* c) {
    return std::find(keys.begin(), keys.end(), std::string("Camera.") + c) != keys.end() ||
           std::find(keys.begin(), keys.end(), std::string("Camera1.") + c) != keys.end();
  };
  return given("fx") && given("fy") && given("cx") && given("cy");
}

}  // namespace ilslam::settings

namespace ilslam {

std::string orbSlamKeysMarkdownTable() {
  std::string md = "| ORB-SLAM key | ilslam setting | how |\n|---|---|---|\n";
  for (const auto& k : settings::orbSlamKeys())
    md += fmt::format("| `{}` | {} | {} |\n", k.key, k.target == "-" ? "-" : "`" + k.target + "`",
                      k.how.empty() ? "copied" : k.how);
  return md;
}

}  // namespace ilslam
