#include "bench/suite.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <set>
#include <stdexcept>

#include "io/errors.hpp"
#include "sim/sequence.hpp"

namespace ilslam::bench {
namespace fs = std::filesystem;

std::string SequenceSpec::renderedName() const {
  std::string n = fmt::format("{}_seed{}", sim_preset, seed);
  if (scene_seed) n += fmt::format("_scene{}", *scene_seed);
  return n + fmt::format("_{}s", seconds);
}

const std::vector<std::string>& builtInMethodNames() {
  static const std::vector<std::string> names = {"orbslam3", "o3l",    "never",   "always",     "aware",
                                                 "paper",    "oracle", "no-loop", "brute-force"};
  return names;
}

MethodSpec builtInMethod(const std::string& name) {
  if (name == "orbslam3") return {name, {"--no-dynamic", "--lines", "never"}};
  if (name == "o3l") return {name, {"--no-dynamic", "--lines", "always"}};
  if (name == "never" || name == "always" || name == "aware") return {name, {"--lines", name}};
  if (name == "paper") return {name, {"--preset", "paper", "--lines", "aware"}};
  if (name == "oracle") return {name, {"--lines", "aware", "--detections", "{sequence}/detections.txt"}};
  if (name == "no-loop") return {name, {"--lines", "aware", "--no-loop"}};
  if (name == "brute-force") return {name, {"--lines", "aware", "--no-vocabulary"}};
  throw std::invalid_argument(
      fmt::format("unknown method '{}': expected one of {}", name, fmt::join(builtInMethodNames(), ", ")));
}

const std::vector<std::string>& builtInSuiteNames() {
  static const std::vector<std::string> names = {"paper",   "quick",       "validation", "dynamic",
                                                 "backend", "false_loops", "kidnap"};
  return names;
}

namespace {

std::vector<MethodSpec> methods(std::initializer_list<const char*> names) {
  std::vector<MethodSpec> m;
  for (const char* n : names) m.push_back(builtInMethod(n));
  return m;
}

SequenceSpec simSequence(const std::string& preset, double seconds, std::uint64_t seed = 1,
                         std::optional<std::uint64_t> scene_seed = std::nullopt) {
  SequenceSpec s;
  s.sim_preset = preset;
  s.seconds = seconds;
  s.seed = seed;
  s.scene_seed = scene_seed;
  s.name = seed == 1 && !scene_seed ? preset : fmt::format("{}:{}", preset, seed);
  return s;
}

// The presets with people walking or sitting and no revisit (no loop motion, no kidnap).
std::vector<std::string> falseLoopPresets() {
  std::vector<std::string> v;
  for (const auto& p : sim::presetNames()) {
    sim::SimOptions o;
    sim::applyPreset(p, o);
    const bool people = o.actors.behaviour == "walking" || o.actors.behaviour == "sitting";
    if (people && o.actors.count > 0 && o.motion != "loop" && o.kidnaps.empty()) v.push_back(p);
  }
  return v;
}

}  // namespace

Suite builtInSuite(const std::string& name) {
  Suite s;
  s.name = name;
  if (name == "paper") {
    // The paper's five TUM sequences as sim presets, the other sitting ones, a low-texture and a static scene;
    // the first 15 s of 30 s sequences.
    for (const char* p : {"walking_xyz", "walking_rpy", "walking_halfsphere", "walking_static", "sitting_xyz",
                          "sitting_rpy", "sitting_halfsphere", "lowtex_walking", "sitting_static", "static_xyz"})
      s.sequences.push_back(simSequence(p, 30));
    s.methods = methods({"orbslam3", "o3l", "never", "always", "aware", "paper"});
    s.max_frames = 450;
  } else if (name == "quick") {
    for (const char* p : {"walking_xyz", "sitting_xyz"}) s.sequences.push_back(simSequence(p, 4));
    s.methods = methods({"orbslam3", "aware", "paper"});
  } else if (name == "validation") {
    // Never tuned on (docs/sim.md "Validation split"): seeds 11-15, scene seed = seed + 10, threaded runs.
    for (const char* p :
         {"walking_xyz_hard", "walking_rpy_hard", "walking_halfsphere_hard", "walking_static_hard", "sitting_xyz_hard",
          "close_walkers", "people_at_start", "lab_walking", "corridor_walking", "window_turn", "static_office_fr1"})
      for (std::uint64_t seed = 11; seed <= 15; ++seed) s.sequences.push_back(simSequence(p, 30, seed, seed + 10));
    s.methods = methods({"aware", "oracle"});
    s.runs = 5;
    s.deterministic = false;
  } else if (name == "dynamic") {
    for (const char* p : {"walking_xyz", "walking_rpy", "walking_halfsphere", "walking_static", "sitting_xyz"})
      s.sequences.push_back(simSequence(p, 30));
    s.methods = {builtInMethod("orbslam3"),
                 {"oracle", {"--lines", "never", "--detections", "{sequence}/detections.txt"}},
                 {"yolo", {"--lines", "never"}}};
  } else if (name == "backend") {
    // Loop closing, relocalisation, new maps and merging (issue 19): revisits of the office (loop_*), the real
    // fr2/desk path around two desks, a camera kidnapped twice into mapped parts of the room, a low-texture room;
    // with and without loop closing. Each sim sequence at its preset's length (docs/sim.md).
    for (const auto& [p, seconds] : std::initializer_list<std::pair<const char*, double>>{{"loop_static", 30},
                                                                                          {"loop_walking", 30},
                                                                                          {"loop_desk", 99},
                                                                                          {"kidnap_static", 46},
                                                                                          {"kidnap_walking", 46},
                                                                                          {"lowtex_walking", 30}})
      s.sequences.push_back(simSequence(p, seconds));
    s.methods = methods({"aware", "no-loop"});
  } else if (name == "false_loops") {
    // No false loop with people in view: every preset with walking or sitting people whose camera never comes back
    // to a place it left (loop and kidnap presets have true revisits: suite backend), seeds 1-10, 20 s each.
    for (const auto& p : falseLoopPresets())
      for (std::uint64_t seed = 1; seed <= 10; ++seed) s.sequences.push_back(simSequence(p, 20, seed));
    s.methods = methods({"aware"});
  } else if (name == "kidnap") {
    // Relocalisation trials (issue 19: back within 1 s in >= 95 % of them): 40 s of the loop around the office
    // (once round every 20 s), rendered three times (without and with walkers, other textures); each trial leaves
    // out one gap after the first full turn, so that the camera reappears 54-162 deg further round, in a mapped
    // part of the room. Against the same runs without the vocabulary (the brute-force keyframe sample).
    const std::vector<std::pair<double, double>> gaps = {{21, 4}, {22, 7}, {23, 9}, {24, 3},
                                                         {25, 6}, {26, 8}, {28, 5}, {30, 7}};
    for (auto base :
         {simSequence("loop_static", 40), simSequence("loop_walking", 40), simSequence("loop_static", 40, 1, 3)}) {
      const std::string base_name =
          base.scene_seed ? base.sim_preset + ":scene" + std::to_string(*base.scene_seed) : base.sim_preset;
      for (const auto& [start, duration] : gaps) {
        SequenceSpec trial = base;
        const std::string gap = fmt::format("{}:{}", start, duration);
        trial.name = base_name + " " + gap;
        trial.run_args = {"--kidnap", gap};
        s.sequences.push_back(trial);
      }
    }
    s.methods = methods({"aware", "brute-force"});
  } else {
    throw std::invalid_argument(fmt::format("unknown suite '{}': expected one of {} or a suite file (.yaml)", name,
                                            fmt::join(builtInSuiteNames(), ", ")));
  }
  return s;
}

namespace {

int lineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

template <typename T>
T scalar(const fs::path& file, const YAML::Node& n, const std::string& key, const std::string& expected) {
  if (!n.IsScalar()) throw InputError(file, lineOf(n), fmt::format("{}: expected {}", key, expected));
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(file, lineOf(n), fmt::format("{}: expected {}, got '{}'", key, expected, n.Scalar()));
  }
}

void checkKeys(const fs::path& file, const YAML::Node& map, const std::set<std::string>& known,
               const std::string& where) {
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    if (!known.count(key))
      throw InputError(file, lineOf(kv.first),
                       fmt::format("{}unknown key '{}': expected one of {}", where, key, fmt::join(known, ", ")));
  }
}

SequenceSpec parseSequence(const fs::path& file, const YAML::Node& n) {
  if (!n.IsMap())
    throw InputError(file, lineOf(n), "sequences: each entry is expected to be a map with 'sim:' or 'dataset:'");
  checkKeys(file, n, {"sim", "dataset", "name", "seconds", "seed", "scene_seed", "args"}, "sequence: ");
  SequenceSpec s;
  if (n["sim"] && n["dataset"]) throw InputError(file, lineOf(n), "sequence: expected 'sim:' or 'dataset:', not both");
  if (n["dataset"]) {
    s.path = scalar<std::string>(file, n["dataset"], "dataset", "a folder");
    if (s.path.is_relative()) s.path = file.parent_path() / s.path;  // relative to the suite file
    s.name = s.path.lexically_normal().filename().string();
    if (s.name.empty()) s.name = s.path.lexically_normal().parent_path().filename().string();
  } else if (n["sim"]) {
    s.sim_preset = scalar<std::string>(file, n["sim"], "sim", "a sim preset");
    const auto presets = sim::presetNames();
    if (std::find(presets.begin(), presets.end(), s.sim_preset) == presets.end())
      throw InputError(
          file, lineOf(n["sim"]),
          fmt::format("sim: unknown preset '{}': expected one of {}", s.sim_preset, fmt::join(presets, ", ")));
    if (n["seconds"]) s.seconds = scalar<double>(file, n["seconds"], "seconds", "a length in seconds");
    if (!(s.seconds > 0 && s.seconds <= 3600))
      throw InputError(file, lineOf(n["seconds"]),
                       fmt::format("seconds: expected 0 < seconds <= 3600, got {}", s.seconds));
    if (n["seed"]) s.seed = scalar<std::uint64_t>(file, n["seed"], "seed", "a non-negative integer");
    if (n["scene_seed"])
      s.scene_seed = scalar<std::uint64_t>(file, n["scene_seed"], "scene_seed", "a non-negative integer");
    s.name = s.seed == 1 && !s.scene_seed ? s.sim_preset : fmt::format("{}:{}", s.sim_preset, s.seed);
  } else {
    throw InputError(file, lineOf(n), "sequence: expected 'sim: PRESET' or 'dataset: FOLDER'");
  }
  if (n["name"]) s.name = scalar<std::string>(file, n["name"], "name", "a name");
  if (n["args"]) {
    if (!n["args"].IsSequence())
      throw InputError(file, lineOf(n["args"]), "args: expected a list of `ilslam run` options, e.g. [--kidnap, 24:5]");
    for (const auto& a : n["args"])
      s.run_args.push_back(scalar<std::string>(file, a, "args", "an option or its value"));
  }
  return s;
}

MethodSpec parseMethod(const fs::path& file, const YAML::Node& n) {
  if (n.IsScalar()) {
    try {
      return builtInMethod(n.Scalar());
    } catch (const std::invalid_argument& e) {
      throw InputError(file, lineOf(n), std::string("methods: ") + e.what() + " (or a map with name: and args:)");
    }
  }
  if (!n.IsMap()) throw InputError(file, lineOf(n), "methods: expected a built-in name or a map with name: and args:");
  checkKeys(file, n, {"name", "args"}, "method: ");
  if (!n["name"]) throw InputError(file, lineOf(n), "method: expected 'name:'");
  MethodSpec m;
  m.name = scalar<std::string>(file, n["name"], "name", "a name");
  if (n["args"]) {
    if (!n["args"].IsSequence())
      throw InputError(file, lineOf(n["args"]),
                       "args: expected a list of `ilslam run` options, e.g. [--lines, always]");
    for (const auto& a : n["args"]) m.args.push_back(scalar<std::string>(file, a, "args", "an option or its value"));
  }
  return m;
}

}  // namespace

Suite loadSuite(const fs::path& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::BadFile&) {
    throw InputError(file, 0, "cannot read the suite file");
  } catch (const YAML::ParserException& e) {
    throw InputError(file, e.mark.line + 1, "not valid YAML: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(file, lineOf(root), "expected a suite: a map with sequences: and methods:");
  checkKeys(file, root, {"name", "runs", "deterministic", "max_frames", "sequences", "methods"}, "");
  Suite s;
  s.name = root["name"] ? scalar<std::string>(file, root["name"], "name", "a name") : file.stem().string();
  if (root["runs"]) s.runs = scalar<int>(file, root["runs"], "runs", "a count from 1");
  if (s.runs < 1 || s.runs > 1000)
    throw InputError(file, lineOf(root["runs"]), fmt::format("runs: expected 1 to 1000, got {}", s.runs));
  if (root["deterministic"])
    s.deterministic = scalar<bool>(file, root["deterministic"], "deterministic", "true or false");
  if (root["max_frames"])
    s.max_frames = scalar<std::size_t>(file, root["max_frames"], "max_frames", "a count (0: all)");
  for (const char* key : {"sequences", "methods"})
    if (!root[key] || !root[key].IsSequence() || root[key].size() == 0)
      throw InputError(file, root[key] ? lineOf(root[key]) : 0, fmt::format("{}: expected a non-empty list", key));
  for (const auto& n : root["sequences"]) s.sequences.push_back(parseSequence(file, n));
  for (const auto& n : root["methods"]) s.methods.push_back(parseMethod(file, n));
  std::set<std::string> seen;
  for (const auto& m : s.methods)
    if (!seen.insert(m.name).second)
      throw InputError(file, lineOf(root["methods"]), fmt::format("methods: '{}' is named twice", m.name));
  seen.clear();
  for (const auto& q : s.sequences)
    if (!seen.insert(q.name).second)
      throw InputError(file, lineOf(root["sequences"]),
                       fmt::format("sequences: '{}' is named twice (give one of them a name:)", q.name));
  return s;
}

}  // namespace ilslam::bench
