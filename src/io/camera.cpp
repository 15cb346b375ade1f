#include "ilslam/camera.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "io/errors.hpp"

namespace ilslam {

bool PinholeCamera::distorted() const {
  return std::any_of(distortion.begin(), distortion.end(), [](double d) { return d != 0.0; });
}

cv::Mat PinholeCamera::cameraMatrix() const { return (cv::Mat_<double>(3, 3) << fx, 0, cx, 0, fy, cy, 0, 0, 1); }

cv::Mat PinholeCamera::distortionCoeffs() const {
  return (cv::Mat_<double>(1, 5) << distortion[0], distortion[1], distortion[2], distortion[3], distortion[4]);
}

void PinholeCamera::validate() const {
  auto fail = [&](const std::string& what) { throw std::invalid_argument("camera '" + name + "': " + what); };
  if (width <= 0 || height <= 0) fail(fmt::format("image size must be positive, got {}x{}", width, height));
  if (!(fx > 0) || !(fy > 0)) fail(fmt::format("focal lengths must be positive, got fx={} fy={}", fx, fy));
  if (!std::isfinite(cx) || !std::isfinite(cy)) fail("principal point must be finite");
  for (double d : distortion)
    if (!std::isfinite(d)) fail("distortion coefficients must be finite");
  if (!(depth_factor > 0)) fail(fmt::format("depth_factor must be positive, got {}", depth_factor));
}

PinholeCamera tumCameraPreset(const std::string& raw) {
  std::string n = raw;
  std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* prefix : {"freiburg", "tum"})
    if (n.rfind(prefix, 0) == 0) n = "fr" + n.substr(std::char_traits<char>::length(prefix));
  PinholeCamera c;
  // Values from the TUM RGB-D benchmark's camera calibration page (ROS default for depth, colour intrinsics).
  if (n == "fr1") {
    c = {"fr1",      640,        480,        517.306408,
         516.469215, 318.643040, 255.313989, {0.262383, -0.953104, -0.005358, 0.002628, 1.163314},
         5000.0};
  } else if (n == "fr2") {
    c = {"fr2",      640,        480,        520.908620,
         521.007327, 325.141442, 249.701764, {0.231222, -0.784899, -0.003257, -0.000105, 0.917205},
         5000.0};
  } else if (n == "fr3") {
    c = {"fr3", 640, 480, 535.4, 539.2, 320.1, 247.6, {0, 0, 0, 0, 0}, 5000.0};
  } else if (n == "bonn") {
    // The Bonn RGB-D Dynamic Dataset's page (https://www.ipb.uni-bonn.de/data/rgbd-dynamic-dataset/): fx fy cx cy,
    // distortion d0..d4 in OpenCV's order, depth PNGs scaled as TUM's (5000 per metre), 640x480.
    c = {"bonn",     640,        480,        542.822841,
         542.576870, 315.593520, 237.756098, {0.039903, -0.099343, -0.000730, -0.000144, 0.0},
         5000.0};
  } else {
    throw std::invalid_argument("unknown camera preset '" + raw + "' (expected fr1, fr2, fr3 or bonn)");
  }
  return c;
}

std::optional<std::string> cameraPresetForFolder(const std::filesystem::path& dataset) {
  std::error_code ec;
  std::filesystem::path p = std::filesystem::absolute(dataset, ec);
  if (ec) p = dataset;
  std::vector<std::string> names;
  for (const auto& part : p.lexically_normal()) names.push_back(part.string());
  for (auto it = names.rbegin(); it != names.rend(); ++it) {  // the folder itself first, then its parents
    std::string n = *it;
    std::transform(n.begin(), n.end(), n.begin(), [](unsigned char ch) { return std::tolower(ch); });
    if (n.find("rgbd_bonn") != std::string::npos) return "bonn";
    for (const char* k : {"1", "2", "3"})
      if (n.find(std::string("freiburg") + k) != std::string::npos) return std::string("fr") + k;
  }
  return std::nullopt;
}

PinholeCamera cameraForFolder(const std::filesystem::path& dataset) {
  if (auto preset = cameraPresetForFolder(dataset)) return tumCameraPreset(*preset);
  PinholeCamera c = tumCameraPreset("fr3");
  spdlog::warn(
      "camera guessed for {}: no settings file, no sim meta.json, and the folder names no known camera "
      "(freiburg1/2/3, rgbd_bonn); using the TUM fr3 intrinsics (fx {} fy {} cx {} cy {}, no distortion, depth factor "
      "{}). Choose the camera with --camera fr1|fr2|fr3|bonn or --settings FILE",
      dataset.string(), c.fx, c.fy, c.cx, c.cy, c.depth_factor);
  return c;
}

namespace {

int lineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

double readDouble(const std::filesystem::path& file, const YAML::Node& node, const std::string& key) {
  try {
    const double v = node.as<double>();
    if (!std::isfinite(v)) throw InputError(file, lineOf(node), "key '" + key + "' must be a finite number");
    return v;
  } catch (const YAML::Exception&) {
    throw InputError(file, lineOf(node), "key '" + key + "' must be a number, found '" + node.Scalar() + "'");
  }
}

}  // namespace

std::string readSettingsText(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw InputError(file, 0, "settings file not found");
  std::ifstream in(file);
  if (!in) throw InputError(file, 0, "cannot open settings file");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  if (text.rfind("%YAML:", 0) == 0) text.replace(0, text.find('\n'), "");  // keeps line numbers
  return text;
}

PinholeCamera loadCameraSettings(const std::filesystem::path& file) {
  YAML::Node root;
  try {
    root = YAML::Load(readSettingsText(file));
  } catch (const YAML::ParserException& e) {
    throw InputError(file, e.mark.line + 1, "invalid YAML: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(file, 0, "expected a YAML map of settings");

  PinholeCamera cam;
  cam.name = file.stem().string();
  const char* names[] = {"k1", "k2", "p1", "p2", "k3"};
  if (root["camera"]) {
    const YAML::Node c = root["camera"];
    if (!c.IsMap()) throw InputError(file, lineOf(c), "'camera' must be a map");
    auto need = [&](const char* key) {
      if (!c[key]) throw InputError(file, lineOf(c), std::string("missing key 'camera.") + key + "'");
      return readDouble(file, c[key], std::string("camera.") + key);
    };
    auto opt = [&](const char* key, double fallback) {
      return c[key] ? readDouble(file, c[key], std::string("camera.") + key) : fallback;
    };
    if (c["name"]) cam.name = c["name"].as<std::string>();
    cam.fx = need("fx");
    cam.fy = need("fy");
    cam.cx = need("cx");
    cam.cy = need("cy");
    cam.width = static_cast<int>(opt("width", 640));
    cam.height = static_cast<int>(opt("height", 480));
    for (int k = 0; k < 5; ++k) cam.distortion[k] = opt(names[k], 0.0);
    cam.depth_factor = opt("depth_factor", 5000.0);
  } else {
    // ORB-SLAM layout: Camera1.* (ORB-SLAM3 >= 1.0) or Camera.* (ORB-SLAM2 and old ORB-SLAM3 files).
    const std::string prefix = root["Camera1.fx"] ? "Camera1." : "Camera.";
    auto find = [&](const std::string& key) -> std::optional<double> {
      for (const std::string& k : {prefix + key, "Camera." + key})
        if (root[k]) return readDouble(file, root[k], k);
      return std::nullopt;
    };
    auto need = [&](const std::string& key) {
      auto v = find(key);
      if (!v)
        throw InputError(file, 0,
                         "missing key 'camera." + key + "' (our layout) or '" + prefix + key + "' (ORB-SLAM layout)");
      return *v;
    };
    cam.fx = need("fx");
    cam.fy = need("fy");
    cam.cx = need("cx");
    cam.cy = need("cy");
    cam.width = static_cast<int>(find("width").value_or(640));
    cam.height = static_cast<int>(find("height").value_or(480));
    for (int k = 0; k < 5; ++k) cam.distortion[k] = find(names[k]).value_or(0.0);
    for (const char* key : {"RGBD.DepthMapFactor", "DepthMapFactor"})
      if (root[key]) cam.depth_factor = readDouble(file, root[key], key);
  }
  try {
    cam.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError(file, 0, e.what());
  }
  return cam;
}

std::string cameraSettingsYaml(const PinholeCamera& c) {
  return fmt::format(
      "camera:\n  name: {}\n  width: {}\n  height: {}\n  fx: {:.9g}\n  fy: {:.9g}\n  cx: {:.9g}\n  cy: {:.9g}\n"
      "  k1: {:.9g}\n  k2: {:.9g}\n  p1: {:.9g}\n  p2: {:.9g}\n  k3: {:.9g}\n  depth_factor: {:.9g}\n",
      c.name, c.width, c.height, c.fx, c.fy, c.cx, c.cy, c.distortion[0], c.distortion[1], c.distortion[2],
      c.distortion[3], c.distortion[4], c.depth_factor);
}

}  // namespace ilslam
