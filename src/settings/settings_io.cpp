// Reading, writing and documenting the settings, all driven by the table in settings_table.cpp.
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <map>

#include "ilslam/camera.hpp"
#include "settings/orbslam_settings.hpp"
#include "settings/setting_kinds.hpp"

namespace ilslam {
namespace {

using settings::Setting;
using settings::table;

int lineOf(const YAML::Node& n) { return n.Mark().is_null() || n.Mark().line < 0 ? 0 : n.Mark().line + 1; }

// Sections in the order the table declares them; "" is the top level itself.
std::vector<std::string> sections() {
  std::vector<std::string> out;
  for (const auto& s : table())
    if (std::find(out.begin(), out.end(), s.info.section) == out.end()) out.push_back(s.info.section);
  return out;
}

bool isSection(const std::string& name) {
  const auto all = sections();
  return !name.empty() && std::find(all.begin(), all.end(), name) != all.end();
}

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
      diag = up;
    }
  }
  return row[b.size()];
}

// " (did you mean 'x'?)" for the closest candidate within a few edits, else "".
std::string didYouMean(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates)
    if (const std::size_t d = editDistance(word, c); d < best_d) best = c, best_d = d;
  return best.empty() ? "" : " (did you mean '" + best + "'?)";
}

void readSetting(const Setting& setting, const YAML::Node& value, const std::filesystem::path& file,
                 SystemSettings& s) {
  try {
    setting.read(value, s);
  } catch (const settings::ValueError& e) {
    const int line = e.mark().is_null() ? lineOf(value) : e.mark().line + 1;
    throw InputError(file, line, setting.info.name() + ": " + e.what());
  }
}

void readSection(const std::string& section, const YAML::Node& map, const std::filesystem::path& file,
                 SystemSettings& s) {
  if (map.IsNull()) return;  // `orb:` with nothing under it
  if (!map.IsMap())
    throw InputError(file, lineOf(map), section + ": expected a map of settings, got " + settings::describe(map));
  std::vector<std::string> keys;
  for (const auto& t : table())
    if (t.info.section == section) keys.push_back(t.info.key);
  for (const auto& kv : map) {
    const std::string key = kv.first.Scalar();
    const Setting* setting = settings::findSetting(section, key);
    if (!setting)
      throw InputError(file, lineOf(kv.first),
                       fmt::format("{}.{}: unknown setting{}", section, key, didYouMean(key, keys)));
    readSetting(*setting, kv.second, file, s);
  }
}

std::string markdownCell(std::string t) {
  std::string out;
  for (char c : t) out += c == '|' ? std::string("\\|") : c == '\n' ? std::string(" ") : std::string(1, c);
  return out;
}

}  // namespace

SystemSettings loadSystemSettings(const std::filesystem::path& file, Warnings* warnings) {
  Warnings local;
  Warnings& warn = warnings ? *warnings : local;
  YAML::Node root;
  try {
    root = YAML::Load(readSettingsText(file));
  } catch (const YAML::Exception& e) {
    throw InputError(file, e.mark.line + 1, "invalid YAML: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(file, 0, "expected a YAML map of settings (see docs/configuration.md)");

  SystemSettings s;
  s.camera = PinholeCamera{};  // not the fr3 preset: a file names its own camera
  s.camera.name = file.stem().string();
  std::vector<std::string> orb_slam_keys, unknown;
  int first_unknown_line = 0;          // of the key itself: its value may start on the next line
  std::vector<std::string> top_level;  // what may stand at the top level of our layout
  for (const auto& name : sections()) top_level.push_back(name);
  for (const auto& t : table())
    if (t.info.section.empty()) top_level.push_back(t.info.key);
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    if (isSection(key) || settings::findSetting("", key)) continue;
    const auto dot = key.find('.');
    if (dot != std::string::npos && isSection(key.substr(0, dot)))
      throw InputError(file, lineOf(kv.first),
                       fmt::format("{}: unknown top-level key (our settings are maps: `{}:` then `  {}: ...`)", key,
                                   key.substr(0, dot), key.substr(dot + 1)));
    if (!settings::isOrbSlamStyleKey(key) && unknown.empty()) first_unknown_line = lineOf(kv.first);
    (settings::isOrbSlamStyleKey(key) ? orb_slam_keys : unknown).push_back(key);
  }
  // An ORB-SLAM file carries keys of other programs too (Viewer.*, ...): they are ignored with a warning. In our
  // layout an unknown key is a typo.
  if (!unknown.empty() && orb_slam_keys.empty())
    throw InputError(file, first_unknown_line,
                     fmt::format("{}: unknown section{}", unknown.front(), didYouMean(unknown.front(), top_level)));
  orb_slam_keys.insert(orb_slam_keys.end(), unknown.begin(), unknown.end());
  const bool orb_slam_camera = !orb_slam_keys.empty() && settings::applyOrbSlamKeys(root, orb_slam_keys, file, s, warn);

  // Our maps after the ORB-SLAM keys: where a file has both, ours win.
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    if (isSection(key)) readSection(key, kv.second, file, s);
    else if (const Setting* top = settings::findSetting("", key)) readSetting(*top, kv.second, file, s);
  }
  const YAML::Node camera = root["camera"];
  if (camera) {
    for (const auto& t : table())
      if (t.info.required && (!camera.IsMap() || !camera[t.info.key]))
        throw InputError(file, lineOf(camera), "missing key '" + t.info.name() + "'");
  } else if (!orb_slam_camera) {
    throw InputError(file, 0,
                     "missing the camera: a `camera:` map with fx, fy, cx, cy (our layout) or Camera.fx, Camera.fy, "
                     "Camera.cx, Camera.cy (ORB-SLAM layout)");
  }
  try {
    s.camera.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError(file, lineOf(camera), e.what());
  }
  return s;
}

std::string systemSettingsYaml(const SystemSettings& s) {
  YAML::Emitter out;
  out << YAML::Comment("ilslam settings (every key: docs/configuration.md)");
  out << YAML::BeginMap;
  for (const auto& section : sections()) {
    if (!section.empty()) out << YAML::Key << section << YAML::Value << YAML::BeginMap;
    for (const auto& t : table())
      if (t.info.section == section) {
        out << YAML::Key << t.info.key << YAML::Value;
        t.write(out, s);
      }
    if (!section.empty()) out << YAML::EndMap;
  }
  out << YAML::EndMap;
  if (!out.good()) throw std::logic_error("settings: YAML emitter failed: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

std::string settingsMarkdownTable() {
  const SystemSettings defaults;
  std::string md = "| key | type | valid values | unit | default | description |\n|---|---|---|---|---|---|\n";
  for (const auto& t : table()) {
    const auto& i = t.info;
    std::string def = i.default_text;
    if (def.empty()) {
      def = i.show(defaults);
      def = def.empty() ? "empty" : "`" + def + "`";
    }
    md += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", i.name(), i.type, markdownCell(i.range),
                      i.unit.empty() ? "" : i.unit, markdownCell(def), markdownCell(i.description));
  }
  return md;
}

std::string fixedFieldsMarkdownTable() {
  std::string md = "| field of SystemSettings | reason |\n|---|---|\n";
  for (const auto& f : fieldsNotUserSettable()) md += fmt::format("| `{}` | {} |\n", f.member, markdownCell(f.reason));
  return md;
}

}  // namespace ilslam

// The public API of include/ilslam/system.hpp.
ilslam::SystemSettings ilslam::SystemSettings::load(const std::filesystem::path& file) {
  return loadSystemSettings(file);
}

std::string ilslam::SystemSettings::toYaml() const { return systemSettingsYaml(*this); }
