// The named presets of `ilslam sim`. The classic ones (walking_xyz ...) render exactly as before; the harder ones
// (issue 17) add photo people with bodies, realistic and close walks, people in view from the first frame, real
// TUM camera paths and clocks, Kinect depth effects, photo textures and more rooms. docs/sim.md has the table.
#include <stdexcept>

#include "sim/sequence.hpp"

namespace ilslam::sim {
namespace {

struct PresetDef {
  const char* name;
  const char* scene;
  const char* behaviour;
  const char* motion;
  double seconds = 0;        // 0: keep the options' length
  const char* kidnaps = "";  // gaps without frames (parseKidnaps), for relocalisation tests
  const char* camera = "";   // intrinsics preset (fr1, fr2, fr3); "": keep the options'
  bool trajectory_in_world = false;
  const char* synthetic_motion = "";  // when a tum:NAME path is missing
};

const PresetDef kPresets[] = {
    {"walking_xyz", "office", "walking", "xyz"},
    {"walking_rpy", "office", "walking", "rpy"},
    {"walking_halfsphere", "office", "walking", "halfsphere"},
    {"walking_static", "office", "walking", "static"},
    {"sitting_xyz", "office", "sitting", "xyz"},
    {"sitting_rpy", "office", "sitting", "rpy"},
    {"sitting_halfsphere", "office", "sitting", "halfsphere"},
    {"sitting_static", "office", "sitting", "static"},
    {"static_xyz", "office", "none", "xyz"},
    {"static_rpy", "office", "none", "rpy"},
    {"static_halfsphere", "office", "none", "halfsphere"},
    {"static_static", "office", "none", "static"},
    {"lowtex_walking", "lowtex", "walking", "xyz"},
    {"lowtex_static", "lowtex", "none", "xyz"},
    // Loop closing (docs/slam.md "Loop closing"): around the office and back to the start every 20 s, photo textures.
    {"loop_static", "office", "none", "loop"},
    {"loop_walking", "office", "walking", "loop"},
    // Kidnapped camera (relocalisation, new maps and merging): the loop motion, with two gaps after its first full
    // turn, so that the camera reappears in a part of the room it has mapped (108 and 126 deg further round).
    {"kidnap_static", "office", "none", "loop", 46, "22:6,34:7"},
    {"kidnap_walking", "office", "walking", "loop", 46, "22:6,34:7"},
    // The real fr2/desk path (99 s around two desks, back past its start at 85-92 s), in the "desk" scene built in
    // the frame of its ground truth (docs/sim.md "The desk scene").
    {"loop_desk", "desk", "none", "tum:fr2_desk", 99, "", "fr2", true, "xyz"},
};

struct HardPresetDef {
  const char* name;
  const char* scene;
  const char* behaviour;
  int count;
  const char* motion;            // tum:NAME, or a synthetic motion
  const char* synthetic_motion;  // for --motion synthetic and when the real path is missing
  const char* tum_clock;         // real clock for a synthetic motion ("" = none)
  bool start_in_view;
  double close_prob;
  bool first_close;  // walker 1 comes close at once
  double seconds;    // 0: keep the options' length
};

const HardPresetDef kHardPresets[] = {
    {"walking_xyz_hard", "office", "walking", 2, "tum:fr3_walking_xyz", "xyz", "", true, 0.2, false, 0},
    {"walking_rpy_hard", "office", "walking", 2, "rpy", "rpy", "fr3_walking_rpy", true, 0.2, false, 0},
    {"walking_halfsphere_hard", "office", "walking", 2, "halfsphere", "halfsphere", "fr3_walking_halfsphere", true, 0.2,
     false, 0},
    {"walking_static_hard", "office", "walking", 2, "static", "static", "fr3_walking_static", true, 0.2, false, 0},
    {"sitting_xyz_hard", "office", "sitting", 2, "tum:fr3_sitting_xyz", "xyz", "", true, 0, false, 0},
    {"close_walkers", "office", "walking", 2, "tum:fr3_walking_xyz", "xyz", "", true, 0.5, true, 0},
    {"people_at_start", "lab", "walking", 3, "tum:fr3_walking_xyz", "xyz", "", true, 0.15, false, 0},
    {"lab_walking", "lab", "walking", 2, "tum:fr3_walking_xyz", "xyz", "", true, 0.2, false, 0},
    {"corridor_walking", "corridor", "walking", 2, "tum:fr3_walking_xyz", "xyz", "", true, 0.25, false, 0},
    {"window_turn", "lab", "none", 0, "turn", "turn", "", false, 0, false, 60},
    {"static_office_fr1", "office", "none", 0, "tum:fr1_xyz", "xyz", "", false, 0, false, 0},
};

}  // namespace

std::vector<std::string> presetNames() {
  std::vector<std::string> n;
  for (const auto& p : kPresets) n.push_back(p.name);
  for (const auto& p : kHardPresets) n.push_back(p.name);
  return n;
}

void setHardEffects(SimOptions& o, bool on) {
  o.actors.kind = on ? "photo" : "mixed";
  o.actors.walk.realistic = on;
  o.actors.photo.variety = on;
  o.actors.photo.body = on;
  o.depth_sensor.projector_shadow = on;
  o.depth_sensor.fattening_px = on ? 2 : 0;
  o.depth_sensor.ir_dropout = on;
  o.photo_textures = on;
  o.actor_blur = on;
  // Every person of the photos, also the small pedestrians of vtest_200.png (about 100 px tall).
  o.cutout_min_height = on ? 80 : 200;
  o.cutout_max_count = on ? 32 : 6;
  // Close visits end with the body's middle plane 0.8-1.0 m in front of the camera (floor distance); its nearest
  // part (the middle slab, 0.12 m nearer) stays inside the Kinect's range, and the person covers 60-80 % of the
  // image (issue 17: "up to 60-70 % for a second or more"). At 0.55-0.75 m (generator version 2) the real paths,
  // which move the camera towards a standing person and tilt it down, brought the torso below the sensor's range:
  // no depth on it and 90-97 % of the image for 1-2.5 s, nothing static in view. The stands are planned around the
  // camera's start, so people also keep the nearest stand's distance from the camera's true position.
  o.actors.walk.close_min_m = on ? 0.8 : 0.55;
  o.actors.walk.close_max_m = on ? 1.0 : 0.85;
  o.actors.walk.keep_from_camera_m = on ? 0.8 : 0.0;
}

void applyPreset(const std::string& name, SimOptions& o) {
  for (const auto& p : kPresets)
    if (name == p.name) {
      o.scene = p.scene;
      o.actors.behaviour = p.behaviour;
      o.motion = p.motion;
      // The office's walls are plain paint but for a poster or two; facing them in turn needs the photo detail.
      if (o.motion == "loop" || o.scene == "desk") o.photo_textures = true;
      if (p.seconds > 0) o.seconds = p.seconds;
      o.kidnaps = parseKidnaps(p.kidnaps);
      if (*p.camera) o.camera = tumCameraPreset(p.camera);
      o.trajectory_in_world = p.trajectory_in_world;
      if (*p.synthetic_motion) o.synthetic_motion = p.synthetic_motion;
      return;
    }
  for (const auto& p : kHardPresets)
    if (name == p.name) {
      setHardEffects(o, true);
      o.scene = p.scene;
      o.actors.behaviour = p.behaviour;
      o.actors.count = p.count;
      o.motion = p.motion;
      o.synthetic_motion = p.synthetic_motion;
      o.tum_clock = p.tum_clock;
      o.actors.walk.start_in_view = p.start_in_view;
      o.actors.walk.close_prob = p.close_prob;
      o.actors.walk.first_close_s = p.first_close ? 0.0 : -1.0;
      if (p.seconds > 0) o.seconds = p.seconds;
      return;
    }
  std::string known;
  for (const auto& n : presetNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown preset '" + name + "' (known: " + known + ")");
}

}  // namespace ilslam::sim
