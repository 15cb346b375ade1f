// Map files (src/map/map_file, System::saveMap / load_map, docs/slam.md "Map files"): an exact round trip of a real
// map, every kind of bad file refused with an InputError naming the file (never a crash), localisation only in a
// loaded map, and mapping that goes on into one.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "dynamic/detections_file.hpp"
#include "eval/ate.hpp"
#include "helpers/map_header.hpp"
#include "helpers/rendered_sequence.hpp"
#include "helpers/sensor.hpp"
#include "helpers/sim_boxes.hpp"
#include "helpers/temp_dir.hpp"
#include "io/errors.hpp"
#include "io/trajectory_io.hpp"
#include "map/map_file.hpp"
#include "system_impl.hpp"

using namespace ilslam;
namespace fs = std::filesystem;

namespace {

// Localisation in the map of the same sequence is no worse than the mapping run by more than this. Measured on this
// test's 2 s: mapping 3.58 mm, localisation 5.23 mm (+1.65 mm: pose-only estimates against the final map jitter by a
// few mm from frame to frame where the mapping run's frames ride on their keyframes); on 30 s of walking_xyz the
// localisation run is the better one (docs/slam.md "Map files").
constexpr double kLocalisationAteMargin = 0.002;  // m

const fs::path& vocabularyFile() {
  static const fs::path v = fs::path(ILSLAM_SOURCE_DIR) / "vocab" / "ilslam_orb_vocab.bin";
  return v;
}

SystemSettings mappingSettings() {
  SystemSettings s;
  s.deterministic = true;
  s.vocabulary = vocabularyFile();
  return s;
}

std::vector<std::uint8_t> readBytes(const fs::path& p) {
  const std::string s = test::readFile(p);
  return std::vector<std::uint8_t>(s.begin(), s.end());
}

void writeBytes(const fs::path& p, const std::vector<std::uint8_t>& b) {
  std::ofstream(p, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// 2 s of walking_xyz mapped once (deterministic, the sim's boxes as detections) and saved; the system is kept (shut
// down) so that tests can compare its map with loaded ones.
struct MappedSequence {
  fs::path sequence;
  test::TempDir dir;
  fs::path file;
  std::unique_ptr<System> system;
  double ate = 0;
  MapFileInfo saved;
};

double trackAll(System& system, const fs::path& seq, std::size_t first = 0, std::size_t end = 0) {
  const auto ds = TumDataset::open(seq);
  const auto detections = DetectionsFile::read(seq / "detections.txt");
  if (end == 0) end = ds.size();
  for (std::size_t i = first; i < end; ++i) test::trackWithSimBoxes(system, ds, detections, i);
  system.shutdown();
  return computeAte(readTrajectory(seq / "groundtruth.txt"), system.cameraTrajectory()).stats.rmse;
}

const MappedSequence& mapped() {
  static const std::unique_ptr<MappedSequence> m = [] {
    auto made = std::make_unique<MappedSequence>();
    MappedSequence& r = *made;
    r.sequence = test::renderedSequence("walking_xyz", 2.0);
    r.file = r.dir.path() / "walking_xyz.ilmap";
    r.system = std::make_unique<System>(mappingSettings());
    r.ate = trackAll(*r.system, r.sequence);
    r.saved = r.system->saveMap(r.file);
    return made;
  }();
  return *m;
}

// The message of the InputError that loading `file` gives ("" when it loads; another exception is a failure).
std::string loadError(const fs::path& file, const SensorModel* sensor, const MapFileHeader& expected) {
  Map map;
  try {
    loadMapFile(file, map, sensor, expected);
  } catch (const InputError& e) {
    EXPECT_EQ(map.allKeyFrames().size(), 0u) << "a refused file leaves the map empty";
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
    return e.what();
  }
  return "";
}

// A small map made by hand: 3 keyframes (the middle one culled), 5 points, 1 line, BoW, both feature modes.
struct TinyMap {
  SensorModel sensor = test::fr3Sensor();
  Map map;
  MapFileHeader header = test::tinyMapHeader(sensor);
  TinyMap() {
    std::vector<KeyFramePtr> kfs;
    for (int k = 0; k < 3; ++k) {
      KeyFrameData d;
      d.id = static_cast<std::uint64_t>(k);
      d.frame_id = 10u * k;
      d.timestamp = 100.0 + k;
      d.sensor = &sensor;
      d.mode = k == 2 ? FeatureMode::PointLine : FeatureMode::Point;
      for (int i = 0; i < 6; ++i) {
        d.keys.emplace_back(cv::Point2f(50.f + 90 * i, 60.f + 70 * i), 31.f, 10.f * i, 20.f + i, i % 3);
        d.depth.push_back(i == 5 ? -1.f : 1.0f + 0.1f * i);
        d.u_right.push_back(i == 5 ? -1.f : d.keys.back().pt.x - static_cast<float>(sensor.bf / d.depth.back()));
        d.colours.emplace_back(10 * i, 20 * k, 30);
      }
      d.descriptors = cv::Mat(6, 32, CV_8U);
      cv::RNG rng(1 + k);  // its own stream: the same bytes whatever ran before (the fuzz seed is compared)
      rng.fill(d.descriptors, cv::RNG::UNIFORM, 0, 256);
      if (k == 2) {
        LineFeature l;
        l.s = {10, 20}, l.e = {200, 220}, l.length = 276, l.angle = 0.8f, l.response = 30;
        l.raw_samples = segmentSamples(l.s, l.e);
        l.has_3d = true, l.Pc_s = {0.1, 0.2, 1.5}, l.Pc_e = {0.5, 0.6, 1.7}, l.depth_samples = 5;
        d.lines.push_back(l);
      }
      d.bow = {{3, 0.25}, {17, 0.5}, {99, 0.25}};
      d.bow_features = {{1, {0, 2, 4}}, {7, {1, 3, 5}}};
      d.dynamic_fraction = 0.1f * k;
      d.T_cw.translation() = Eigen::Vector3d(0.1 * k, 0, 0);
      d.anchor = k == 0;
      kfs.push_back(std::make_shared<KeyFrame>(std::move(d)));
      map.addKeyFrame(kfs.back());
      map.nextKeyFrameId();
    }
    for (int i = 0; i < 5; ++i) {
      auto p =
          std::make_shared<MapPoint>(map.nextMapPointId(), Eigen::Vector3d(0.1 * i, 0.2, 1.0 + 0.1 * i), kfs[0].get());
      for (int k : {0, 2}) {
        p->addObservation(kfs[k].get(), i);
        kfs[k]->addMapPoint(p, i);
      }
      p->setColour({1, 2, 3});
      p->updateDescriptor();
      p->updateNormalAndDepth();
      map.addMapPoint(p);
    }
    auto l = std::make_shared<MapLine>(map.nextMapLineId(), Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 0, 1), 2, 30);
    l->addObservation(kfs[2].get(), 0);
    kfs[2]->addMapLine(l, 0);
    map.addMapLine(l);
    kfs[1]->setParent(kfs[0].get()), kfs[0]->addChild(kfs[1].get());
    kfs[2]->setParent(kfs[0].get()), kfs[0]->addChild(kfs[2].get());
    kfs[0]->updateConnections();
    kfs[2]->updateConnections();
    kfs[1]->setBad();  // the culled one: its pose relative to its parent is kept
    map.eraseKeyFrame(kfs[1]);
  }
};

}  // namespace

// A real map (2 s of walking_xyz) saved and loaded into a fresh map gives back every keyframe, point and line, the
// graphs and counters exactly; saving the loaded map again gives the same bytes.
TEST(MapFile, RoundTripOfARealMapIsExact) {
  ASSERT_TRUE(fs::is_regular_file(vocabularyFile())) << vocabularyFile();
  const auto& m = mapped();
  const Map& live = systemMap(*m.system);
  ASSERT_GT(live.keyFrameCount(), 3u);
  const SensorModel* sensor = live.keyFrames().front()->sensor;
  Map loaded;
  const MapFileInfo info = loadMapFile(m.file, loaded, sensor, m.system->mapFileHeader());
  std::printf("walking_xyz 2 s: %zu keyframes (%zu culled), %zu points, %zu lines, %.2f MB\n", info.keyframes,
              info.keyframes_culled, info.points, info.lines, info.bytes / 1e6);
  EXPECT_EQ(info.bytes, m.saved.bytes);
  EXPECT_EQ(info.keyframes, live.keyFrameCount());

  const auto a = live.allKeyFrames(), b = loaded.allKeyFrames();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(loaded.keyFrameCount(), live.keyFrameCount());
  auto id = [](const KeyFrame* k) { return k ? static_cast<long long>(k->id) : -1LL; };
  for (std::size_t k = 0; k < a.size(); ++k) {
    const KeyFrame &x = *a[k], &y = *b[k];
    SCOPED_TRACE("keyframe " + std::to_string(x.id));
    ASSERT_EQ(x.id, y.id);
    EXPECT_EQ(x.frame_id, y.frame_id);
    EXPECT_EQ(x.timestamp, y.timestamp);
    EXPECT_EQ(x.pose().matrix(), y.pose().matrix());
    EXPECT_EQ(resolvedPose(&x).matrix(), resolvedPose(&y).matrix());
    EXPECT_EQ(x.isBad(), y.isBad());
    if (x.isBad()) {
      EXPECT_EQ(x.poseRelativeToParent().matrix(), y.poseRelativeToParent().matrix());
    }
    EXPECT_EQ(x.mapId(), y.mapId());
    EXPECT_EQ(x.isAnchor(), y.isAnchor());
    EXPECT_EQ(x.mode, y.mode);
    EXPECT_EQ(x.dynamic_fraction, y.dynamic_fraction);
    EXPECT_EQ(id(x.parent()), id(y.parent()));
    std::vector<long long> cx, cy;
    for (auto* c : x.children()) cx.push_back(id(c));
    for (auto* c : y.children()) cy.push_back(id(c));
    EXPECT_EQ(cx, cy);
    const auto vx = x.covisible(), vy = y.covisible();
    ASSERT_EQ(vx.size(), vy.size());
    for (std::size_t i = 0; i < vx.size(); ++i) {
      EXPECT_EQ(vx[i]->id, vy[i]->id);
      EXPECT_EQ(x.weight(vx[i]), y.weight(vy[i]));
    }
    if (x.isBad()) {  // a culled keyframe keeps its place in the tree, not its measurements
      EXPECT_EQ(y.size(), 0u);
      continue;
    }
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      EXPECT_EQ(x.keys[i].pt, y.keys[i].pt);
      EXPECT_EQ(x.keys[i].octave, y.keys[i].octave);
      EXPECT_EQ(x.keys[i].angle, y.keys[i].angle);
      EXPECT_EQ(x.keys[i].size, y.keys[i].size);
      EXPECT_EQ(x.keys[i].response, y.keys[i].response);
      EXPECT_EQ(x.depth[i], y.depth[i]);
      EXPECT_EQ(x.u_right[i], y.u_right[i]);
      EXPECT_EQ(x.colourAt(i), y.colourAt(i));
    }
    EXPECT_EQ(cv::norm(x.descriptors, y.descriptors, cv::NORM_HAMMING), 0);
    ASSERT_EQ(x.lines.size(), y.lines.size());
    for (std::size_t i = 0; i < x.lines.size(); ++i) {
      EXPECT_EQ(x.lines[i].s, y.lines[i].s);
      EXPECT_EQ(x.lines[i].e, y.lines[i].e);
      EXPECT_EQ(x.lines[i].Pc_s, y.lines[i].Pc_s);
      EXPECT_EQ(x.lines[i].Pc_e, y.lines[i].Pc_e);
      EXPECT_EQ(x.lines[i].has_3d, y.lines[i].has_3d);
      EXPECT_EQ(x.lines[i].raw_samples, y.lines[i].raw_samples);
    }
    EXPECT_EQ(x.bow, y.bow);
    EXPECT_EQ(x.bow_features, y.bow_features);
    {
      const auto px = x.mapPoints(), py = y.mapPoints();
      for (std::size_t i = 0; i < px.size(); ++i) {
        const bool live_point = px[i] && !px[i]->isBad();
        EXPECT_EQ(live_point ? static_cast<long long>(px[i]->id) : -1LL,
                  py[i] ? static_cast<long long>(py[i]->id) : -1LL);
      }
      const auto lx = x.mapLines(), ly = y.mapLines();
      for (std::size_t i = 0; i < lx.size(); ++i) {
        const bool live_line = lx[i] && !lx[i]->isBad();
        EXPECT_EQ(live_line ? static_cast<long long>(lx[i]->id) : -1LL,
                  ly[i] ? static_cast<long long>(ly[i]->id) : -1LL);
      }
    }
  }
  std::vector<MapPointPtr> pa;
  for (auto& p : live.mapPoints())
    if (!p->isBad()) pa.push_back(p);
  const auto pb = loaded.mapPoints();
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) {
    const MapPoint &x = *pa[i], &y = *pb[i];
    SCOPED_TRACE("map point " + std::to_string(x.id));
    ASSERT_EQ(x.id, y.id);
    EXPECT_EQ(x.first_keyframe_id, y.first_keyframe_id);
    EXPECT_EQ(x.position(), y.position());
    EXPECT_EQ(x.colour(), y.colour());
    EXPECT_EQ(x.visibleCount(), y.visibleCount());
    EXPECT_EQ(x.foundCount(), y.foundCount());
    EXPECT_EQ(x.dynamicCount(), y.dynamicCount());
    EXPECT_EQ(x.observationCount(), y.observationCount());
    EXPECT_EQ(id(x.reference()), id(y.reference()));
    std::vector<std::pair<long long, std::size_t>> ox, oy;
    for (auto [kf, index] : x.observations()) ox.emplace_back(id(kf), index);
    for (auto [kf, index] : y.observations()) oy.emplace_back(id(kf), index);
    EXPECT_EQ(ox, oy);
    // The descriptor is recomputed on load: one of the observations' own.
    bool own = false;
    for (auto [kf, index] : y.observations())
      own = own || y.descriptor().empty() ||
            cv::norm(kf->descriptors.row(static_cast<int>(index)), y.descriptor(), cv::NORM_HAMMING) == 0;
    EXPECT_TRUE(own);
    EXPECT_GT(y.maxDistance(), y.minDistance());
  }
  const auto la = live.mapLines(), lb = loaded.mapLines();
  std::size_t live_lines = 0;
  for (const auto& l : la) live_lines += !l->isBad();
  ASSERT_EQ(live_lines, lb.size());
  for (std::size_t i = 0, j = 0; i < la.size(); ++i) {
    if (la[i]->isBad()) continue;
    const MapLine &x = *la[i], &y = *lb[j++];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.first_keyframe_id, y.first_keyframe_id);
    EXPECT_EQ(x.start(), y.start());
    EXPECT_EQ(x.end(), y.end());
    EXPECT_EQ(x.response(), y.response());
    EXPECT_EQ(x.visibleCount(), y.visibleCount());
    EXPECT_EQ(x.foundCount(), y.foundCount());
    std::vector<std::pair<long long, std::size_t>> ox, oy;
    for (auto [kf, index] : x.observations()) ox.emplace_back(id(kf), index);
    for (auto [kf, index] : y.observations()) oy.emplace_back(id(kf), index);
    EXPECT_EQ(ox, oy);
  }
  EXPECT_EQ(loaded.peekNextKeyFrameId(), live.peekNextKeyFrameId());
  EXPECT_EQ(loaded.peekNextMapPointId(), live.peekNextMapPointId());
  EXPECT_EQ(loaded.peekNextMapLineId(), live.peekNextMapLineId());
  EXPECT_EQ(loaded.mapsCreated(), live.mapsCreated());

  const fs::path again = m.dir.path() / "again.ilmap";
  saveMapFile(again, loaded, m.system->mapFileHeader());
  EXPECT_TRUE(test::readFile(again) == test::readFile(m.file)) << "the loaded map saved again differs";
  EXPECT_FALSE(fs::exists(again.string() + ".tmp"));
}

// The hand-made map round-trips too (a culled keyframe, a line, colours, both modes), and the fuzzer's seed is it.
TEST(MapFile, RoundTripOfASmallMapAndTheFuzzSeed) {
  TinyMap t;
  test::TempDir dir;
  const fs::path file = dir.path() / "tiny.ilmap";
  saveMapFile(file, t.map, t.header);
  Map loaded;
  const MapFileInfo info = loadMapFile(file, loaded, &t.sensor, t.header);
  EXPECT_EQ(info.keyframes, 2u);
  EXPECT_EQ(info.keyframes_culled, 1u);
  EXPECT_EQ(info.points, 5u);
  EXPECT_EQ(info.lines, 1u);
  EXPECT_TRUE(loaded.allKeyFrames()[1]->isBad());
  EXPECT_EQ(resolvedPose(loaded.allKeyFrames()[1].get()).matrix(),
            resolvedPose(t.map.allKeyFrames()[1].get()).matrix());
  const fs::path again = dir.path() / "again.ilmap";
  saveMapFile(again, loaded, t.header);
  EXPECT_TRUE(test::readFile(again) == test::readFile(file));
  // fuzz/seeds/map_file/tiny.ilmap is this file (ILSLAM_UPDATE_FUZZ_SEEDS=1 rewrites it when the format changes).
  const fs::path seed = fs::path(ILSLAM_SOURCE_DIR) / "fuzz" / "seeds" / "map_file" / "tiny.ilmap";
  if (std::getenv("ILSLAM_UPDATE_FUZZ_SEEDS")) {
    fs::create_directories(seed.parent_path());
    fs::copy_file(file, seed, fs::copy_options::overwrite_existing);
  }
  EXPECT_TRUE(test::readFile(seed) == test::readFile(file))
      << seed << " is not the current format's: ILSLAM_UPDATE_FUZZ_SEEDS=1 ilslam_tests --gtest_filter=MapFile.*";
}

// The atlas's map count is that of the maps its active keyframes belong to: a map file holding two maps loads as two
// (a count from the maps this run started would say one), a culled keyframe's map does not count.
TEST(MapFile, TheAtlasCountsTheMapsOfItsActiveKeyFramesAndALoadedFileKeepsThem) {
  TinyMap t;
  EXPECT_EQ(t.map.atlasMapCount(), 1u);
  t.map.keyFrames().back()->setMapId(t.map.newMapId());  // keyframe 2 in a second map (id 1)
  t.map.allKeyFrames()[1]->setMapId(t.map.newMapId());   // the culled keyframe 1 (id 2): no map of its own
  EXPECT_EQ(t.map.atlasMapCount(), 2u);
  test::TempDir dir;
  const fs::path file = dir.path() / "two_maps.ilmap";
  saveMapFile(file, t.map, t.header);
  Map loaded;
  loadMapFile(file, loaded, &t.sensor, t.header);
  EXPECT_EQ(loaded.atlasMapCount(), 2u);
  EXPECT_EQ(Map().atlasMapCount(), 0u);
}

// Truncated at every offset, bytes flipped, wrong magic, version, camera, pyramid or vocabulary: each an InputError
// that names the file and what was expected, the map left empty.
TEST(MapFile, BadFilesAreRefusedWithTheReason) {
  TinyMap t;
  test::TempDir dir;
  const fs::path good = dir.path() / "good.ilmap", bad = dir.path() / "bad.ilmap";
  saveMapFile(good, t.map, t.header);
  const std::vector<std::uint8_t> bytes = readBytes(good);
  ASSERT_EQ(loadError(good, &t.sensor, t.header), "");
  auto errorOf = [&](const std::vector<std::uint8_t>& b) {
    writeBytes(bad, b);
    return loadError(bad, &t.sensor, t.header);
  };
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    const std::string e = errorOf(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + n));
    ASSERT_NE(e.find(bad.string() + ": "), std::string::npos) << n << ": " << e;
    const std::string expected = n < 9 ? "not an ilslam map file" : "truncated map file";
    EXPECT_NE(e.find(expected), std::string::npos) << n << ": " << e;
  }
  for (std::size_t at : {std::size_t{30}, bytes.size() / 2, bytes.size() - 9, bytes.size() - 1}) {
    auto b = bytes;
    b[at] ^= 0x10;
    EXPECT_NE(errorOf(b).find("checksum mismatch: the map file is corrupt"), std::string::npos) << at;
  }
  {
    auto b = bytes;
    b.push_back(0);
    EXPECT_NE(errorOf(b).find("1 unexpected bytes after"), std::string::npos);
  }
  {
    auto b = bytes;
    b[3] = 'x';
    EXPECT_NE(errorOf(b).find("not an ilslam map file (expected the bytes \"ILSLAMMAP\" at its start)"),
              std::string::npos);
  }
  {
    auto b = bytes;
    b[9] = 2;  // version
    EXPECT_NE(errorOf(b).find("map file format version 2, this build reads version 1"), std::string::npos);
  }
  auto refusedWith = [&](MapFileHeader expected, const std::string& reason) {
    const std::string e = loadError(good, &t.sensor, expected);
    EXPECT_NE(e.find(good.string() + ": the map was made with " + reason), std::string::npos) << e;
  };
  MapFileHeader h = t.header;
  h.fx += 1;
  refusedWith(h, "another camera (640x480, fx 535.4");
  h = t.header, h.height = 240;
  refusedWith(h, "another camera");
  h = t.header, h.bf *= 2;
  refusedWith(h, "a virtual baseline");
  h = t.header, h.orb_levels = 4;
  refusedWith(h, "an ORB pyramid of 8 levels at scale 1.2, this run's has 4 levels");
  h = t.header, h.vocabulary_fingerprint = 99;
  refusedWith(h, "another vocabulary (100 words");
  EXPECT_NE(loadError(dir.path() / "none.ilmap", &t.sensor, t.header).find("cannot open the map file"),
            std::string::npos);
  EXPECT_NE(loadError(dir.path(), &t.sensor, t.header).find("is a folder"), std::string::npos);
}

// Past the checksum (files resealed after the change): a huge count, ids that name nothing, random bytes. The
// parser's own checks answer, with InputErrors, without allocating from the file's counts.
TEST(MapFile, CorruptContentBehindAValidChecksumIsAnInputError) {
  TinyMap t;
  test::TempDir dir;
  const fs::path good = dir.path() / "good.ilmap", bad = dir.path() / "bad.ilmap";
  saveMapFile(good, t.map, t.header);
  const std::vector<std::uint8_t> bytes = readBytes(good);
  auto errorOf = [&](std::vector<std::uint8_t> b) {
    resealMapFileBytes(b);
    writeBytes(bad, b);
    return loadError(bad, &t.sensor, t.header);
  };
  {  // the keyframe count (header bytes 165..172) set to 2^60
    auto b = bytes;
    b[172] = 0x10;
    EXPECT_NE(errorOf(b).find("do not fit in the"), std::string::npos) << errorOf(b);
  }
  {  // the first keyframe's children count (after the fixed part, 8+8+8+1+4+4+1+1+192+8 = 235 bytes in) huge
    auto b = bytes;
    b[189 + 235 + 3] = 0x7f;
    const std::string e = errorOf(b);
    EXPECT_NE(e.find("corrupt map file at byte"), std::string::npos) << e;
    EXPECT_NE(e.find("children would need at least"), std::string::npos) << e;
  }
  {  // the first keyframe's id beyond the next keyframe id
    auto b = bytes;
    b[189 + 7] = 0x01;
    EXPECT_NE(errorOf(b).find("is not below the next keyframe id"), std::string::npos) << errorOf(b);
  }
  std::mt19937 rng(7);
  int loaded = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    auto b = bytes;
    const int flips = 1 + trial % 4;
    for (int k = 0; k < flips; ++k) b[21 + rng() % (b.size() - 29)] = static_cast<std::uint8_t>(rng());
    loaded += errorOf(b).empty();  // a changed weight or colour may still be a valid map
  }
  std::printf("3000 resealed random changes: %d still valid maps, the rest refused\n", loaded);
}

// A mapping run saved; then the same sequence with --localization-only in that map: every frame tracked, no keyframe
// or point made, the ATE no worse than the mapping run's (plus a small margin).
TEST(MapFile, LocalisationOnlyTracksEveryFrameWithoutChangingTheMap) {
  const auto& m = mapped();
  SystemSettings s = mappingSettings();
  s.load_map = m.file;
  s.tracking.localization_only = true;
  System system(s);
  ASSERT_TRUE(system.loadedMap());
  EXPECT_EQ(system.loadedMap()->keyframes, m.saved.keyframes);
  const auto ds = TumDataset::open(m.sequence);
  const auto detections = DetectionsFile::read(m.sequence / "detections.txt");
  int keyframes = 0;
  for (std::size_t i = 0; i < ds.size(); ++i) keyframes += test::trackWithSimBoxes(system, ds, detections, i).keyframe;
  system.shutdown();
  const SystemStats st = system.stats();
  const double ate = computeAte(readTrajectory(m.sequence / "groundtruth.txt"), system.cameraTrajectory()).stats.rmse;
  std::printf(
      "walking_xyz 2 s: mapping ATE %.2f mm; localisation only in its map %.2f mm (%zu of %zu frames tracked, "
      "%d relocalisations), map loaded in %.0f ms\n",
      1000 * m.ate, 1000 * ate, st.frames_tracked, st.frames, st.relocalisations, system.loadedMap()->ms);
  EXPECT_EQ(keyframes, 0);
  EXPECT_EQ(st.frames, ds.size());
  EXPECT_EQ(st.frames_tracked, ds.size());
  EXPECT_EQ(st.keyframes, m.saved.keyframes);
  EXPECT_EQ(st.map_points, m.saved.points);
  EXPECT_EQ(st.map_lines, m.saved.lines);
  EXPECT_EQ(st.mapping.keyframes_processed, 0u);
  EXPECT_EQ(systemMap(system).peekNextMapPointId(), systemMap(*m.system).peekNextMapPointId());
  EXPECT_TRUE(system.keyFrameTrajectory().empty()) << "no keyframe of this run";
  EXPECT_LE(ate, m.ate + kLocalisationAteMargin);
}

// Mapping that goes on into a loaded map: the first half of the sequence mapped and saved, then the whole sequence
// from that map: new keyframes join the loaded map (its map id, ids after the loaded ones), the loaded ones stay.
TEST(MapFile, LoadedMapGrowsWhenMappingGoesOn) {
  const auto& m = mapped();
  test::TempDir dir;
  const fs::path file = dir.path() / "half.ilmap";
  const auto ds = TumDataset::open(m.sequence);
  MapFileInfo saved;
  std::uint64_t loaded_ids = 0;  // keyframe ids below this one are the loaded map's
  {
    System first(mappingSettings());
    trackAll(first, m.sequence, 0, ds.size() / 2);
    saved = first.saveMap(file);
    loaded_ids = systemMap(first).peekNextKeyFrameId();
  }
  SystemSettings s = mappingSettings();
  s.load_map = file;
  System system(s);
  const double ate = trackAll(system, m.sequence);
  const SystemStats st = system.stats();
  std::printf(
      "walking_xyz 2 s: %zu keyframes loaded (first half), %zu after mapping the whole sequence into them; "
      "ATE %.2f mm (mapping from scratch %.2f mm)\n",
      saved.keyframes, st.keyframes, 1000 * ate, 1000 * m.ate);
  EXPECT_EQ(st.frames_tracked, ds.size());
  EXPECT_GT(st.keyframes, saved.keyframes);
  EXPECT_GT(st.mapping.keyframes_processed, 0u);
  const auto own = system.keyFrameTrajectory();
  EXPECT_FALSE(own.empty());
  std::size_t loaded_still = 0;
  for (const auto& kf : systemMap(system).allKeyFrames()) {
    if (kf->id < loaded_ids) {
      ++loaded_still;
      continue;
    }
    EXPECT_EQ(kf->mapId(), 0);
    EXPECT_FALSE(kf->isAnchor());
    EXPECT_GT(kf->timestamp, 0);
  }
  EXPECT_EQ(loaded_still, saved.keyframes + saved.keyframes_culled);
  EXPECT_LT(ate, 2 * m.ate + 0.002);
  // A system without a vocabulary cannot relocalise in a loaded map: refused.
  SystemSettings nv = s;
  nv.vocabulary.clear();
  try {
    System refused(nv);
    ADD_FAILURE() << "loaded without a vocabulary";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("loading a map needs the bag-of-words vocabulary"), std::string::npos);
  }
  SystemSettings lo = mappingSettings();
  lo.tracking.localization_only = true;
  EXPECT_THROW(System{lo}, std::invalid_argument);
}

// The command line: --save-map, then --load-map --localization-only; stats.json says what was loaded and saved; a
// bad map file or --localization-only alone is an `error:` line with status 1.
TEST(MapFileCli, SaveThenLocaliseAndBadUse) {
  const auto& seq = mapped().sequence;
  test::TempDir dir;
  const std::string base = std::string(ILSLAM_CLI) + " run --dataset " + seq.string() + " --detections " +
                           (seq / "detections.txt").string() + " --deterministic --max-frames 20 ";
  const fs::path file = dir.path() / "cli.ilmap";
  std::string out;
  ASSERT_EQ(test::runCommand(base + "--out " + (dir.path() / "a").string() + " --save-map " + file.string(), out), 0)
      << out;
  EXPECT_NE(out.find("map saved to " + file.string()), std::string::npos) << out;
  const auto a = nlohmann::json::parse(test::readFile(dir.path() / "a" / "stats.json"));
  EXPECT_EQ(a["map_file"]["saved"]["file"], file.string());
  EXPECT_EQ(a["map_file"]["saved"]["bytes"].get<std::uint64_t>(), fs::file_size(file));
  ASSERT_EQ(
      test::runCommand(
          base + "--out " + (dir.path() / "b").string() + " --load-map " + file.string() + " --localization-only", out),
      0)
      << out;
  const auto b = nlohmann::json::parse(test::readFile(dir.path() / "b" / "stats.json"));
  EXPECT_EQ(b["map_file"]["loaded"]["keyframes"], a["keyframes"]);
  EXPECT_EQ(b["map_file"]["localization_only"], true);
  EXPECT_EQ(b["keyframes"], a["keyframes"]);
  EXPECT_EQ(b["frames_tracked"], b["frames"]);
  EXPECT_EQ(test::runCommand(base + "--out " + (dir.path() / "c").string() + " --localization-only", out, true), 1);
  EXPECT_NE(out.find("--localization-only requires --load-map"), std::string::npos) << out;
  const fs::path junk = dir.path() / "junk.ilmap";
  std::ofstream(junk) << "not a map";
  EXPECT_EQ(test::runCommand(base + "--out " + (dir.path() / "d").string() + " --load-map " + junk.string(), out, true),
            1);
  EXPECT_NE(out.find("error: " + junk.string() + ": not an ilslam map file"), std::string::npos) << out;
}

// Ctrl-C during a run with --save-map: the run stops between frames, and the map of what was tracked is written
// (whole: it loads) with the other partial results.
TEST(MapFileCli, AnInterruptedRunStillSavesItsMap) {
  const auto& seq = mapped().sequence;
  test::TempDir dir;
  const fs::path res = dir.path() / "r", file = dir.path() / "partial.ilmap", log = dir.path() / "log.txt";
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    execl(ILSLAM_CLI, ILSLAM_CLI, "run", "--dataset", seq.c_str(), "--out", res.c_str(), "--detections",
          (seq / "detections.txt").c_str(), "--deterministic", "--save-map", file.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto started = std::chrono::steady_clock::now();
  while (test::readFile(log).find("tracking ") == std::string::npos &&
         std::chrono::steady_clock::now() - started < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(700));  // a few frames tracked, most still to come
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << test::readFile(log);
  if (WEXITSTATUS(status) == 0) GTEST_SKIP() << "the run ended before the signal";
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGINT) << test::readFile(log);
  const auto j = nlohmann::json::parse(test::readFile(res / "stats.json"));
  EXPECT_TRUE(j["partial"].get<bool>());
  ASSERT_TRUE(fs::exists(file)) << test::readFile(log);
  EXPECT_EQ(j["map_file"]["saved"]["bytes"].get<std::uint64_t>(), fs::file_size(file));
  EXPECT_FALSE(fs::exists(file.string() + ".tmp"));
  SystemSettings s = mappingSettings();
  s.load_map = file;
  System loaded(s);
  EXPECT_EQ(loaded.loadedMap()->keyframes, j["keyframes"].get<std::size_t>());
}
