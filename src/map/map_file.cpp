// The map file (layout in docs/slam.md "Map files"): little-endian fields written byte by byte, so the same map gives
// the same bytes on every machine; a header that names what the map fits; an FNV-1a checksum over everything before
// it. The reader checks every count against the bytes left and every id against the records read.
#include "map/map_file.hpp"

#include <fmt/format.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

#include "io/atomic_file.hpp"
#include "io/binary_io.hpp"
#include "io/errors.hpp"

namespace ilslam {
namespace {

namespace fs = std::filesystem;

constexpr char kMagic[9] = {'I', 'L', 'S', 'L', 'A', 'M', 'M', 'A', 'P'};
constexpr std::uint64_t kNone = std::numeric_limits<std::uint64_t>::max();
// Offsets of the fields every version keeps: magic, version, the file's size.
constexpr std::size_t kVersionOffset = 9, kSizeOffset = 13;
// magic, version, size; camera (2 i32, 9 f64); bf; levels, scale; vocabulary (2 u64); next ids (3 u64, u32);
// counts (3 u64).
constexpr std::size_t kHeaderBytes = 9 + 4 + 8 + (8 + 9 * 8) + 8 + (4 + 8) + 16 + (24 + 4) + 24;
constexpr std::size_t kChecksumBytes = 8;
// The smallest record of each kind (all its variable-length parts empty): the bound on a count.
constexpr std::size_t kPoseBytes = 12 * 8;
constexpr std::size_t kKeyFrameMinBytes =
    8 + 8 + 8 + 1 + 4 + 4 + 1 + 1 + 2 * kPoseBytes + 8 + 4 + 4 + 4 + 1 + 4 + 4 + 4 + 4 + 4;
constexpr std::size_t kKeyPointBytes =
    7 * 4 + 2 * 4 + 32;  // x y size angle response octave class_id depth u_right, descriptor
constexpr std::size_t kLineBytes = 7 * 4 + 10 * 4 + 1 + 6 * 8 + 4;
constexpr std::size_t kPointMinBytes = 3 * 8 + 3 * 8 + 3 + 3 * 4 + 4;
constexpr std::size_t kMapLineMinBytes = 2 * 8 + 6 * 8 + 4 + 2 * 4 + 4;
constexpr std::size_t kObservationBytes = 8 + 4;

std::uint64_t storedU64(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(b[at + i]) << (8 * i);
  return v;
}

void writeHeader(BinaryWriter& w, const MapFileHeader& h) {
  w.i32(h.width);
  w.i32(h.height);
  for (double v : {h.fx, h.fy, h.cx, h.cy}) w.f64(v);
  for (double v : h.distortion) w.f64(v);
  w.f64(h.bf);
  w.i32(h.orb_levels);
  w.f64(h.orb_scale_factor);
  w.u64(h.vocabulary_words);
  w.u64(h.vocabulary_fingerprint);
}

MapFileHeader readHeader(BoundedReader& r) {
  MapFileHeader h;
  h.width = r.i32();
  h.height = r.i32();
  h.fx = r.f64(), h.fy = r.f64(), h.cx = r.f64(), h.cy = r.f64();
  for (double& v : h.distortion) v = r.f64();
  h.bf = r.f64();
  h.orb_levels = r.i32();
  h.orb_scale_factor = r.f64();
  h.vocabulary_words = r.u64();
  h.vocabulary_fingerprint = r.u64();
  return h;
}

bool same(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max({1.0, std::abs(a), std::abs(b)}); }

std::string describeCamera(const MapFileHeader& h) {
  return fmt::format("{}x{}, fx {} fy {} cx {} cy {}, distortion {} {} {} {} {}", h.width, h.height, h.fx, h.fy, h.cx,
                     h.cy, h.distortion[0], h.distortion[1], h.distortion[2], h.distortion[3], h.distortion[4]);
}

// The map only fits the camera, depth model, pyramid and vocabulary it was made with.
void checkCompatible(const fs::path& file, const MapFileHeader& m, const MapFileHeader& e, bool can_transform) {
  bool camera = m.width == e.width && m.height == e.height && same(m.fx, e.fx) && same(m.fy, e.fy) &&
                same(m.cx, e.cx) && same(m.cy, e.cy);
  for (int k = 0; k < 5; ++k) camera = camera && same(m.distortion[k], e.distortion[k]);
  if (!camera)
    throw InputError(file, 0,
                     fmt::format("the map was made with another camera ({}); this run's camera is {}: load it "
                                 "with the camera settings it was made with",
                                 describeCamera(m), describeCamera(e)));
  if (!same(m.bf, e.bf))
    throw InputError(file, 0,
                     fmt::format("the map was made with a virtual baseline bf = {} px, this run's is {} "
                                 "(virtual_baseline_m x fx)",
                                 m.bf, e.bf));
  if (m.orb_levels != e.orb_levels || !same(m.orb_scale_factor, e.orb_scale_factor))
    throw InputError(file, 0,
                     fmt::format("the map was made with an ORB pyramid of {} levels at scale {}, this run's "
                                 "has {} levels at scale {} (orb.levels, orb.scale_factor)",
                                 m.orb_levels, m.orb_scale_factor, e.orb_levels, e.orb_scale_factor));
  if (m.vocabulary_words == 0 && e.vocabulary_words > 0 && can_transform) return;  // bags of words made on load
  if (m.vocabulary_words != e.vocabulary_words || m.vocabulary_fingerprint != e.vocabulary_fingerprint)
    throw InputError(
        file, 0,
        fmt::format("the map was made with another vocabulary ({} words, fingerprint {:016x}); "
                    "this run's has {} words (fingerprint {:016x}): its bags of words do not "
                    "compare",
                    m.vocabulary_words, m.vocabulary_fingerprint, e.vocabulary_words, e.vocabulary_fingerprint));
}

void writeKeyFrame(BinaryWriter& w, const KeyFrame& kf, const std::set<std::uint64_t>& ids,
                   const std::set<const MapPoint*>& points, const std::set<const MapLine*>& lines) {
  auto idOf = [&](const KeyFrame* k) { return k && ids.count(k->id) ? k->id : kNone; };
  w.u64(kf.id);
  w.u64(kf.frame_id);
  w.f64(kf.timestamp);
  w.u8(kf.mode == FeatureMode::PointLine ? 1 : 0);
  w.f32(kf.dynamic_fraction);
  w.i32(kf.mapId());
  w.u8(kf.isAnchor() ? 1 : 0);
  const bool bad = kf.isBad();
  w.u8(bad ? 1 : 0);
  w.pose(kf.pose());
  w.pose(bad ? kf.poseRelativeToParent() : Eigen::Isometry3d::Identity());
  w.u64(idOf(kf.parent()));
  std::vector<std::uint64_t> children;
  for (const KeyFrame* c : kf.children())
    if (idOf(c) != kNone) children.push_back(c->id);
  w.count(children.size());
  for (auto c : children) w.u64(c);
  std::vector<std::pair<std::uint64_t, int>> connections;
  for (KeyFrame* c : kf.covisible())
    if (idOf(c) != kNone) connections.emplace_back(c->id, kf.weight(c));
  std::sort(connections.begin(), connections.end());
  w.count(connections.size());
  for (auto [id, weight] : connections) w.u64(id), w.i32(weight);
  // A culled keyframe is out of the graphs for good: only its place in the spanning tree (and the trajectory) counts,
  // so its measurements are left out (they were 60 % of a 30 s map's bytes).
  const std::size_t n = bad ? 0 : kf.keys.size();
  w.count(n);
  for (std::size_t i = 0; i < n; ++i) {
    const cv::KeyPoint& k = kf.keys[i];
    for (float v : {k.pt.x, k.pt.y, k.size, k.angle, k.response}) w.f32(v);
    w.i32(k.octave);
    w.i32(k.class_id);
    w.f32(kf.depth[i]);
    w.f32(kf.u_right[i]);
  }
  for (std::size_t i = 0; i < n; ++i) w.bytes(kf.descriptors.ptr(static_cast<int>(i)), 32);
  const bool colours = n > 0 && !kf.colours.empty();
  w.u8(colours ? 1 : 0);
  if (colours)
    for (const auto& c : kf.colours) w.bytes(&c[0], 3);
  const std::vector<LineFeature> no_lines;
  const std::vector<LineFeature>& lines_of = bad ? no_lines : kf.lines;
  w.count(lines_of.size());
  for (const LineFeature& l : lines_of) {
    for (float v : {l.s.x, l.s.y, l.e.x, l.e.y, l.length, l.angle, l.response}) w.f32(v);
    for (const auto& p : l.raw_samples) w.f32(p.x), w.f32(p.y);
    w.u8(l.has_3d ? 1 : 0);
    w.vec3(l.Pc_s);
    w.vec3(l.Pc_e);
    w.i32(l.depth_samples);
  }
  const BowVector no_bow;
  const FeatureVector no_features;
  w.count((bad ? no_bow : kf.bow).size());
  for (const auto& [word, weight] : bad ? no_bow : kf.bow) w.u32(word), w.f64(weight);
  w.count((bad ? no_features : kf.bow_features).size());
  for (const auto& [node, indices] : bad ? no_features : kf.bow_features) {
    w.u32(node);
    w.count(indices.size());
    for (auto i : indices) w.u32(i);
  }
  // The keyframe's own side of its associations (the points and lines keep theirs: the two may differ, e.g. where
  // tracking matched one point to two keypoints, and both are restored as they are). A culled keyframe's no longer
  // count: none are written.
  std::vector<std::pair<std::uint32_t, std::uint64_t>> point_links, line_links;
  if (!bad) {
    const auto mp = kf.mapPoints();
    for (std::size_t i = 0; i < mp.size(); ++i)
      if (mp[i] && points.count(mp[i].get())) point_links.emplace_back(static_cast<std::uint32_t>(i), mp[i]->id);
    const auto ml = kf.mapLines();
    for (std::size_t i = 0; i < ml.size(); ++i)
      if (ml[i] && lines.count(ml[i].get())) line_links.emplace_back(static_cast<std::uint32_t>(i), ml[i]->id);
  }
  for (const auto* links : {&point_links, &line_links}) {
    w.count(links->size());
    for (auto [index, id] : *links) w.u32(index), w.u64(id);
  }
}

void writeObservations(BinaryWriter& w, const Observations& obs, const std::set<std::uint64_t>& ids) {
  std::vector<std::pair<std::uint64_t, std::size_t>> kept;
  for (const auto& [kf, index] : obs)
    if (ids.count(kf->id)) kept.emplace_back(kf->id, index);
  w.count(kept.size());
  for (auto [id, index] : kept) w.u64(id), w.u32(static_cast<std::uint32_t>(index));
}

// What a keyframe record names of other keyframes, resolved once they are all read.
struct KeyFrameLinks {
  std::uint64_t parent = kNone;
  std::vector<std::uint64_t> children;
  std::vector<std::pair<std::uint64_t, int>> connections;
  std::vector<std::pair<std::uint32_t, std::uint64_t>> points, lines;  // keypoint / line index -> id
};

struct Counters {
  std::uint64_t keyframe = 0, point = 0, line = 0;
  int map = 0;
};

KeyFramePtr readKeyFrame(BoundedReader& r, const SensorModel* sensor, const Counters& next, std::uint64_t words,
                         const BowTransform& transform, KeyFrameLinks& links) {
  KeyFrameData d;
  d.sensor = sensor;
  d.id = r.u64();
  if (d.id >= next.keyframe)
    r.fail(fmt::format("keyframe id {} is not below the next keyframe id {}", d.id, next.keyframe));
  d.frame_id = r.u64();
  d.timestamp = r.f64();
  const std::uint8_t mode = r.u8();
  if (mode > 1) r.fail(fmt::format("feature mode {}, expected 0 (points) or 1 (points and lines)", mode));
  d.mode = mode == 1 ? FeatureMode::PointLine : FeatureMode::Point;
  d.dynamic_fraction = r.f32();
  d.map_id = r.i32();
  if (d.map_id < 0 || d.map_id >= next.map) r.fail(fmt::format("map id {} is not in [0, {})", d.map_id, next.map));
  d.anchor = r.flag();
  d.bad = r.flag();
  d.T_cw = r.pose();
  d.T_cp = r.pose();
  links.parent = r.u64();
  links.children.resize(r.count("children", 8));
  for (auto& c : links.children) c = r.u64();
  links.connections.resize(r.count("covisibility links", 12));
  for (auto& [id, weight] : links.connections) {
    id = r.u64();
    weight = r.i32();
    if (weight < 0) r.fail(fmt::format("covisibility weight {} with keyframe {}, expected >= 0", weight, id));
  }
  const std::size_t n = r.count("keypoints", kKeyPointBytes);
  d.keys.resize(n);
  d.depth.resize(n);
  d.u_right.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    cv::KeyPoint& k = d.keys[i];
    k.pt.x = r.pixel(), k.pt.y = r.pixel(), k.size = r.f32(), k.angle = r.f32(), k.response = r.f32();
    k.octave = r.i32();
    if (k.octave < 0 || k.octave >= sensor->levels)
      r.fail(fmt::format("keypoint {} is at pyramid level {}, expected 0 to {}", i, k.octave, sensor->levels - 1));
    k.class_id = r.i32();
    d.depth[i] = r.f32();
    d.u_right[i] = r.f32();
  }
  d.descriptors = cv::Mat(static_cast<int>(n), 32, CV_8U);
  for (std::size_t i = 0; i < n; ++i) r.bytes(d.descriptors.ptr(static_cast<int>(i)), 32);
  if (r.flag()) {
    d.colours.resize(n);
    for (auto& c : d.colours) r.bytes(&c[0], 3);
  }
  d.lines.resize(r.count("lines", kLineBytes));
  for (LineFeature& l : d.lines) {
    l.s.x = r.pixel(), l.s.y = r.pixel(), l.e.x = r.pixel(), l.e.y = r.pixel();
    l.length = r.f32(), l.angle = r.f32(), l.response = r.f32();
    for (auto& p : l.raw_samples) p.x = r.pixel(), p.y = r.pixel();
    l.has_3d = r.flag();
    l.Pc_s = r.vec3();
    l.Pc_e = r.vec3();
    l.depth_samples = r.i32();
  }
  const std::size_t bow_words = r.count("bag-of-words entries", 12);
  for (std::size_t k = 0; k < bow_words; ++k) {
    const WordId word = r.u32();
    const double weight = r.f64();
    if (word >= words) r.fail(fmt::format("word {} of the bag of words, the vocabulary has {}", word, words));
    if (!d.bow.empty() && word <= d.bow.rbegin()->first) r.fail("the bag of words is not in ascending word order");
    if (weight < 0) r.fail("a bag-of-words weight is negative");
    d.bow.emplace_hint(d.bow.end(), word, weight);
  }
  const std::size_t nodes = r.count("direct-index nodes", 8);
  for (std::size_t k = 0; k < nodes; ++k) {
    const NodeId node = r.u32();
    if (!d.bow_features.empty() && node <= d.bow_features.rbegin()->first)
      r.fail("the direct index is not in ascending node order");
    std::vector<std::uint32_t>& indices = d.bow_features[node];
    indices.resize(r.count("direct-index keypoints", 4));
    for (auto& i : indices) {
      i = r.u32();
      if (i >= n) r.fail(fmt::format("the direct index names keypoint {} of {}", i, n));
    }
  }
  auto readLinks = [&](std::vector<std::pair<std::uint32_t, std::uint64_t>>& v, std::size_t size, const char* what) {
    v.resize(r.count(what, 12));
    for (std::size_t k = 0; k < v.size(); ++k) {
      v[k].first = r.u32();
      v[k].second = r.u64();
      if (v[k].first >= size) r.fail(fmt::format("{} at index {} of {}", what, v[k].first, size));
      if (k > 0 && v[k].first <= v[k - 1].first) r.fail(fmt::format("{} not in ascending index order", what));
    }
  };
  readLinks(links.points, n, "map point links");
  readLinks(links.lines, d.lines.size(), "map line links");
  if (words == 0 && transform && n > 0) transform(d.descriptors, d.bow, d.bow_features);
  try {
    return std::make_shared<KeyFrame>(std::move(d));
  } catch (const std::invalid_argument& e) {
    r.fail(e.what());
  }
}

// The keyframe an observation names; its keypoint (or line) index must be in range.
KeyFrame* observer(BoundedReader& r, const std::map<std::uint64_t, KeyFramePtr>& kfs, std::uint64_t id,
                   std::size_t index, bool line) {
  auto it = kfs.find(id);
  if (it == kfs.end()) r.fail(fmt::format("observed by keyframe {}, which is not in the file", id));
  KeyFrame* kf = it->second.get();
  const std::size_t size = line ? kf->lines.size() : kf->size();
  if (index >= size)
    r.fail(fmt::format("observed as {} {} of keyframe {}, which has {}", line ? "line" : "keypoint", index, id, size));
  return kf;
}

MapPointPtr readPoint(BoundedReader& r, const std::map<std::uint64_t, KeyFramePtr>& kfs, const Counters& next) {
  const std::uint64_t id = r.u64(), first = r.u64(), reference = r.u64();
  if (id >= next.point) r.fail(fmt::format("map point id {} is not below the next point id {}", id, next.point));
  if (first >= next.keyframe) r.fail(fmt::format("first keyframe {} is not below the next keyframe id", first));
  const Eigen::Vector3d position = r.vec3();
  cv::Vec3b colour;
  r.bytes(&colour[0], 3);
  const int visible = r.i32(), found = r.i32(), dynamic = r.i32();
  if (visible < 1 || found < 0 || dynamic < 0)
    r.fail(fmt::format("counts visible {} found {} dynamic {}, expected >= 1, >= 0, >= 0", visible, found, dynamic));
  KeyFrame* ref = nullptr;
  if (reference != kNone) {
    auto it = kfs.find(reference);
    if (it == kfs.end()) r.fail(fmt::format("reference keyframe {} is not in the file", reference));
    ref = it->second.get();
  }
  auto p = std::make_shared<MapPoint>(id, first, position, ref);
  p->setColour(colour);
  p->restoreCounts(visible, found, dynamic);
  const std::size_t n = r.count("observations", kObservationBytes);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint64_t kf_id = r.u64();
    const std::size_t index = r.u32();
    KeyFrame* kf = observer(r, kfs, kf_id, index, false);
    if (p->observedBy(kf)) r.fail(fmt::format("keyframe {} observes it twice", kf_id));
    p->addObservation(kf, index);
  }
  // The reference keyframe is one of the observers (MapPoint keeps it so); updateNormalAndDepth relies on it.
  if (n == 0 ? ref != nullptr : (!ref || !p->observedBy(ref)))
    r.fail(fmt::format("reference keyframe {} does not observe the point", reference));
  return p;
}

MapLinePtr readLine(BoundedReader& r, const std::map<std::uint64_t, KeyFramePtr>& kfs, const Counters& next) {
  const std::uint64_t id = r.u64(), first = r.u64();
  if (id >= next.line) r.fail(fmt::format("map line id {} is not below the next line id {}", id, next.line));
  if (first >= next.keyframe) r.fail(fmt::format("first keyframe {} is not below the next keyframe id", first));
  const Eigen::Vector3d start = r.vec3(), end = r.vec3();
  const float response = r.f32();
  const int visible = r.i32(), found = r.i32();
  if (visible < 1 || found < 0) r.fail(fmt::format("counts visible {} found {}, expected >= 1, >= 0", visible, found));
  auto l = std::make_shared<MapLine>(id, start, end, first, response);
  l->restoreCounts(visible, found);
  const std::size_t n = r.count("observations", kObservationBytes);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint64_t kf_id = r.u64();
    const std::size_t index = r.u32();
    KeyFrame* kf = observer(r, kfs, kf_id, index, true);
    if (l->observedBy(kf)) r.fail(fmt::format("keyframe {} observes it twice", kf_id));
    l->addObservation(kf, index);
  }
  return l;
}

// Covisibility and the spanning tree, once every keyframe exists; the tree must have no cycle (resolvedPose and
// loop correction walk it).
void linkKeyFrames(BoundedReader& r, const std::map<std::uint64_t, KeyFramePtr>& kfs,
                   const std::map<std::uint64_t, KeyFrameLinks>& links) {
  auto find = [&](std::uint64_t owner, std::uint64_t id, const char* what) {
    auto it = kfs.find(id);
    if (it == kfs.end() || id == owner)
      r.fail(fmt::format("keyframe {} names keyframe {} as its {}, which is {}", owner, id, what,
                         id == owner ? "itself" : "not in the file"));
    return it->second.get();
  };
  for (const auto& [id, l] : links) {
    KeyFrame* kf = kfs.at(id).get();
    if (l.parent != kNone) kf->setParent(find(id, l.parent, "parent"));
    for (auto c : l.children) kf->addChild(find(id, c, "child"));
    for (auto [other, weight] : l.connections) kf->addConnection(find(id, other, "covisible keyframe"), weight);
  }
  std::map<const KeyFrame*, int> state;  // 1: on the current path, 2: reaches a root
  for (const auto& [id, kf] : kfs) {
    std::vector<const KeyFrame*> path;
    const KeyFrame* k = kf.get();
    while (k && state[k] == 0) {
      state[k] = 1;
      path.push_back(k);
      k = k->parent();
    }
    if (k && state[k] == 1) r.fail(fmt::format("the spanning tree has a cycle through keyframe {}", k->id));
    for (const KeyFrame* p : path) state[p] = 2;
  }
}

}  // namespace

MapFileInfo saveMapFile(const fs::path& file, const Map& map, const MapFileHeader& header) {
  const auto keyframes = map.allKeyFrames();
  std::vector<MapPointPtr> points;
  for (auto& p : map.mapPoints())
    if (!p->isBad()) points.push_back(p);
  std::vector<MapLinePtr> lines;
  for (auto& l : map.mapLines())
    if (!l->isBad()) lines.push_back(l);
  std::set<std::uint64_t> ids, observers;  // every keyframe; those not culled (a culled one observes nothing)
  for (const auto& kf : keyframes) {
    ids.insert(kf->id);
    if (!kf->isBad()) observers.insert(kf->id);
  }
  std::set<const MapPoint*> point_set;
  for (const auto& p : points) point_set.insert(p.get());
  std::set<const MapLine*> line_set;
  for (const auto& l : lines) line_set.insert(l.get());
  MapFileInfo info;
  info.file = file;
  info.header = header;
  BinaryWriter w;
  w.bytes(kMagic, sizeof kMagic);
  w.u32(kMapFileVersion);
  w.u64(0);  // the file's size, set below
  writeHeader(w, header);
  w.u64(map.peekNextKeyFrameId());
  w.u64(map.peekNextMapPointId());
  w.u64(map.peekNextMapLineId());
  w.i32(map.mapsCreated());
  w.u64(keyframes.size());
  w.u64(points.size());
  w.u64(lines.size());
  if (w.out.size() != kHeaderBytes) throw std::logic_error("map file: header size");
  for (const auto& kf : keyframes) {
    writeKeyFrame(w, *kf, ids, point_set, line_set);
    (kf->isBad() ? info.keyframes_culled : info.keyframes)++;
  }
  for (const auto& p : points) {
    const Observations obs = p->observations();
    const KeyFrame* ref = p->reference();
    // The reference is an observer, as MapPoint keeps it (the first one otherwise, as eraseObservation picks).
    std::uint64_t ref_id = kNone;
    for (const auto& [kf, index] : obs)
      if (observers.count(kf->id) && (ref_id == kNone || kf == ref)) ref_id = kf->id;
    w.u64(p->id);
    w.u64(p->first_keyframe_id);
    w.u64(ref_id);
    w.vec3(p->position());
    const cv::Vec3b c = p->colour();
    w.bytes(&c[0], 3);
    w.i32(p->visibleCount());
    w.i32(p->foundCount());
    w.i32(p->dynamicCount());
    writeObservations(w, obs, observers);
  }
  for (const auto& l : lines) {
    w.u64(l->id);
    w.u64(l->first_keyframe_id);
    w.vec3(l->start());
    w.vec3(l->end());
    w.f32(l->response());
    w.i32(l->visibleCount());
    w.i32(l->foundCount());
    writeObservations(w, l->observations(), observers);
  }
  const std::uint64_t size = w.out.size() + kChecksumBytes;
  for (int k = 0; k < 8; ++k) w.out[kSizeOffset + k] = static_cast<char>(size >> (8 * k));
  w.u64(fnv1a64(w.out.data(), w.out.size()));
  writeFileAtomically(file, w.out);
  info.bytes = w.out.size();
  info.points = points.size();
  info.lines = lines.size();
  return info;
}

MapFileInfo loadMapFile(const fs::path& file, Map& map, const SensorModel* sensor, const MapFileHeader& expected,
                        const BowTransform& transform) {
  if (!map.allKeyFrames().empty() || map.mapPointCount() > 0 || map.mapLineCount() > 0)
    throw std::logic_error("loadMapFile: the map is not empty");
  if (!sensor) throw std::logic_error("loadMapFile: no sensor");
  const std::vector<std::uint8_t> b = readFileBytes(file, "map file");
  if (b.size() < sizeof kMagic || std::memcmp(b.data(), kMagic, sizeof kMagic) != 0)
    throw InputError(file, 0, "not an ilslam map file (expected the bytes \"ILSLAMMAP\" at its start)");
  if (b.size() < kSizeOffset)
    throw InputError(file, 0,
                     fmt::format("truncated map file: {} bytes, the header alone needs {}", b.size(),
                                 kHeaderBytes + kChecksumBytes));
  std::uint32_t version = 0;
  for (int k = 0; k < 4; ++k) version |= static_cast<std::uint32_t>(b[kVersionOffset + k]) << (8 * k);
  if (version != kMapFileVersion)
    throw InputError(file, 0,
                     fmt::format("map file format version {}, this build reads version {} (save the map "
                                 "again with this build, or load it with the build that wrote it)",
                                 version, kMapFileVersion));
  if (b.size() < kHeaderBytes + kChecksumBytes)
    throw InputError(file, 0,
                     fmt::format("truncated map file: {} bytes, the header alone needs {}", b.size(),
                                 kHeaderBytes + kChecksumBytes));
  const std::uint64_t promised = storedU64(b, kSizeOffset);
  if (b.size() < promised)
    throw InputError(
        file, 0,
        fmt::format("truncated map file: {} bytes, its header says {} (an interrupted copy?)", b.size(), promised));
  if (b.size() > promised)
    throw InputError(
        file, 0,
        fmt::format("{} unexpected bytes after the map file's {} (its header's size)", b.size() - promised, promised));
  const std::size_t end = b.size() - kChecksumBytes;
  const std::uint64_t stored = storedU64(b, end), computed = fnv1a64(b.data(), end);
  if (stored != computed)
    throw InputError(file, 0,
                     fmt::format("checksum mismatch: the map file is corrupt (stored {:016x}, computed "
                                 "{:016x})",
                                 stored, computed));
  BoundedReader r(file, b, end);
  r.setKind("map file");
  r.skip(kSizeOffset + 8);
  MapFileInfo info;
  info.file = file;
  info.bytes = b.size();
  info.header = readHeader(r);
  checkCompatible(file, info.header, expected, static_cast<bool>(transform));
  Counters next;
  next.keyframe = r.u64();
  next.point = r.u64();
  next.line = r.u64();
  next.map = r.i32();
  if (next.map < 1) r.fail(fmt::format("next map id {}, expected >= 1", next.map));
  const std::uint64_t n_kf = r.u64(), n_points = r.u64(), n_lines = r.u64();
  if (n_kf > r.left() / kKeyFrameMinBytes || n_points > r.left() / kPointMinBytes ||
      n_lines > r.left() / kMapLineMinBytes)
    r.fail(fmt::format("{} keyframes, {} points and {} lines do not fit in the {} bytes left", n_kf, n_points, n_lines,
                       r.left()));
  // The vocabulary the bags of words index: the file's (it matches this run's, or is none).
  const std::uint64_t words = info.header.vocabulary_words;
  std::map<std::uint64_t, KeyFramePtr> kfs;
  std::map<std::uint64_t, KeyFrameLinks> links;
  for (std::uint64_t k = 0; k < n_kf; ++k) {
    r.setContext(fmt::format(" (keyframe record {} of {})", k + 1, n_kf));
    KeyFrameLinks l;
    KeyFramePtr kf = readKeyFrame(r, sensor, next, words, transform, l);
    if (!kfs.emplace(kf->id, kf).second) r.fail(fmt::format("keyframe id {} appears twice", kf->id));
    links.emplace(kf->id, std::move(l));
  }
  r.setContext(" (covisibility and spanning tree)");
  linkKeyFrames(r, kfs, links);
  std::vector<MapPointPtr> points;
  std::set<std::uint64_t> point_ids;
  for (std::uint64_t k = 0; k < n_points; ++k) {
    r.setContext(fmt::format(" (map point record {} of {})", k + 1, n_points));
    points.push_back(readPoint(r, kfs, next));
    if (!point_ids.insert(points.back()->id).second)
      r.fail(fmt::format("map point id {} appears twice", points.back()->id));
  }
  std::vector<MapLinePtr> lines;
  std::set<std::uint64_t> line_ids;
  for (std::uint64_t k = 0; k < n_lines; ++k) {
    r.setContext(fmt::format(" (map line record {} of {})", k + 1, n_lines));
    lines.push_back(readLine(r, kfs, next));
    if (!line_ids.insert(lines.back()->id).second)
      r.fail(fmt::format("map line id {} appears twice", lines.back()->id));
  }
  r.setContext(" (keyframes' map point and line links)");
  {
    std::map<std::uint64_t, MapPointPtr> point_by_id;
    for (const auto& p : points) point_by_id.emplace(p->id, p);
    std::map<std::uint64_t, MapLinePtr> line_by_id;
    for (const auto& l : lines) line_by_id.emplace(l->id, l);
    for (const auto& [id, l] : links) {
      KeyFrame* kf = kfs.at(id).get();
      for (auto [index, point] : l.points) {
        auto it = point_by_id.find(point);
        if (it == point_by_id.end())
          r.fail(fmt::format("keyframe {} links map point {}, which is not in the file", id, point));
        kf->addMapPoint(it->second, index);
      }
      for (auto [index, line] : l.lines) {
        auto it = line_by_id.find(line);
        if (it == line_by_id.end())
          r.fail(fmt::format("keyframe {} links map line {}, which is not in the file", id, line));
        kf->addMapLine(it->second, index);
      }
    }
  }
  r.setContext("");
  if (r.left() > 0) r.fail(fmt::format("{} bytes after the last record", r.left()));

  // Everything checked: into the map.
  for (const auto& [id, kf] : kfs) {
    map.addKeyFrame(kf);
    if (kf->isBad()) map.eraseKeyFrame(kf), ++info.keyframes_culled;
    else ++info.keyframes;
  }
  for (const auto& p : points) {
    p->updateNormalAndDepth();
    p->updateDescriptor();
    map.addMapPoint(p);
  }
  for (const auto& l : lines) map.addMapLine(l);
  map.reserveIds(next.keyframe, next.point, next.line, next.map);
  info.points = points.size();
  info.lines = lines.size();
  return info;
}

void resealMapFileBytes(std::vector<std::uint8_t>& b) {
  if (b.size() < kHeaderBytes + kChecksumBytes) return;
  const std::uint64_t size = b.size();
  for (int k = 0; k < 8; ++k) b[kSizeOffset + k] = static_cast<std::uint8_t>(size >> (8 * k));
  const std::uint64_t h = fnv1a64(b.data(), b.size() - kChecksumBytes);
  for (int k = 0; k < 8; ++k) b[b.size() - kChecksumBytes + k] = static_cast<std::uint8_t>(h >> (8 * k));
}

}  // namespace ilslam
