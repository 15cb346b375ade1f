// A map file (ilslam run --load-map), read twice: as it is (magic, version, size and checksum checks), and resealed
// with a size field and checksum that fit, so that the parser's own checks see the content too. The expected header
// is the seed's (fuzz/seeds/map_file/tiny.ilmap, written by tests/test_map_file.cpp: fr3, 100 words).
#include <vector>

#include "feature/orb_extractor.hpp"
#include "fuzz_common.hpp"
#include "map/map_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ilslam;
  static const SensorModel sensor = [] {
    const OrbExtractor orb;
    SensorModel s;
    s.camera = tumCameraPreset("fr3");
    s.bf = s.camera.fx * 0.08;
    s.scales = orb.scales();
    s.sigma2 = orb.sigma2();
    s.inv_sigma2 = orb.invSigma2();
    return s;
  }();
  static const MapFileHeader expected = [] {
    MapFileHeader h;
    h.width = 640, h.height = 480;
    h.fx = sensor.camera.fx, h.fy = sensor.camera.fy, h.cx = sensor.camera.cx, h.cy = sensor.camera.cy;
    h.bf = sensor.bf;
    h.orb_levels = sensor.levels;
    h.orb_scale_factor = 1.2;
    h.vocabulary_words = 100;
    h.vocabulary_fingerprint = 0x1234;
    return h;
  }();
  std::vector<std::uint8_t> bytes(data, data + size);
  for (int resealed = 0; resealed < 2; ++resealed) {
    if (resealed) resealMapFileBytes(bytes);
    const auto file = fuzz::writeInput("map.ilmap", bytes.data(), bytes.size());
    fuzz::expectOnlyInputErrors([&] {
      Map map;
      loadMapFile(file, map, &sensor, expected);
    });
  }
  return 0;
}
