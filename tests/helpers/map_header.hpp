#pragma once
// The map-file header of the hand-made maps in tests/test_map_file.cpp and the fuzz seed (fr3, a 100-word
// vocabulary with a made-up fingerprint).
#include "map/camera_model.hpp"
#include "map/map_file.hpp"

namespace ilslam::test {

inline MapFileHeader tinyMapHeader(const SensorModel& sensor) {
  MapFileHeader h;
  h.width = 640, h.height = 480;
  h.fx = sensor.camera.fx, h.fy = sensor.camera.fy, h.cx = sensor.camera.cx, h.cy = sensor.camera.cy;
  h.bf = sensor.bf;
  h.orb_levels = sensor.levels;
  h.orb_scale_factor = 1.2;
  h.vocabulary_words = 100;
  h.vocabulary_fingerprint = 0x1234;
  return h;
}

}  // namespace ilslam::test
