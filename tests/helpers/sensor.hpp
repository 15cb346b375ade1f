#pragma once
// The sensor model of the TUM fr3 camera (undistorted) with the default ORB pyramid, for tests of the SLAM core.
#include "feature/orb_extractor.hpp"
#include "map/camera_model.hpp"

namespace ilslam::test {

inline SensorModel fr3Sensor() {
  OrbExtractor orb;
  SensorModel s;
  s.camera = tumCameraPreset("fr3");
  s.bf = s.camera.fx * 0.08;
  s.scales = orb.scales();
  s.sigma2 = orb.sigma2();
  s.inv_sigma2 = orb.invSigma2();
  s.max_x = 640;
  s.max_y = 480;
  return s;
}

}  // namespace ilslam::test
