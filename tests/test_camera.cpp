#include <gtest/gtest.h>

#include "helpers/temp_dir.hpp"
#include "ilslam/camera.hpp"
#include "io/errors.hpp"

using namespace ilslam;

TEST(Camera, TumPresetsHaveThePublishedCalibration) {
  const auto fr1 = tumCameraPreset("fr1");
  EXPECT_DOUBLE_EQ(fr1.fx, 517.306408);
  EXPECT_DOUBLE_EQ(fr1.cy, 255.313989);
  EXPECT_DOUBLE_EQ(fr1.distortion[4], 1.163314);
  EXPECT_TRUE(fr1.distorted());
  const auto fr2 = tumCameraPreset("freiburg2");
  EXPECT_DOUBLE_EQ(fr2.fy, 521.007327);
  EXPECT_DOUBLE_EQ(fr2.distortion[1], -0.784899);
  const auto fr3 = tumCameraPreset("TUM3");
  EXPECT_DOUBLE_EQ(fr3.fx, 535.4);
  EXPECT_DOUBLE_EQ(fr3.cx, 320.1);
  EXPECT_FALSE(fr3.distorted());
  EXPECT_DOUBLE_EQ(fr3.depth_factor, 5000.0);
  EXPECT_THROW(tumCameraPreset("fr4"), std::invalid_argument);
}

TEST(Camera, ProjectAndBackProjectAreInverse) {
  const auto c = tumCameraPreset("fr3");
  const Eigen::Vector3d p(0.3, -0.2, 1.7);
  const Eigen::Vector2d uv = c.project(p);
  EXPECT_TRUE(c.backProject(uv.x(), uv.y(), p.z()).isApprox(p, 1e-12));
}

TEST(Camera, LoadsOurSettingsLayoutAndRoundTrips) {
  test::TempDir dir;
  auto c = tumCameraPreset("fr1");
  c.name = "my_kinect";
  const auto f = dir.write("cam.yaml", cameraSettingsYaml(c));
  const auto back = loadCameraSettings(f);
  EXPECT_EQ(back.name, "my_kinect");
  EXPECT_DOUBLE_EQ(back.fx, c.fx);
  EXPECT_DOUBLE_EQ(back.distortion[2], c.distortion[2]);
  EXPECT_EQ(back.width, 640);
}

TEST(Camera, LoadsOrbSlam2TumSettingsWithOpenCvHeader) {
  test::TempDir dir;
  const auto f = dir.write("TUM1.yaml",
                           "%YAML:1.0\n\n# Camera Parameters\nCamera.fx: 517.306408\nCamera.fy: 516.469215\n"
                           "Camera.cx: 318.643040\nCamera.cy: 255.313989\n\nCamera.k1: 0.262383\nCamera.k2: -0.953104\n"
                           "Camera.p1: -0.005358\nCamera.p2: 0.002628\nCamera.k3: 1.163314\n\nCamera.width: 640\n"
                           "Camera.height: 480\nCamera.fps: 30.0\nCamera.bf: 40.0\nCamera.RGB: 1\nThDepth: 40.0\n"
                           "DepthMapFactor: 5000.0\nORBextractor.nFeatures: 1000\n");
  const auto c = loadCameraSettings(f);
  EXPECT_DOUBLE_EQ(c.fx, 517.306408);
  EXPECT_DOUBLE_EQ(c.distortion[4], 1.163314);
  EXPECT_DOUBLE_EQ(c.depth_factor, 5000.0);
}

TEST(Camera, LoadsOrbSlam3Camera1Settings) {
  test::TempDir dir;
  const auto f = dir.write("TUM3.yaml",
                           "%YAML:1.0\nFile.version: \"1.0\"\nCamera.type: \"PinHole\"\nCamera1.fx: 535.4\n"
                           "Camera1.fy: 539.2\nCamera1.cx: 320.1\nCamera1.cy: 247.6\nCamera1.k1: 0.0\n"
                           "Camera.width: 640\nCamera.height: 480\nRGBD.DepthMapFactor: 1000.0\n");
  const auto c = loadCameraSettings(f);
  EXPECT_DOUBLE_EQ(c.fy, 539.2);
  EXPECT_DOUBLE_EQ(c.depth_factor, 1000.0);
  EXPECT_FALSE(c.distorted());
}

TEST(Camera, BadSettingsNameFileLineAndKey) {
  test::TempDir dir;
  auto expectError = [&](const std::string& text, const std::string& needle) {
    const auto f = dir.write("bad.yaml", text);
    try {
      loadCameraSettings(f);
      ADD_FAILURE() << "no error for: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expectError("camera:\n  fx: 500\n  fy: 500\n  cx: 320\n", "missing key 'camera.cy'");
  expectError("camera:\n  fx: 500\n  fy: abc\n  cx: 320\n  cy: 240\n", "bad.yaml:3: key 'camera.fy' must be a number");
  expectError("camera:\n  fx: -5\n  fy: 500\n  cx: 320\n  cy: 240\n", "focal lengths must be positive");
  expectError("Camera.fx: 500\nCamera.fy: 500\n", "missing key 'camera.cx'");
  expectError("camera: [1, 2\n", "bad.yaml:");
  EXPECT_THROW(loadCameraSettings(dir.path() / "none.yaml"), InputError);
}

TEST(Camera, ShippedConfigFilesEqualThePresets) {
  for (const char* name : {"fr1", "fr2", "fr3"}) {
    const auto file = std::filesystem::path(ILSLAM_SOURCE_DIR) / "config" / (std::string("camera_") + name + ".yaml");
    const auto loaded = loadCameraSettings(file);
    const auto preset = tumCameraPreset(name);
    EXPECT_EQ(loaded.name, preset.name);
    EXPECT_DOUBLE_EQ(loaded.fx, preset.fx);
    EXPECT_DOUBLE_EQ(loaded.fy, preset.fy);
    EXPECT_DOUBLE_EQ(loaded.cx, preset.cx);
    EXPECT_DOUBLE_EQ(loaded.cy, preset.cy);
    for (int k = 0; k < 5; ++k) EXPECT_DOUBLE_EQ(loaded.distortion[k], preset.distortion[k]) << name << " " << k;
  }
}
