// The settings table (src/settings/): every field of every settings struct is declared, round-trips through
// toYaml / load, is validated with an error naming the file, line and key; ORB-SLAM files load; the docs' table is
// the generated one.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "helpers/temp_dir.hpp"
#include "ilslam/system.hpp"
#include "io/errors.hpp"
#include "settings/settings_schema.hpp"

using namespace ilslam;

namespace {

// Number of fields of an aggregate: the most initialisers T{...} accepts (each converts to any field type).
struct AnyField {
  template <class T>
  operator T() const;
};
template <class T, std::size_t... I>
constexpr bool bracesWith(std::index_sequence<I...>) {
  return requires { T{(void(I), AnyField{})...}; };
}
template <class T, std::size_t N = 0>
constexpr std::size_t fieldCount() {
  if constexpr (bracesWith<T>(std::make_index_sequence<N + 1>{})) return fieldCount<T, N + 1>();
  else return N;
}

const std::string kCamera =
    "camera:\n  name: fr3\n  width: 640\n  height: 480\n  fx: 535.4\n  fy: 539.2\n  cx: 320.1\n  cy: 247.6\n";

// The message of the error that loading `text` gives ("" when it loads).
std::string loadError(const test::TempDir& dir, const std::string& text, const std::string& name = "bad.yaml") {
  const auto file = dir.write(name, text);
  try {
    SystemSettings::load(file);
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("not an InputError: ") + e.what();
  }
  return "";
}

// member "camera.distortion[2]" -> {"camera", "distortion"}; "virtual_baseline_m" -> {"", "virtual_baseline_m"}.
std::pair<std::string, std::string> splitMember(std::string m) {
  m = m.substr(0, m.find('['));
  const auto dot = m.find('.');
  if (dot == std::string::npos) return {"", m};
  return {m.substr(0, dot), m.substr(dot + 1)};
}

std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST(SettingsTable, DeclaresEveryFieldOfEverySettingsStruct) {
  std::map<std::string, std::set<std::string>> fields;  // settings struct (by its SystemSettings member) -> fields
  for (const auto& s : settingsTable()) {
    auto [owner, field] = splitMember(s.member);
    fields[owner].insert(field);
  }
  for (const auto& f : fieldsNotUserSettable()) {
    auto [owner, field] = splitMember(f.member);
    fields[owner].insert(field);
    EXPECT_FALSE(f.reason.empty()) << f.member;
  }
  const std::map<std::string, std::size_t> counts = {
      {"camera", fieldCount<PinholeCamera>()},
      {"orb", fieldCount<OrbSettings>()},
      {"tracking", fieldCount<TrackingSettings>()},
      {"mapping", fieldCount<MappingSettings>()},
      {"loop", fieldCount<LoopSettings>()},
      {"dynamic", fieldCount<DynamicSettings>()},
      {"detector", fieldCount<DetectorSettings>()},
      {"quality", fieldCount<FeatureQualitySettings>()},
      {"lines", fieldCount<LineSettings>()},
      {"line_optimisation", fieldCount<LineOptimisation>()},
      {"line_epipolar", fieldCount<LineEpipolarSettings>()},
  };
  for (const auto& [owner, n] : counts)
    EXPECT_EQ(fields[owner].size(), n) << "SystemSettings::" << owner << " has " << n << " fields but the settings "
                                       << "table declares " << fields[owner].size()
                                       << ": declare the new one in src/settings/settings_table.cpp";
  // SystemSettings' own fields, plus one per nested settings struct.
  std::size_t own = fields[""].size();
  for (const auto& [owner, set] : fields) own += owner.empty() ? 0 : 1;
  EXPECT_EQ(own, fieldCount<SystemSettings>()) << "a SystemSettings field is neither declared nor listed as fixed";
  for (const auto& [owner, set] : fields)
    EXPECT_TRUE(owner.empty() || counts.count(owner)) << "nested settings struct '" << owner << "' not counted here";
}

TEST(SettingsTable, EachDeclarationSetsOnlyItsOwnField) {
  const SystemSettings defaults;
  std::set<std::string> members, names;
  for (const auto& d : settingsTable()) {
    EXPECT_TRUE(members.insert(d.member).second) << "two settings set " << d.member;
    EXPECT_TRUE(names.insert(d.name()).second) << "declared twice: " << d.name();
    EXPECT_FALSE(d.description.empty() || d.type.empty() || d.range.empty()) << d.name();
    SystemSettings s;
    d.setExample(s);
    EXPECT_NE(d.show(s), d.show(defaults)) << d.name() << ": no example value different from the default";
    for (const auto& other : settingsTable())
      if (other.name() != d.name()) {
        EXPECT_EQ(other.show(s), other.show(defaults)) << d.name() << " changed " << other.name();
      }
  }
}

TEST(SettingsFile, EveryDeclaredSettingRoundTripsWithANonDefaultValue) {
  test::TempDir dir;
  SystemSettings s;
  for (const auto& d : settingsTable()) d.setExample(s);
  const std::string yaml = s.toYaml();
  const SystemSettings back = SystemSettings::load(dir.write("all.yaml", yaml));
  for (const auto& d : settingsTable()) EXPECT_EQ(d.show(back), d.show(s)) << d.name() << " in\n" << yaml;
  // Every key is written, and written from its own field: the text differs from the defaults' at every key.
  const YAML::Node changed = YAML::Load(yaml), base = YAML::Load(SystemSettings().toYaml());
  for (const auto& d : settingsTable()) {
    const YAML::Node a = d.section.empty() ? changed[d.key] : changed[d.section][d.key];
    const YAML::Node b = d.section.empty() ? base[d.key] : base[d.section][d.key];
    ASSERT_TRUE(a.IsDefined() && b.IsDefined()) << d.name() << " not written";
    EXPECT_NE(YAML::Dump(a), YAML::Dump(b)) << d.name();
  }
  // A few of the fields that were once read nowhere, checked on the structs themselves.
  EXPECT_EQ(back.dynamic.min_flow_matches, s.dynamic.min_flow_matches);
  EXPECT_DOUBLE_EQ(back.dynamic.moving_region_link_px, s.dynamic.moving_region_link_px);
  EXPECT_EQ(back.line_epipolar.min_samples, s.line_epipolar.min_samples);
  EXPECT_EQ(back.tracking.relocalisation_candidates, s.tracking.relocalisation_candidates);
  EXPECT_EQ(back.detector.threads, s.detector.threads);
  EXPECT_EQ(back.deterministic, s.deterministic);
  EXPECT_FLOAT_EQ(back.detector.nms_iou, s.detector.nms_iou);
}

TEST(SettingsFile, TextWithQuotesColonsAndNewlinesRoundTrips) {
  test::TempDir dir;
  SystemSettings s;
  for (const std::string& t :
       {std::string("my \"cam\": v2\nsecond line"), std::string("# not a comment"),
        std::string("  spaces, [brackets], {braces} & *star"), std::string("null"), std::string("")}) {
    s.camera.name = t.empty() ? "x" : t;
    s.detector.model = "/models/" + t + "/yolo: \"v8\".onnx";
    const SystemSettings back = SystemSettings::load(dir.write("s.yaml", s.toYaml()));
    EXPECT_EQ(back.camera.name, s.camera.name);
    EXPECT_EQ(back.detector.model, s.detector.model);
  }
}

TEST(SettingsFile, BadValuesNameTheFileLineAndKey) {
  test::TempDir dir;
  // {section and key, value}: each written at line 10, under the camera map's 9 lines.
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"lines.c_base", "0"},
      {"lines.c_base", ".nan"},
      {"lines.threshold", "-1"},
      {"lines.sigma_px", "0"},
      {"lines.epipolar_min_samples", "6"},
      {"dynamic.hold_grow_px", "-3"},
      {"dynamic.moving_region_link_px", "0"},
      {"dynamic.prior_gate_px", "-1"},
      {"dynamic.epipolar_threshold_px", ".inf"},
      {"dynamic.min_score", "1.5"},
      {"dynamic.enabled", "maybe"},
      {"dynamic.classes", "[person, persn]"},
      {"dynamic.classes", "person"},
      {"camera.fx", "1e308"},
      {"camera.width", "1e12"},
      {"camera.height", "0.5"},
      {"mapping.ba_window", "0"},
      {"mapping.redundancy", "1.5"},
      {"orb.fast_threshold", "-1"},
      {"orb.levels", "100"},
      {"orb.scale_factor", ".inf"},
      {"orb.features", "abc"},
      {"tracking.min_local_map_inliers", "99999999999999999999"},
      {"tracking.local_map_radius", "[3]"},
      {"detector.confidence", "-0.25"},
      {"detector.input_size", "33"},
      {"detector.backend", "cuda"},
      {"lines.use", "sometimes"},
      {"lines.residual", "curve"},
  };
  for (const auto& [name, value] : cases) {
    const std::string section = name.substr(0, name.find('.')), key = name.substr(name.find('.') + 1);
    // The camera map is written first; a camera.* case replaces its key there.
    std::string text = kCamera;
    if (section == "camera") {
      const auto at = text.find("  " + key + ": ");
      text.replace(at, text.find('\n', at) - at, "  " + key + ": " + value);
    } else {
      text += section + ":\n  " + key + ": " + value + "\n";
    }
    const auto line =
        section == "camera" ? 1 + std::count(text.begin(), text.begin() + text.find("  " + key + ": "), '\n') : 10;
    const std::string msg = loadError(dir, text);
    const std::string where = "bad.yaml:" + std::to_string(line) + ": " + name + ": expected ";
    EXPECT_NE(msg.find(where), std::string::npos) << name << ": " << value << " gives '" << msg << "'";
    EXPECT_NE(msg.find("got "), std::string::npos) << msg;
  }
  // The bad item of a list is the line named.
  EXPECT_NE(loadError(dir, kCamera + "dynamic:\n  classes:\n    - person\n    - persn\n")
                .find("bad.yaml:12: dynamic.classes"),
            std::string::npos);
  // A section that is not a map.
  EXPECT_NE(loadError(dir, kCamera + "orb: 5\n").find("bad.yaml:9: orb: expected a map"), std::string::npos);
  // A camera without its intrinsics.
  EXPECT_NE(loadError(dir, "camera:\n  fx: 500\n  fy: 500\n  cx: 320\n").find("missing key 'camera.cy'"),
            std::string::npos);
  EXPECT_NE(loadError(dir, "orb:\n  features: 900\n").find("missing the camera"), std::string::npos);
  EXPECT_NE(loadError(dir, "camera: [1, 2\n").find("bad.yaml:"), std::string::npos);
}

TEST(SettingsFile, TypoKeysAreRejectedWithASuggestion) {
  test::TempDir dir;
  EXPECT_NE(loadError(dir, kCamera + "orb:\n  featurs: 900\n")
                .find("bad.yaml:10: orb.featurs: unknown setting (did you mean 'features'?)"),
            std::string::npos);
  EXPECT_NE(
      loadError(dir, kCamera + "dynamic:\n  enabled: true\n  epipolar_treshold_px: 2\n")
          .find("bad.yaml:11: dynamic.epipolar_treshold_px: unknown setting (did you mean 'epipolar_threshold_px'?)"),
      std::string::npos);
  EXPECT_NE(loadError(dir, kCamera + "trackng:\n  ba_window: 3\n")
                .find("bad.yaml:9: trackng: unknown section (did you mean 'tracking'?)"),
            std::string::npos);
  EXPECT_NE(loadError(dir, kCamera + "orb.features: 900\n").find("bad.yaml:9: orb.features: unknown top-level key"),
            std::string::npos);
  EXPECT_NE(loadError(dir, kCamera + "camera_model: pinhole\n").find("unknown section"), std::string::npos);
}

TEST(SettingsFile, DeterministicIsReadBack) {
  test::TempDir dir;
  EXPECT_TRUE(SystemSettings::load(dir.write("d.yaml", kCamera + "deterministic: true\n")).deterministic);
  EXPECT_FALSE(SystemSettings::load(dir.write("d.yaml", kCamera)).deterministic);
}

// ORB-SLAM3's Examples/RGB-D/TUM3.yaml layout (fr3 intrinsics as the benchmark publishes them).
const std::string kOrbSlamTum3 =
    "%YAML:1.0\n"
    "\n"
    "#--------------------------------------------------------------------------------------------\n"
    "# Camera Parameters. Adjust them!\n"
    "#--------------------------------------------------------------------------------------------\n"
    "Camera.type: \"PinHole\"\n"
    "\n"
    "# Camera calibration and distortion parameters (OpenCV)\n"
    "Camera.fx: 535.4\n"
    "Camera.fy: 539.2\n"
    "Camera.cx: 320.1\n"
    "Camera.cy: 247.6\n"
    "\n"
    "Camera.k1: 0.0\n"
    "Camera.k2: 0.0\n"
    "Camera.p1: 0.0\n"
    "Camera.p2: 0.0\n"
    "\n"
    "Camera.width: 640\n"
    "Camera.height: 480\n"
    "\n"
    "# Camera frames per second\n"
    "Camera.fps: 30.0\n"
    "\n"
    "# IR projector baseline times fx (aprox.)\n"
    "Camera.bf: 40.0\n"
    "\n"
    "# Color order of the images (0: BGR, 1: RGB. It is ignored if images are grayscale)\n"
    "Camera.RGB: 1\n"
    "\n"
    "# Close/Far threshold. Baseline times.\n"
    "ThDepth: 40.0\n"
    "\n"
    "# Deptmap values factor\n"
    "DepthMapFactor: 5000.0\n"
    "\n"
    "ORBextractor.nFeatures: 1000\n"
    "ORBextractor.scaleFactor: 1.2\n"
    "ORBextractor.nLevels: 8\n"
    "ORBextractor.iniThFAST: 20\n"
    "ORBextractor.minThFAST: 7\n"
    "\n"
    "Viewer.KeyFrameSize: 0.05\n"
    "Viewer.KeyFrameLineWidth: 1\n"
    "Viewer.GraphLineWidth: 0.9\n"
    "Viewer.PointSize: 2\n"
    "Viewer.CameraSize: 0.08\n"
    "Viewer.CameraLineWidth: 3\n"
    "Viewer.ViewpointX: 0\n"
    "Viewer.ViewpointY: -0.7\n"
    "Viewer.ViewpointZ: -1.8\n"
    "Viewer.ViewpointF: 500\n";

TEST(SettingsFile, OrbSlamTumSettingsLoadWithOrbSlamFormulasAndReportIgnoredKeys) {
  test::TempDir dir;
  Warnings warnings;
  const SystemSettings s = loadSystemSettings(dir.write("TUM3.yaml", kOrbSlamTum3), &warnings);
  EXPECT_DOUBLE_EQ(s.camera.fx, 535.4);
  EXPECT_DOUBLE_EQ(s.camera.fy, 539.2);
  EXPECT_DOUBLE_EQ(s.camera.cx, 320.1);
  EXPECT_DOUBLE_EQ(s.camera.cy, 247.6);
  EXPECT_FALSE(s.camera.distorted());
  EXPECT_EQ(s.camera.width, 640);
  EXPECT_EQ(s.camera.height, 480);
  EXPECT_EQ(s.camera.name, "TUM3");
  EXPECT_DOUBLE_EQ(s.camera.depth_factor, 5000.0);
  EXPECT_TRUE(s.camera.rgb_order);
  EXPECT_DOUBLE_EQ(s.virtual_baseline_m, 40.0 / 535.4);        // bf / fx
  EXPECT_DOUBLE_EQ(s.depth_threshold_m, 40.0 * 40.0 / 535.4);  // ThDepth * bf / fx, ORB-SLAM's mThDepth
  EXPECT_EQ(s.tracking.max_frames_between_keyframes, 30);      // fps, ORB-SLAM's mMaxFrames
  EXPECT_EQ(s.orb.features, 1000);
  EXPECT_DOUBLE_EQ(s.orb.scale_factor, 1.2);
  EXPECT_EQ(s.orb.levels, 8);
  EXPECT_EQ(s.orb.fast_threshold, 20);
  EXPECT_EQ(s.orb.fast_min_threshold, 7);
  // One warning lists the ignored keys (and only those), one says what Camera.RGB: 1 does.
  ASSERT_EQ(warnings.all().size(), 2u);
  const std::string ignored = warnings.all()[1];
  EXPECT_NE(ignored.find("TUM3.yaml: ignored 10 ORB-SLAM setting(s)"), std::string::npos) << ignored;
  EXPECT_NE(ignored.find("Viewer.KeyFrameSize"), std::string::npos) << ignored;
  EXPECT_NE(ignored.find("Viewer.ViewpointF"), std::string::npos) << ignored;
  for (const char* used : {"Camera.fx", "ThDepth", "ORBextractor", "Camera.type", "DepthMapFactor"})
    EXPECT_EQ(ignored.find(used), std::string::npos) << used << " in " << ignored;
  EXPECT_NE(warnings.all()[0].find("TUM3.yaml:29: Camera.RGB: 1"), std::string::npos) << warnings.all()[0];
  // A non-default fps and Camera.RGB 0 (BGR) are honoured too.
  std::string bgr = kOrbSlamTum3;
  bgr.replace(bgr.find("Camera.RGB: 1"), 13, "Camera.RGB: 0");
  bgr.replace(bgr.find("Camera.fps: 30.0"), 16, "Camera.fps: 15.0");
  const SystemSettings b = SystemSettings::load(dir.write("TUM3b.yaml", bgr));
  EXPECT_FALSE(b.camera.rgb_order);
  EXPECT_EQ(b.tracking.max_frames_between_keyframes, 15);
  // What is read back from our own layout is the same.
  const SystemSettings again = SystemSettings::load(dir.write("ours.yaml", s.toYaml()));
  EXPECT_DOUBLE_EQ(again.depth_threshold_m, s.depth_threshold_m);
  EXPECT_TRUE(again.camera.rgb_order);
}

TEST(SettingsFile, OrbSlam3Version1KeysLoad) {
  test::TempDir dir;
  const SystemSettings s = SystemSettings::load(
      dir.write("TUM1.yaml",
                "%YAML:1.0\nFile.version: \"1.0\"\nCamera.type: \"PinHole\"\nCamera1.fx: 517.306408\n"
                "Camera1.fy: 516.469215\nCamera1.cx: 318.643040\nCamera1.cy: 255.313989\nCamera1.k1: 0.262383\n"
                "Camera1.k2: -0.953104\nCamera1.p1: -0.005358\nCamera1.p2: 0.002628\nCamera1.k3: 1.163314\n"
                "Camera.width: 640\nCamera.height: 480\nCamera.fps: 30\nCamera.RGB: 1\nStereo.ThDepth: 40.0\n"
                "Stereo.b: 0.07732\nRGBD.DepthMapFactor: 5000.0\n"));
  EXPECT_DOUBLE_EQ(s.camera.fx, 517.306408);
  EXPECT_DOUBLE_EQ(s.camera.distortion[4], 1.163314);
  EXPECT_DOUBLE_EQ(s.virtual_baseline_m, 0.07732);
  EXPECT_DOUBLE_EQ(s.depth_threshold_m, 40.0 * 0.07732);
}

TEST(SettingsFile, MalformedOrbSlamValuesNameTheFileLineAndKey) {
  test::TempDir dir;
  auto withLine = [&](const std::string& key, const std::string& value) {
    std::string t = kOrbSlamTum3;
    const auto at = t.find(key + ": ");
    t.replace(at, t.find('\n', at) - at, key + ": " + value);
    const int line = 1 + std::count(t.begin(), t.begin() + at, '\n');
    return std::make_pair(loadError(dir, t, "orb.yaml"), "orb.yaml:" + std::to_string(line) + ": " + key + ": ");
  };
  for (const auto& [key, value] : std::vector<std::pair<std::string, std::string>>{{"Camera.fx", "abc"},
                                                                                   {"Camera.fx", "1e308"},
                                                                                   {"Camera.width", "1e12"},
                                                                                   {"ORBextractor.nLevels", "100"},
                                                                                   {"ORBextractor.scaleFactor", ".inf"},
                                                                                   {"ORBextractor.iniThFAST", "-1"},
                                                                                   {"Camera.bf", "-40"},
                                                                                   {"ThDepth", ".nan"},
                                                                                   {"Camera.RGB", "2"},
                                                                                   {"Camera.fps", "[30]"},
                                                                                   {"Camera.type", "KannalaBrandt8"},
                                                                                   {"DepthMapFactor", "0"}}) {
    const auto [msg, where] = withLine(key, value);
    EXPECT_NE(msg.find(where), std::string::npos) << key << ": " << value << " gives '" << msg << "'";
    EXPECT_EQ(msg.find("not an InputError"), std::string::npos) << msg;
  }
  // A bf that makes no sense with this fx: the derived baseline is checked.
  const auto [msg, where] = withLine("Camera.bf", "100000");
  EXPECT_NE(msg.find(where + "gives rgbd.virtual_baseline_m"), std::string::npos) << msg;
}

TEST(SettingsDocs, ConfigurationMdHasTheGeneratedTables) {
  // docs/configuration.md carries the tables between markers; ILSLAM_UPDATE_DOCS=1 rewrites them in place.
  const auto file = std::filesystem::path(ILSLAM_SOURCE_DIR) / "docs" / "configuration.md";
  std::string doc = readText(file);
  ASSERT_FALSE(doc.empty()) << file;
  bool changed = false;
  for (const auto& [name, table] : {std::pair<std::string, std::string>{"settings", settingsMarkdownTable()},
                                    std::pair<std::string, std::string>{"fixed-fields", fixedFieldsMarkdownTable()},
                                    std::pair<std::string, std::string>{"orbslam-keys", orbSlamKeysMarkdownTable()}}) {
    const std::string begin = "<!-- generated: " + name + " (tests/test_settings.cpp) -->\n";
    const std::string end = "<!-- end generated: " + name + " -->";
    const auto b = doc.find(begin), e = doc.find(end);
    ASSERT_TRUE(b != std::string::npos && e != std::string::npos && b < e) << "markers of " << name << " missing";
    const std::string now = doc.substr(b + begin.size(), e - b - begin.size());
    if (now == table) continue;
    if (std::getenv("ILSLAM_UPDATE_DOCS")) {
      doc.replace(b + begin.size(), now.size(), table);
      changed = true;
    } else {
      ADD_FAILURE() << "docs/configuration.md's " << name << " table is out of date: run "
                    << "ILSLAM_UPDATE_DOCS=1 ilslam_tests --gtest_filter=SettingsDocs.*\nexpected:\n"
                    << table;
    }
  }
  if (changed) std::ofstream(file) << doc;
}
