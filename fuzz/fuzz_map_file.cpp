// A map file (ilslam run --load-map), read twice: as it is (magic, version, size and checksum checks), and resealed
// with a size field and checksum that fit, so that the parser's own checks see the content too. The expected header
// is the seed's (fuzz/seeds/map_file/tiny.ilmap, written by tests/test_map_file.cpp: fr3, 100 words).
#include <vector>

#include "fuzz_common.hpp"
#include "helpers/map_header.hpp"
#include "helpers/sensor.hpp"
#include "map/map_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ilslam;
  static const SensorModel sensor = test::fr3Sensor();
  static const MapFileHeader expected = test::tinyMapHeader(sensor);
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
